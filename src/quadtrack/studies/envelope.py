"""The envelope of a controller: success and error over a grid of start offsets and mass scales.

One ``Axis`` moves one part of the start (an offset added to x0, y0, z0, the yaw psi0, or the tilt:
phi0 and theta0 together) over ``points`` values in [-span, span]; every value is flown at every mass
scale of the grid, everything else nominal. A grid point is applied to a controller's nominal run by
the Monte-Carlo machinery (``montecarlo.draws.perturbed``), so it is the same run a study with those
draws makes; all points of all controllers fly in one parallel ``simulate_batch``. A start outside
one of the controller's funnels at t = 0 is not flown (the configuration would refuse it): its cell
is empty.
"""

from dataclasses import dataclass

import numpy as np

from ..config import Config, FieldError, build_spec, check_initial_funnel
from ..montecarlo import UncertaintyConfig, draw, perturbed
from ..simulation.metrics import run_metrics
from ..simulation.run import simulate_batch
from .tuning import error


@dataclass(frozen=True)
class Axis:
    """A start offset of the grid: its name, the draw columns it sets, its half-width and unit."""

    name: str
    columns: tuple
    span: float
    unit: str

    def values(self, points: int) -> np.ndarray:
        return np.linspace(-self.span, self.span, points)


AXES = (
    Axis("x", ("dx0",), 0.45, "m"),
    Axis("y", ("dy0",), 0.45, "m"),
    Axis("z", ("dz0",), 0.5, "m"),
    Axis("yaw", ("dpsi0",), 0.25, "rad"),
    Axis("tilt", ("dphi0", "dtheta0"), 0.3, "rad"),
)
"""The default axes: each offset up to about what keeps the paper's start inside the paper's funnels."""
MASS_SCALES = (0.75, 1.25)
"""Default range of the mass scale."""


@dataclass
class Envelope:
    """Per controller and axis: ``success`` (mass points x offset points; NaN where not flown) and
    ``error`` (E of ``tuning.error``; NaN where not flown or not a success), the grid's values."""

    controllers: tuple
    axes: tuple
    offsets: dict  # axis name -> offset values
    masses: np.ndarray
    success: dict  # controller -> axis name -> array
    error: dict

    def rate(self, name: str, axis: str | None = None) -> float:
        """Share of the flown cells of ``name`` (on one axis, or all) that succeeded."""
        cells = [self.success[name][a.name] for a in self.axes if axis in (None, a.name)]
        values = np.concatenate([c.ravel() for c in cells])
        values = values[np.isfinite(values)]
        return float(values.mean()) if values.size else float("nan")

    def rates(self, name: str) -> dict:
        """``rate`` of ``name`` per axis and over all of them ("all")."""
        return {**{a.name: self.rate(name, a.name) for a in self.axes}, "all": self.rate(name)}

    def to_json(self) -> dict:
        def plain(a):
            return [[None if not np.isfinite(v) else float(v) for v in row] for row in a]

        return {
            "controllers": list(self.controllers),
            "axes": [{"name": a.name, "unit": a.unit, "offsets": self.offsets[a.name].tolist()} for a in self.axes],
            "mass_scales": self.masses.tolist(),
            "success": {n: {a: plain(v) for a, v in d.items()} for n, d in self.success.items()},
            "error": {n: {a: plain(v) for a, v in d.items()} for n, d in self.error.items()},
            "rates": {n: self.rates(n) for n in self.controllers},
        }


def _draws(axis: Axis, offset: float, mass: float) -> dict:
    """One grid point as a row of draws (every other draw nominal)."""
    d = draw(UncertaintyConfig(), 0, range(1))  # the nominal ranges draw their nominal values exactly
    d["mass_scale"] = np.array([mass])
    for c in axis.columns:
        d[c] = np.array([offset])
    d["noise_seed"] = np.zeros(1, dtype=np.int64)
    return d


