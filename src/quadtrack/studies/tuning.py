"""Fair tuning: one seeded, resumable CMA-ES procedure, the same for every controller.

For a base controller the search varies the gains of its record's ``space`` (control/controllers.py,
``SPACES`` here) within their ranges, in the coordinates of the unit cube (log-uniform for gains that
span decades, linear otherwise). Gains that play the same role get the same range in every controller
(control/ranges.py): the surface slope ``c``, the observer gain ``L``, the super-twisting gains of
``sta`` and ``ppstsmc``, the reaching-law gains of ``eerl`` and ``ifpprl``. ``overrides`` turns a
point into the configuration's names (``surface.c3``, ``observer_gain``, ``law_params``), which is what
``quadtrack tune`` writes.

A candidate flies every scenario of a ``ScenarioSet`` (scenario_sets.py: the paper's two, or K runs
drawn from a study file's ``[uncertainty]``) in one parallel batch. A scenario is passed when the run
is a success (``metrics.succeeded``, the same for every controller) and keeps the shared budget
(``presets.budget_breach``); its error E is the sum of the paper's four mean errors (x, y, z in m, psi
in rad). The objective, minimised, is

    J = mean(E) + CVaR_a(E)   when every scenario is passed (CVaR_a: mean of the worst 1 - a share),
    J = FAIL_PENALTY (1 + failed / K) + J(passed ones)   when some are,
    J = FAIL_PENALTY (3 + mean shortfall)   when none is,

so success is a constraint: any candidate that passes everything beats any that does not, and among
those that do not, fewer failures win. The shortfall of a failed scenario (``shortfall``) grades how far
it was from passing, so that a search whose start fails everywhere (gains of another vehicle) still
climbs: a run that diverged scores 1 - t/(2 T) (it flew t of T s), one that completed outside its funnel
0.5 w / (1 + w) (w: how far its worst late |e|/funnel exceeds 1), one outside the budget 0.

Procedure (``tune``): CMA-ES (Hansen's ``cma``, ask/tell, bounded to the cube) from ``START``, the
paper-tuned gains, with spread ``SIGMA0``, ``population`` candidates a generation, its normal draws from
``numpy.random.default_rng(seed)``, until ``evaluations`` candidates have flown. Every generation is
appended to a state file when a folder is given; a rerun replays the saved generations (the same asks,
checked, told the saved objectives) and continues, so it ends where an uninterrupted run ends.
"""

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..control.controllers import CONTROLLERS, PAPER_TUNED, ROBUST
from ..control.design import Design
from ..control.presets import ROTOR_BUDGET, TILT_BUDGET, budget_breach, build
from ..core.jit import core_digest
from ..results.output import refuse_link, write_json
from ..simulation.metrics import TABLE_CHANNELS, run_metrics, worst_channel
from ..simulation.run import simulate_batch
from .scenario_sets import ScenarioSet, with_design

SPACES = {name: r.space for name, r in CONTROLLERS.items()}
"""Controller -> loop -> gain -> search Range (control.ranges.Range): each record's ``space``."""

EVALUATIONS, POPULATION, SCENARIO_RUNS = 240, 12, 16
"""Default budget of ``quadtrack tune``: candidates per controller, candidates per generation, and
scenarios drawn from a study file; the same for every controller."""
SIGMA0 = 0.2
"""CMA-ES initial spread, in unit-cube coordinates."""
CVAR_LEVEL = 0.8
"""a of the tail measure CVaR_a(E): the mean error of the worst 20 % of the scenarios."""
FAIL_PENALTY = 1000.0
"""Objective added per failed share of the scenarios: far above any error sum of a run that tracks."""
FORMAT = "quadtrack-tune/2"
"""Format of the state files; /2 grades the candidates that pass no scenario (``shortfall``)."""
START = {name: r.start or r.gain_sets.get(PAPER_TUNED, r.gain_sets[ROBUST]) for name, r in CONTROLLERS.items()}
"""Where CMA-ES starts, per controller: the record's ``start`` if it has one, else the paper-tuned gains,
from which the robust defaults were tuned, so that the documented command reproduces them (a record
without either: its default gains)."""


def failure(m: dict) -> str:
    """Why a run does not pass a scenario ("" when it does): no ``success`` (metrics.succeeded: it
    diverged, or an error left its prescribed funnel once the funnel had closed), or outside the shared
    budget."""
    if not m["success"]:
        return m["status"] if m["status"] != "ok" else "left the funnel's band once it had closed"
    return budget_breach(m)


def shortfall(m: dict, duration: float) -> float:
    """How far a failed run was from passing, in [0, 1] (module docstring): a diverged run by the share of
    the duration it did not fly, one that completed by how far its worst late error left its funnel."""
    flown = m["valid_until"] or 0.0
    if flown < duration * (1.0 - 1e-9):
        return 1.0 - 0.5 * flown / duration
    w = max(0.0, (worst_channel(m, "funnel_worst_late") or 0.0) - 1.0)
    return 0.5 * w / (1.0 + w)


