"""The draws of a study: run i draws from its own generator, ``numpy.random.default_rng([seed, i])``,
so its draws depend on the study seed and i alone (not on the number of runs, the chunking, the thread
count or the backend), and ``perturbed`` applies them to a controller's nominal run."""

import math
from dataclasses import replace

import numpy as np

from ..config.plant import PlantConfig
from ..core import layout as L
from ..scenario.disturbances import DIST_HARMONIC
from ..scenario.disturbances import PARAMETERS as DIST_PARAMETERS
from ..simulation.run import RunSpec
from . import plant_draws
from .uncertainty import NOMINAL, UncertaintyConfig

DRAWS = (
    ("mass_scale", "mass_scale", 1),
    ("inertia_scale", ("ix_scale", "iy_scale", "iz_scale"), 3),
    ("disturbance_amplitude_scale", "disturbance_amplitude_scale", 1),
    ("disturbance_frequency_scale", "disturbance_frequency_scale", 1),
    ("disturbance_phase", "disturbance_phase", 1),
    ("initial_position", ("dx0", "dy0", "dz0"), 3),
    ("initial_attitude", ("dphi0", "dtheta0", "dpsi0"), 3),
)
"""Per run, in draw order: the uncertainty range, the table column(s) of its draws, how many draws."""
LATE_DRAWS = (
    ("rotor_limit_scale", "rotor_limit_scale", 1),
    ("reference_amplitude_scale", "reference_amplitude_scale", 1),
    ("reference_speed_scale", "reference_speed_scale", 1),
)
"""The draws after the noise seed, in order (as ``DRAWS``): added later, they leave every draw of a study
written before them as it was. After them, and only when the study sets them, the weak rotor's and the
plant fields' draws (``plant_draws``)."""


def _columns(draws) -> tuple:
    return tuple(str(c) for _, cols, n in draws for c in ((cols,) if n == 1 else cols))


DRAW_COLUMNS: tuple[str, ...] = _columns(DRAWS) + _columns(LATE_DRAWS) + ("noise_seed",)


def _weak(uncertainty: UncertaintyConfig) -> bool:
    return tuple(uncertainty.weak_rotor) != NOMINAL


def draw_columns(uncertainty: UncertaintyConfig) -> tuple:
    """The table columns of the draws of ``uncertainty``: ``DRAW_COLUMNS``, then the weak rotor's and the
    plant fields' where it sets them."""
    weak = (plant_draws.WEAK_ROTOR, plant_draws.WEAK_ROTOR_FACTOR) if _weak(uncertainty) else ()
    return DRAW_COLUMNS + weak + tuple(plant_draws.columns(uncertainty.plant))


def draw(uncertainty: UncertaintyConfig, seed: int, runs) -> dict:
    """The draws of the run indices ``runs``: column name -> array (``draw_columns``)."""
    rows = []
    for i in runs:
        rng = np.random.default_rng([seed, i])
        row: list = []
        for name, _, n in DRAWS:
            lo, hi = getattr(uncertainty, name)
            row.extend(rng.uniform(lo, hi, size=n))
        noise_seed = int(rng.integers(0, 2**63))
        for name, _, n in LATE_DRAWS:
            lo, hi = getattr(uncertainty, name)
            row.extend(rng.uniform(lo, hi, size=n))
        if _weak(uncertainty):
            row += [float(rng.integers(1, 5)), rng.uniform(*uncertainty.weak_rotor)]
        row += plant_draws.draw_fields(rng, uncertainty.plant)
        rows.append((row, noise_seed))
    names = [c for c in draw_columns(uncertainty) if c != "noise_seed"]
    values = np.array([r for r, _ in rows], dtype=float).reshape(len(rows), len(names))
    out = {c: values[:, j].copy() for j, c in enumerate(names)}
    out["noise_seed"] = np.array([s for _, s in rows], dtype=np.int64)
    return {c: out[c] for c in draw_columns(uncertainty)}


_A, _B, _OMEGA, _PHASE, _OFFSET = (DIST_PARAMETERS[0].index(n) for n in ("a", "b", "omega", "phase", "offset"))


def perturbed(
    spec: RunSpec, draws: dict, j: int, sigma: np.ndarray, plant_section: PlantConfig | None = None
) -> RunSpec:
    """``spec`` with the plant, rotor ceiling, disturbance, reference, initial state and noise of row j
    of ``draws`` (the noise ``sigma`` of the uncertainty where it is set, else the plant's sensors'; the
    run's seed draws its noise and its wind). Where ``draws`` hold the weak rotor's or plant fields'
    draws, the truth row is built from ``plant_section`` with them (``plant_draws.truth``). The
    controller's belief is not changed."""
    plant, noise = spec.plant.copy(), spec.noise
    if set(draws) != set(DRAW_COLUMNS):
        if plant_section is None:
            raise ValueError("draws of the plant's fields need the plant's section: perturbed(..., plant_section)")
        plant, noise = plant_draws.truth(plant_section, draws, j)
    plant[L.P_MASS] *= draws["mass_scale"][j]
    plant[L.P_FMAX] *= draws["rotor_limit_scale"][j]
    for p, c in zip((L.P_IX, L.P_IY, L.P_IZ), ("ix_scale", "iy_scale", "iz_scale")):
        plant[p] *= draws[c][j]
    dist = spec.dist.copy()
    if spec.structure.disturbance == DIST_HARMONIC:  # the draws vary the harmonic piece's parameters only
        on = np.any(dist != 0.0, axis=1)  # the disturbed channels
        dist[on, _A] *= draws["disturbance_amplitude_scale"][j]
        dist[on, _B] *= draws["disturbance_amplitude_scale"][j]
        dist[on, _OFFSET] *= draws["disturbance_amplitude_scale"][j]
        dist[on, _OMEGA] *= draws["disturbance_frequency_scale"][j]
        dist[on, _PHASE] += draws["disturbance_phase"][j]
    ref = spec.ref.copy()
    ref[L.RP_LOG_AMPLITUDE] += math.log(draws["reference_amplitude_scale"][j])
    ref[L.RP_LOG_SPEED] += math.log(draws["reference_speed_scale"][j])
    x0 = spec.x0.copy()
    for s, c in zip((L.X, L.Y, L.Z, L.PHI, L.THETA, L.PSI), ("dx0", "dy0", "dz0", "dphi0", "dtheta0", "dpsi0")):
        x0[s] += draws[c][j]
    return replace(
        spec,
        plant=plant,
        dist=dist,
        ref=ref,
        x0=x0,
        noise=np.where(sigma > 0.0, sigma, noise),
        seed=int(draws["noise_seed"][j]),
    )


def hardest(spec: RunSpec, uncertainty: UncertaintyConfig) -> RunSpec:
    """``spec`` with the rotor ceiling at the lowest draw of ``uncertainty`` and the reference at its largest
    and fastest (its accelerations scale with amplitude x speed^2): the draws that make the funnel hardest to
    keep (config.funnel_feasibility takes the start and the mass on its own)."""
    d = draw(UncertaintyConfig(), 0, range(1))  # the nominal ranges draw their nominal values exactly
    d["rotor_limit_scale"][0] = uncertainty.rotor_limit_scale[0]
    d["reference_amplitude_scale"][0] = uncertainty.reference_amplitude_scale[1]
    d["reference_speed_scale"][0] = uncertainty.reference_speed_scale[1]
    return perturbed(spec, d, 0, spec.noise)
