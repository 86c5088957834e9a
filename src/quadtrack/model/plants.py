"""The plants, chosen by code: one dispatch per unit function (``model/paper_plant.py`` documents them).

Every plant keeps its state in an array of length ``N_PLANT_STATE`` (its own slots) and hands
out the measurement (layout MS_*). A plant is one module with the five unit functions ``reset``,
``actuate``, ``advance``, ``measure_state`` and ``measurement_of``, and one record in ``PLANTS`` that names
the module: the dispatches below are derived from the records (docs/architecture.md). An unknown code gives NaN, so a
run with it ends as non-finite.
"""

import math

import numpy as np

from ..core.jit import jit
from ..core.piece import Piece, Table, dispatcher
from . import paper_plant, rigid_body

PL_PAPER, PL_RIGID_BODY = 0, 1


@jit
def _unknown_reset(x0, ps):
    ps[:] = math.nan


@jit
def _unknown_actuate(ps, p, f_cmd, f, u):
    f[:] = math.nan
    u[:] = math.nan
    return False


@jit
def _unknown_advance(ps, p, u, t, seed, dt, nsub, body, dist_code, dist, src, d, work):
    ps[:] = math.nan
    d[:] = math.nan


@jit
def _unknown_measure(ps, out):
    out[:] = math.nan


@jit
def _unknown_measurement_of(obs, out):
    out[:] = math.nan


PLANT = "plant"
PLANTS = Table(
    PLANT,
    (
        Piece(
            PLANT,
            "paper",
            PL_PAPER,
            paper_plant.advance,
            "the paper's Newton-Euler model: Euler-angle kinematics, instant rotors clipped to their limits",
            module=paper_plant,
        ),
        Piece(
            PLANT,
            "rigid_body",
            PL_RIGID_BODY,
            rigid_body.advance,
            "a rigid body with rotor lag and speed limits, RotorPy's aerodynamics and Dryden wind",
            module=rigid_body,
        ),
    ),
    _unknown_advance,
)
"""The registry records of the plants: each names its module (the record's function is its ``advance``)."""

PLANT_NAMES = PLANTS.names
"""Names of the plants, indexed by their code."""


def _units(name: str) -> dict:
    """Code -> the unit function ``name`` of that plant's module."""
    return {p.code: getattr(p.module, name) for p in PLANTS.pieces}


reset = dispatcher(_units("reset"), _unknown_reset)
"""``reset(code, x0, ps)``: the state ``ps`` of plant ``code`` at t = 0 from the 12 states ``x0`` of the paper's
model."""
actuate = dispatcher(_units("actuate"), _unknown_actuate)
"""``actuate(code, ps, p, f_cmd, f, u)``: the inputs ``u`` the commands ``f_cmd`` ask of plant ``code``
(state ``ps``, parameters ``p``) and the rotor thrusts ``f`` it gives at the period's start; returns whether
a rotor was at a limit."""
advance = PLANTS.dispatch
"""``advance(code, ps, p, u, t, seed, dt, nsub, body, dist_code, dist, src, d, work)``: the control period
from t = k dt of plant ``code`` (parameters ``p``, the run's ``seed``) with ``u`` held."""
measure = dispatcher(_units("measure_state"), _unknown_measure)
"""``measure(code, ps, out)``: the true measurement (layout MS_*) of plant ``code`` in state ``ps``."""
observe = dispatcher(_units("measurement_of"), _unknown_measurement_of)
"""``observe(code, obs, out)``: the measurement (layout MS_*) plant ``code`` hands out for the 12 observables
``obs`` (a noisy or delayed copy of its true ones)."""


_MODULES = [p.module for p in PLANTS.pieces if p.module is not None]
N_PLANT_STATE = max(m.N_PS for m in _MODULES)
"""Length of a run's plant state array: the longest any plant uses (each plant's own slots are beside its
module: paper_plant.PS_TRIG, rigid_body_slots)."""
N_WORK = max(m.N_INTEGRATED for m in _MODULES)
"""Length of each of the integrators' scratch arrays (``workspace``): the longest state any plant integrates."""


@jit
def workspace():
    """The integrators' scratch, handed to every plant's ``advance``: six arrays of length N_WORK
    (``integrator.rk4``'s six)."""
    return (
        np.zeros(N_WORK),
        np.zeros(N_WORK),
        np.zeros(N_WORK),
        np.zeros(N_WORK),
        np.zeros(N_WORK),
        np.zeros(N_WORK),
    )