def error(m: dict) -> float:
    """E of a run: the sum of the paper's four mean errors (x, y, z in m, psi in rad)."""
    return float(sum(m["mean_abs_error"][c] for c in TABLE_CHANNELS))


def cvar(values, level: float = CVAR_LEVEL) -> float:
    """Mean of the largest ceil((1 - level) n) of ``values`` (n of them): the tail beyond the level."""
    v = np.sort(np.asarray(values, dtype=float))[::-1]
    return float(v[: max(1, math.ceil((1.0 - level) * v.size - 1e-9))].mean())


@dataclass
class Score:
    """A candidate's outcome over a scenario set: objective J, scenarios passed, and over the passed ones
    the mean error and CVaR (None when none passed); ``reason``: the first failure."""

    objective: float
    passed: int
    scenarios: int
    mean_error: float | None
    cvar_error: float | None
    reason: str = ""

    @property
    def feasible(self) -> bool:
        return self.passed == self.scenarios


def score(metrics: list, names: list, duration: float) -> Score:
    """The Score of one candidate from its metrics per scenario (``names`` label them) of ``duration`` s."""
    reasons = [(n, failure(m)) for n, m in zip(names, metrics)]
    errors = [error(m) for m, (_, r) in zip(metrics, reasons) if not r]
    failed = len(metrics) - len(errors)
    mean = float(np.mean(errors)) if errors else None
    tail = cvar(errors) if errors else None
    if mean is not None and tail is not None:
        j = mean + tail + (FAIL_PENALTY * (1.0 + failed / len(metrics)) if failed else 0.0)
    else:
        j = FAIL_PENALTY * (3.0 + float(np.mean([shortfall(m, duration) for m in metrics])))
    first = next((f"{n}: {r}" for n, r in reasons if r), "")
    return Score(j, len(errors), len(metrics), mean, tail, first)


def gains_at(name: str, u) -> dict:
    """Unit-cube point -> {"outer": {...}, "inner": {...}} gains of controller ``name``."""
    out: dict = {}
    i = 0
    for loop, space in SPACES[name].items():
        out[loop] = {}
        for gain, rng in space.items():
            out[loop][gain] = rng.value(float(u[i]))
            i += 1
    return out


def unit_of(name: str, gains: dict) -> list:
    """The unit-cube point of ``gains`` (clipped to the ranges): the inverse of ``gains_at``."""
    return [rng.unit(gains[loop][g]) for loop, space in SPACES[name].items() for g, rng in space.items()]


def dimension(name: str) -> int:
    """Number of gains the search varies for controller ``name``."""
    return sum(len(space) for space in SPACES[name].values())


def overrides(d: Design) -> dict:
    """The ``[controller.outer]`` and ``[controller.inner]`` tables that give a preset the gains of the
    design ``d`` (the configuration's names: the cascade's ``law_params``, ``surface``, ``observer_gain``;
    another controller's own, such as the LQR's weights)."""
    return {"outer": d.outer.gains(), "inner": d.inner.gains()}


class Evaluator:
    """Flies candidate gains of one controller over a scenario set, one parallel batch per call."""

    def __init__(self, name: str, scenarios: ScenarioSet):
        scenarios.check(name)
        self.name, self.names = name, scenarios.names()
        self.specs = scenarios.specs(name)
        self.settings = scenarios.settings

    def metrics(self, candidates: list) -> list:
        """Per candidate (gains), the list of its run metrics per scenario."""
        batch = [s for gains in candidates for s in with_design(self.specs, build(CONTROLLERS[self.name], gains))]
        result = simulate_batch(batch, self.settings, record=())
        n = len(self.specs)
        return [
            [run_metrics(result.metrics[n * i + j], int(result.status[n * i + j]), self.settings.dt) for j in range(n)]
            for i in range(len(candidates))
        ]

    def __call__(self, candidates: list) -> list:
        """The Score of each candidate."""
        return [self.scored(m) for m in self.metrics(candidates)]

    def scored(self, metrics: list) -> Score:
        """The Score of one candidate's ``metrics`` per scenario."""
        return score(metrics, self.names, self.settings.duration)


@dataclass
class TuneResult:
    """The best candidate of a search and how the search went."""

    name: str
    gains: dict
    score: Score
    metrics: dict  # scenario name -> run metrics of the best candidate
    evaluations: int
    seed: int
    history: list = field(default_factory=list)  # best objective after each generation

    def to_json(self) -> dict:
        return {
            "controller": self.name,
            "gains": self.gains,
            "overrides": overrides(build(CONTROLLERS[self.name], self.gains)),
            "score": asdict(self.score),
            "evaluations": self.evaluations,
            "seed": self.seed,
            "history": self.history,
            "space": {lp: {g: vars(r) for g, r in sp.items()} for lp, sp in SPACES[self.name].items()},
            "budget": {"rotor_thrust": list(ROTOR_BUDGET), "peak_tilt": TILT_BUDGET},
            "metrics": self.metrics,
        }


