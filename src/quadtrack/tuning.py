"""Fair tuning: one seeded search procedure, the same for every controller.

For a base controller (presets.KINDS) the search varies the gains listed in ``SPACES`` within their
ranges (log-uniform for gains that span decades, uniform otherwise). Gains that play the same role get
the same range in every controller: the surface slope ``c``, the observer gain ``L``, the
super-twisting gains of ``sta`` and ``ppstsmc``, the reaching-law gains of ``eerl`` and ``ifpprl``.

A candidate flies both seed scenarios (scenarios.py: 20 s at 1 ms). It is feasible when in both
scenarios the run ends normally (no divergence; no funnel exit for the controllers that stop at one),
every rotor thrust stays within presets.ROTOR_BUDGET and the peak tilt within presets.TILT_BUDGET.
Its objective is the sum of the seed's four mean errors (x, y, z in m, psi in rad) over both scenarios.

Procedure (``tune``), for ``n`` candidates and a seed:
1. ``n // 2`` candidates on a scrambled Latin hypercube of the search space;
2. the rest in rounds of ``batch``: Gaussian steps around the best feasible candidate so far, in the
   unit-cube coordinates of the space (clipped to the ranges), with spread ``SIGMA0`` at first and
   multiplied by ``SHRINK`` after every round that did not improve the best.
Every batch is one parallel ``simulate_batch`` call. The result is deterministic for a seed.
"""

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .config import build_spec
from .control.presets import KINDS, ROTOR_BUDGET, TILT_BUDGET, budget_breach, build
from .metrics import TABLE_CHANNELS, run_metrics
from .scenarios import SCENARIOS, scenario_config
from .simulation.run import simulate_batch


@dataclass(frozen=True)
class Range:
    """Search range [lo, hi] of one gain; ``log`` samples it log-uniformly."""

    lo: float
    hi: float
    log: bool = True

    def value(self, u: float) -> float:
        """The gain at unit coordinate u in [0, 1]."""
        if self.log:
            return math.exp(math.log(self.lo) + u * (math.log(self.hi) - math.log(self.lo)))
        return self.lo + u * (self.hi - self.lo)


# Ranges shared by the gains of the same role (outer loop: m, m/s; inner loop: rad, rad/s).
_C = {"outer": Range(0.3, 20.0), "inner": Range(2.0, 200.0)}  # surface slope c (1/s)
_L = Range(0.1, 300.0)  # observer gain (1/s), both loops
_STA1 = {"outer": Range(0.1, 50.0), "inner": Range(0.5, 500.0)}  # super-twisting k1 (kp1 with k = 1)
_STA2 = {"outer": Range(0.1, 500.0), "inner": Range(1.0, 1.0e4)}  # super-twisting k2 (kp2 with k = 1)
_RL = {"outer": Range(0.01, 50.0), "inner": Range(0.05, 500.0)}  # EERL and IFPRRL law gains


def _space(loop: str, name: str) -> dict:
    """Search space of one loop of controller ``name``: gain -> Range."""
    common = {"c": _C[loop], "L": _L}
    own = {
        "ppstsmc": {
            "kp1": _STA1[loop],
            "kp2": _STA2[loop],
            "c1": Range(0.0, 2.0, False),
            "c4": Range(0.0, 5.0 if loop == "outer" else 20.0, False),
            "a": Range(1.01, 1.99, False),
        },
        "eerl": {
            "k": _RL[loop],
            "delta0": Range(0.01, 0.999, False),
            "alpha": Range(1e-3, 100.0),
            "p": Range(0.25, 2.0, False),
        },
        "ifpprl": {
            "k1": _RL[loop],
            "k2": _RL[loop],
            "k3": _RL[loop],
            "a1": Range(0.1, 0.95, False),
            "a2": Range(1.05, 3.0, False),
        },
        "sta": {"k1": _STA1[loop], "k2": _STA2[loop]},
        "pid": {
            "kp": {"outer": Range(0.3, 30.0), "inner": Range(2.0, 300.0)}[loop],
            "ki": {"outer": Range(1e-3, 100.0), "inner": Range(0.1, 3000.0)}[loop],
        },
        "se3": {"k": {"outer": Range(0.1, 200.0), "inner": Range(4.0, 2.0e4)}[loop]},
    }[name]
    return {**common, **own}


SPACES = {name: {loop: _space(loop, name) for loop in ("outer", "inner")} for name in KINDS}
"""Controller -> loop -> gain -> search Range."""

CANDIDATES = 3000
"""Candidates per controller of the published tuning (docs/tuning.md), the same for every controller."""
SIGMA0, SHRINK = 0.2, 0.7
"""Spread of the first local round (unit-cube coordinates) and its factor after a round without gain."""


@dataclass
class Evaluation:
    """One candidate: its gains, objective (inf when infeasible), why it is infeasible, and the
    metrics of each scenario."""

    gains: dict
    objective: float
    reason: str
    metrics: dict = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return math.isfinite(self.objective)


