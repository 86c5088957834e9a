"""The plants, chosen by code: one dispatch per plant function (``model/seed_plant.py`` documents them).

Every plant keeps its state in an array of length ``layout.N_PLANT_STATE`` (its own slots) and hands
out the measurement (layout MS_*). A new plant is one module with ``reset``, ``actuate``, ``advance`` and
``measure_state``, one record in ``PLANTS`` and one branch in each function here (docs/architecture.md).
An unknown code gives NaN, so a run with it ends as non-finite.
"""

import math

from ..jit import jit
from ..piece import Piece, Table
from . import seed_plant

PL_SEED = 0


@jit
def reset(code, x0, ps):
    """The state ``ps`` of plant ``code`` at t = 0 from the 12 seed states ``x0``."""
    if code == PL_SEED:
        seed_plant.reset(x0, ps)
    else:
        ps[:] = math.nan


@jit
def actuate(code, p, f_cmd, f, u):
    """Rotor thrusts ``f`` and inputs ``u`` that plant ``code`` (parameters ``p``) gives for ``f_cmd``;
    returns whether a rotor was at a limit."""
    if code == PL_SEED:
        return seed_plant.actuate(p, f_cmd, f, u)
    f[:] = math.nan
    u[:] = math.nan
    return False


@jit
def advance(code, ps, u, t, dt, nsub, body, dist_code, dist, src, d, work):
    """One control period of plant ``code`` from t with ``u`` held."""
    if code == PL_SEED:
        seed_plant.advance(ps, u, t, dt, nsub, body, dist_code, dist, src, d, work)
    else:
        ps[:] = math.nan
        d[:] = math.nan


@jit
def measure(code, ps, out):
    """The true measurement (layout MS_*) of plant ``code`` in state ``ps``."""
    if code == PL_SEED:
        seed_plant.measure_state(ps, out)
    else:
        out[:] = math.nan


PLANT = "plant"
PLANTS = Table(PLANT, (
    Piece(PLANT, "seed", PL_SEED, seed_plant.advance,
          "the seed's Newton-Euler model: Euler-angle kinematics, instant rotors clipped to their limits"),
), advance)
"""The registry records of the plants (the record's function is the plant's ``advance``)."""

PLANT_NAMES = PLANTS.names
"""Names of the plants, indexed by their code."""