MAX_RUNS = 100_000
"""Most runs of one envelope: they are planned and flown as one batch held in memory."""
MAX_PLANT_STEPS = 10**11
"""Most plant steps of one envelope (runs x duration / dt x substeps), a bound on its time."""


def envelope(configs: dict, axes=AXES, points: int = 13, masses=MASS_SCALES, mass_points: int = 5) -> Envelope:
    """Fly the grid for every controller of ``configs`` (name -> nominal Config, sharing [simulation]).

    Parameters
    ----------
    configs : dict
        Controller name -> its nominal configuration.
    axes : sequence of Axis
        The start offsets, each varied alone.
    points, mass_points : int
        Grid values per offset axis and of the mass scale.
    masses : (float, float)
        Range of the mass scale.

    Returns
    -------
    Envelope

    Raises
    ------
    FieldError
        When the grid has more than ``MAX_RUNS`` runs or ``MAX_PLANT_STEPS`` plant steps (before any run
        is planned).
    """
    first: Config = next(iter(configs.values()))
    settings = first.simulation.settings()
    _check_size(len(configs) * len(axes) * points * mass_points, len(configs), len(axes), points, settings)
    mass_values = np.linspace(masses[0], masses[1], mass_points)
    offsets = {a.name: a.values(points) for a in axes}
    batch, where = [], []
    for name, config in configs.items():
        spec = build_spec(config)
        for a in axes:
            for i, mass in enumerate(mass_values):
                for j, offset in enumerate(offsets[a.name]):
                    run = perturbed(spec, _draws(a, offset, mass), 0, np.zeros_like(spec.noise))
                    try:
                        check_initial_funnel(run)
                    except FieldError:
                        continue
                    batch.append(run)
                    where.append((name, a.name, i, j))
    shape = (mass_points, points)
    ok = {n: {a.name: np.full(shape, np.nan) for a in axes} for n in configs}
    err = {n: {a.name: np.full(shape, np.nan) for a in axes} for n in configs}
    if batch:
        result = simulate_batch(batch, settings)
        for k, (name, axis, i, j) in enumerate(where):
            m = run_metrics(result.metrics[k], int(result.status[k]), settings.dt)
            ok[name][axis][i, j] = float(m["success"])
            if m["success"]:
                err[name][axis][i, j] = error(m)
    return Envelope(tuple(configs), tuple(axes), offsets, mass_values, ok, err)


def _check_size(grid: int, controllers: int, axes: int, points: int, settings) -> None:
    """Refuse, before any run is planned, a grid of more than ``MAX_RUNS`` runs or ``MAX_PLANT_STEPS``
    plant steps."""
    if grid > MAX_RUNS:
        raise FieldError(
            ("points",),
            f"too large a grid for one envelope ({grid:,} runs of {controllers} controller(s) x {axes} axes "
            f"x points x mass_points)",
            points,
            f"controllers x axes x points x mass_points <= {MAX_RUNS:,}",
        )
    if grid * settings.n_steps * settings.n_sub > MAX_PLANT_STEPS:
        raise FieldError(
            ("points",),
            f"too much flight for one envelope ({grid:,} runs of {settings.n_steps:,} steps)",
            points,
            f"runs x duration / dt x substeps <= {MAX_PLANT_STEPS:.0e}; fewer points or a shorter run",
        )


def markdown(env: Envelope) -> str:
    """Success rate per controller and axis, and the median E of the successful cells."""
    head = ["Controller", *(f"{a.name} +-{a.span:g} {a.unit}" for a in env.axes), "all", "median E"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for n in env.controllers:
        errors = np.concatenate([v.ravel() for v in env.error[n].values()])
        errors = errors[np.isfinite(errors)]
        median = f"{np.median(errors):.4f}" if errors.size else "-"
        cells = [_pct(env.rate(n, a.name)) for a in env.axes]
        lines.append("| " + " | ".join([n, *cells, _pct(env.rate(n)), median]) + " |")
    return "\n".join(lines) + "\n"


def _pct(v: float) -> str:
    return "-" if not np.isfinite(v) else f"{100 * v:.0f} %"