@dataclass
class TuneResult:
    """Best candidate of a search and how the search went."""

    name: str
    best: Evaluation
    n_candidates: int
    n_feasible: int
    seed: int
    progress: list  # best objective after the global phase and after each local round

    def to_json(self) -> dict:
        return {
            "controller": self.name,
            "gains": self.best.gains,
            "objective": self.best.objective,
            "metrics": self.best.metrics,
            "n_candidates": self.n_candidates,
            "n_feasible": self.n_feasible,
            "seed": self.seed,
            "progress": self.progress,
            "space": {lp: {g: vars(r) for g, r in sp.items()} for lp, sp in SPACES[self.name].items()},
            "budget": {"rotor_thrust": list(ROTOR_BUDGET), "peak_tilt": TILT_BUDGET},
        }


def _gains(name: str, u: np.ndarray) -> dict:
    """Unit-cube point -> {"outer": {...}, "inner": {...}} gains of controller ``name``."""
    out: dict = {}
    i = 0
    for loop, space in SPACES[name].items():
        out[loop] = {}
        for gain, rng in space.items():
            out[loop][gain] = rng.value(float(u[i]))
            i += 1
    return out


def dimension(name: str) -> int:
    """Number of gains the search varies for controller ``name``."""
    return sum(len(space) for space in SPACES[name].values())


def judge(metrics: dict) -> tuple:
    """(objective, reason) of one candidate from its metrics per scenario; inf when infeasible."""
    for scenario, m in metrics.items():
        if m["status"] != "ok":
            return math.inf, f"{scenario}: {m['status']}"
        if breach := budget_breach(m):
            return math.inf, f"{scenario}: {breach}"
    total = sum(m["mean_abs_error"][c] for m in metrics.values() for c in TABLE_CHANNELS)
    return total, ""


class Evaluator:
    """Flies candidates of one controller in both seed scenarios, one parallel batch per call."""

    def __init__(self, name: str):
        self.name = name
        self.base = {s: build_spec(scenario_config(s, name)) for s in SCENARIOS}
        self.settings = scenario_config("normal", name).simulation.settings()

    def __call__(self, candidates: list) -> list:
        specs = []
        for gains in candidates:
            d = build(self.name, gains)
            for spec in self.base.values():
                specs.append(replace(spec, structure=spec.structure._replace(**d.codes()), gains=d.gain_rows()))
        result = simulate_batch(specs, self.settings, record=())
        out, n = [], len(self.base)
        for i, gains in enumerate(candidates):
            metrics = {
                s: run_metrics(result.metrics[n * i + j], int(result.status[n * i + j]), self.settings.dt)
                for j, s in enumerate(self.base)
            }
            objective, reason = judge(metrics)
            out.append(Evaluation(gains, objective, reason, metrics))
        return out


def _best(objective) -> str:
    """A progress line's best objective: 4 significant digits, or none before a feasible candidate."""
    return "none inside the budget yet" if objective is None else f"{objective:.4g}"


def tune(name: str, n: int = CANDIDATES, seed: int = 0, batch: int = 100, report=None) -> TuneResult:
    """Tune controller ``name`` with ``n`` candidates (module docstring); ``report(text)`` gets progress."""
    if name not in SPACES:
        raise ValueError(f"cannot tune {name!r}; tunable controllers: {', '.join(SPACES)}")
    if n < 2 or batch < 1:
        raise ValueError(f"candidates must be at least 2 (got {n}) and batch at least 1 (got {batch})")
    rng = np.random.default_rng(seed)
    dim = dimension(name)
    evaluate = Evaluator(name)
    n_global = n // 2
    from scipy.stats import qmc  # here, not at the top: scipy.stats costs every command 0.5 s to import

    points = qmc.LatinHypercube(d=dim, seed=rng).random(n_global)
    best, best_u, n_feasible = None, None, 0

    def fly(chunk):
        nonlocal best, best_u, n_feasible
        for u, ev in zip(chunk, evaluate([_gains(name, u) for u in chunk])):
            n_feasible += ev.feasible
            if ev.feasible and (best is None or ev.objective < best.objective):
                best, best_u = ev, u

    for start in range(0, n_global, batch):
        fly(points[start : start + batch])
    progress = [best.objective if best else None]
    if report:
        report(f"{name}: global phase {n_global} candidates, best {_best(progress[-1])}")
    sigma, done = SIGMA0, n_global
    while done < n:
        size = min(batch, n - done)
        if best_u is None:  # nothing feasible yet: keep sampling the whole space
            chunk = rng.random((size, dim))
        else:
            chunk = np.clip(best_u + sigma * rng.standard_normal((size, dim)), 0.0, 1.0)
        before = best.objective if best else None
        fly(chunk)
        done += size
        progress.append(best.objective if best else None)
        if report:
            report(f"{name}: {done}/{n} candidates, spread {sigma:.3g}, best {_best(progress[-1])}")
        if best_u is not None and progress[-1] == before:
            sigma *= SHRINK
    if best is None:
        raise RuntimeError(f"no candidate of {name!r} stayed inside the budget in {n} tries")
    return TuneResult(name, best, n, n_feasible, seed, progress)
