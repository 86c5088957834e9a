"""The draws of a study: run i draws from its own generator, ``numpy.random.default_rng([seed, i])``,
so its draws depend on the study seed and i alone (not on the number of runs, the chunking, the thread
count or the backend), and ``perturbed`` applies them to a controller's nominal run."""

from dataclasses import replace

import numpy as np

from .. import layout as L
from ..disturbances import PARAMETERS as DIST_PARAMETERS
from ..simulation.run import RunSpec
from .uncertainty import UncertaintyConfig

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
DRAW_COLUMNS: tuple[str, ...] = tuple(str(c) for _, cols, n in DRAWS for c in ((cols,) if n == 1 else cols)) + (
    "noise_seed",
)


def draw(uncertainty: UncertaintyConfig, seed: int, runs) -> dict:
    """The draws of the run indices ``runs``: column name -> array (``DRAW_COLUMNS``)."""
    rows = []
    for i in runs:
        rng = np.random.default_rng([seed, i])
        row: list = []
        for name, _, n in DRAWS:
            lo, hi = getattr(uncertainty, name)
            row.extend(rng.uniform(lo, hi, size=n))
        rows.append((row, int(rng.integers(0, 2**63))))
    values = np.array([r for r, _ in rows], dtype=float).reshape(len(rows), len(DRAW_COLUMNS) - 1)
    out = {c: values[:, j].copy() for j, c in enumerate(DRAW_COLUMNS[:-1])}
    out["noise_seed"] = np.array([s for _, s in rows], dtype=np.int64)
    return out


_A, _B, _OMEGA, _PHASE, _OFFSET = (DIST_PARAMETERS[0].index(n) for n in ("a", "b", "omega", "phase", "offset"))


def perturbed(spec: RunSpec, draws: dict, j: int, sigma: np.ndarray) -> RunSpec:
    """``spec`` with the plant, disturbance, initial state and noise of row j of ``draws`` (the noise
    ``sigma`` of the uncertainty where it is set, else the plant's sensors'; the run's seed draws its
    noise and its wind)."""
    plant = spec.plant.copy()
    plant[L.P_MASS] *= draws["mass_scale"][j]
    for p, c in zip((L.P_IX, L.P_IY, L.P_IZ), ("ix_scale", "iy_scale", "iz_scale")):
        plant[p] *= draws[c][j]
    dist = spec.dist.copy()
    on = np.any(dist != 0.0, axis=1)  # the disturbed channels
    dist[on, _A] *= draws["disturbance_amplitude_scale"][j]
    dist[on, _B] *= draws["disturbance_amplitude_scale"][j]
    dist[on, _OFFSET] *= draws["disturbance_amplitude_scale"][j]
    dist[on, _OMEGA] *= draws["disturbance_frequency_scale"][j]
    dist[on, _PHASE] += draws["disturbance_phase"][j]
    x0 = spec.x0.copy()
    for s, c in zip((L.X, L.Y, L.Z, L.PHI, L.THETA, L.PSI), ("dx0", "dy0", "dz0", "dphi0", "dtheta0", "dpsi0")):
        x0[s] += draws[c][j]
    return replace(
        spec,
        plant=plant,
        dist=dist,
        x0=x0,
        noise=np.where(sigma > 0.0, sigma, spec.noise),
        seed=int(draws["noise_seed"][j]),
    )