class StateMismatch(Exception):
    """A state file that belongs to another tuning (other controller, scenarios, seed or kernel)."""


def manifest(name: str, scenarios: ScenarioSet, population: int, seed: int) -> dict:
    """What identifies a tuning's generations (a resumed one must match it); the budget is not part of
    it, so a rerun with more evaluations continues the same search."""
    import cma

    ident = {
        "format": FORMAT,
        "controller": name,
        "space": {lp: {g: vars(r) for g, r in sp.items()} for lp, sp in SPACES[name].items()},
        "start": START[name],
        "scenarios": scenarios.manifest(),
        "population": population,
        "sigma0": SIGMA0,
        "seed": seed,
        "cma": cma.__version__,
        "kernel": core_digest(),
    }
    return json.loads(json.dumps(ident))  # as a state file reads it back (lists, not tuples)


def _strategy(name: str, population: int, seed: int):
    import cma

    rng = np.random.default_rng(seed)
    options = {
        "bounds": [0.0, 1.0],
        "popsize": population,
        "seed": 1 + seed % (2**31 - 2),  # cma seeds its own generator too; 0 would mean "from the clock"
        "randn": lambda *shape: rng.standard_normal(shape),
        "verbose": -9,
        "tolfun": 0.0,
        "tolx": 0.0,
        "tolflatfitness": 10**9,
        "tolstagnation": 10**9,
        "tolfunhist": 0.0,
    }
    return cma.CMAEvolutionStrategy(unit_of(name, START[name]), SIGMA0, options)


def tune(
    name: str,
    scenarios: ScenarioSet,
    evaluations: int = EVALUATIONS,
    population: int = POPULATION,
    seed: int = 0,
    state=None,
    on_generation=None,
) -> TuneResult:
    """Tune controller ``name`` on ``scenarios`` (module docstring).

    Parameters
    ----------
    name : str
        A base controller (``SPACES``).
    scenarios : ScenarioSet
        The training scenarios.
    evaluations, population : int
        Candidates in all (a multiple of ``population``) and per generation.
    seed : int
        Seed of the search.
    state : path, optional
        State file: its saved generations are replayed and every new one is appended, so a rerun
        continues; StateMismatch when it belongs to another tuning.
    on_generation : callable, optional
        Called with the number of candidates of each generation, replayed or flown.

    Returns
    -------
    TuneResult
    """
    if name not in SPACES:
        raise ValueError(f"cannot tune {name!r}; tunable controllers: {', '.join(SPACES)}")
    _check_budget(evaluations, population)
    evaluate = Evaluator(name, scenarios)
    ident = manifest(name, scenarios, population, seed)
    saved = _load(state, ident)
    es = _strategy(name, population, seed)
    done: list = []
    best_u, best_j, history = None, math.inf, []
    for g in range(evaluations // population):
        x = np.asarray(es.ask())
        f = _objectives(g, x, saved, state, lambda x: [s.objective for s in evaluate([gains_at(name, u) for u in x])])
        es.tell(list(x), f)
        done.append({"x": x.tolist(), "f": list(f)})
        if g >= len(saved) and state is not None:
            write_json(state, {"manifest": ident, "generations": done}, force=True)
        k = int(np.argmin(f))
        if f[k] < best_j:
            best_u, best_j = x[k], f[k]
        history.append(best_j)
        if on_generation:
            on_generation(population)
    gains = gains_at(name, best_u)
    metrics = evaluate.metrics([gains])[0]
    return TuneResult(
        name, gains, evaluate.scored(metrics), dict(zip(evaluate.names, metrics)), evaluations, seed, history
    )


def _check_budget(evaluations: int, population: int) -> None:
    """Refuse a search that is not whole generations of at least two candidates."""
    if population < 2 or evaluations < population or evaluations % population:
        raise ValueError(
            f"evaluations ({evaluations}) must be a positive multiple of the population ({population}) >= 2"
        )


def _objectives(g: int, x, saved: list, state, fly) -> list:
    """The objectives of generation ``g``'s candidates ``x``: replayed from ``saved`` (which must have asked
    the same candidates), else flown by ``fly``."""
    if g >= len(saved):
        return fly(x)
    if not np.array_equal(x, np.asarray(saved[g]["x"])):
        raise StateMismatch(f"{state}: generation {g} does not replay (another version of cma or numpy?)")
    return saved[g]["f"]


def _load(state, ident: dict) -> list:
    """The saved generations of the state file ``state`` ([] when there is none)."""
    if state is None or not refuse_link(state).exists():
        return []
    if not Path(state).is_file():  # a folder, or a FIFO that would wait for a writer
        raise StateMismatch(f"{state}: not a regular file")
    data = json.loads(Path(state).read_text(encoding="utf-8"))
    if data.get("manifest") != ident:
        theirs = data.get("manifest", {})
        differ = sorted(k for k in ident.keys() | theirs.keys() if ident.get(k) != theirs.get(k))
        raise StateMismatch(f"{state}: holds another tuning (it differs in {', '.join(differ)})")
    return data["generations"]
