"""Monte-Carlo robustness studies: many runs of one or more controllers under drawn uncertainty.

A study file is a run configuration (``config.Config``: the nominal plant, the controller's model, the
reference, the disturbance, the initial state, the simulation) with one more section, ``[uncertainty]``,
that says what varies from run to run and how (``UncertaintyConfig``). The draws change the plant's
truth only; the controller keeps its nominal model. Run i draws from its own generator,
``numpy.random.default_rng([seed, i])``, so its draws depend on the study seed and i alone: not on the
number of runs, the chunking, the thread count or the backend, and every controller of a study flies
the same draws.

The runs are simulated in chunks of consecutive run indices (``plan_chunks``); ``simulate_chunk`` is the
unit of work, the same in-process and on a Dask worker. ``chunk_rows`` turns its output into table
rows, ``summarize`` the table into statistics per controller.
"""

import csv
import io
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import Field, model_validator

from . import __version__
from . import layout as L
from .control.presets import ROTOR_BUDGET, TILT_BUDGET, budget_breach
from .config import Config, FieldError, Real, _Section, build_spec, shared_settings
from .disturbances import PARAMETERS as DIST_PARAMETERS
from .metrics import DEFINITIONS, run_metrics, worst_channel
from .output import OutputExists, atomic_path, claim, write_json, write_text
from .reports.montecarlo import markdown_summary
from .jit import core_digest
from .simulation.monitor import TILT_LIMIT
from .simulation.run import RunSpec, SimSettings, simulate_batch

Range = tuple[Real, Real]
"""A closed interval [low, high] of a uniform draw; low = high fixes the value."""

NOMINAL, NO_OFFSET = (1.0, 1.0), (0.0, 0.0)


class UncertaintyConfig(_Section):
    """What varies between the runs of a study, each drawn uniformly and independently per run.

    mass_scale: the plant's mass is multiplied by a draw from this range; inertia_scale: each of
    ix, iy, iz by its own draw. disturbance_amplitude_scale multiplies the disturbance's a, b and
    offset, disturbance_frequency_scale its omega, and disturbance_phase (rad) is added to its phase,
    one draw per run for every disturbed channel. initial_position (m) and initial_attitude (rad) are
    offsets added to each coordinate of the initial position and of (phi, theta, psi), one draw per
    coordinate. noise_* are the standard deviations of white Gaussian noise on the state the controller
    measures (position m, attitude rad, velocity m/s, Euler rates rad/s), drawn anew at every control step.
    """

    mass_scale: Range = NOMINAL
    inertia_scale: Range = NOMINAL
    disturbance_amplitude_scale: Range = NOMINAL
    disturbance_frequency_scale: Range = NOMINAL
    disturbance_phase: Range = NO_OFFSET
    initial_position: Range = NO_OFFSET
    initial_attitude: Range = NO_OFFSET
    noise_position: Real = Field(0.0, ge=0)
    noise_attitude: Real = Field(0.0, ge=0)
    noise_velocity: Real = Field(0.0, ge=0)
    noise_rates: Real = Field(0.0, ge=0)

    @model_validator(mode="after")
    def _ranges(self):
        for name in RANGES:
            lo, hi = getattr(self, name)
            if not lo <= hi:
                raise FieldError((name,), "low end above high end", [lo, hi], "[low, high] with low <= high")
            if name in SCALES and not lo > 0:
                raise FieldError((name,), "a scale must be positive", [lo, hi], "0 < low <= high")
        lo, hi = self.initial_attitude
        if not max(-lo, hi) < TILT_LIMIT:
            raise FieldError(("initial_attitude",), "tilts the vehicle over", [lo, hi],
                             f"|offset| < {TILT_LIMIT:.6g} rad")
        return self

    def sigma(self) -> np.ndarray:
        """Noise standard deviations in the state layout (``layout.N_NOISE`` slots)."""
        return np.repeat([self.noise_position, self.noise_attitude, self.noise_velocity, self.noise_rates], 3)


RANGES = ("mass_scale", "inertia_scale", "disturbance_amplitude_scale", "disturbance_frequency_scale",
          "disturbance_phase", "initial_position", "initial_attitude")
SCALES = ("mass_scale", "inertia_scale", "disturbance_amplitude_scale", "disturbance_frequency_scale")

DRAWS = (("mass_scale", "mass_scale", 1), ("inertia_scale", ("ix_scale", "iy_scale", "iz_scale"), 3),
         ("disturbance_amplitude_scale", "disturbance_amplitude_scale", 1),
         ("disturbance_frequency_scale", "disturbance_frequency_scale", 1),
         ("disturbance_phase", "disturbance_phase", 1),
         ("initial_position", ("dx0", "dy0", "dz0"), 3), ("initial_attitude", ("dphi0", "dtheta0", "dpsi0"), 3))
"""Per run, in draw order: the uncertainty range, the table column(s) of its draws, how many draws."""
DRAW_COLUMNS = tuple(c for _, cols, n in DRAWS for c in ((cols,) if n == 1 else cols)) + ("noise_seed",)


class StudyConfig(Config):
    """A study file: a run configuration and its ``[uncertainty]``."""

    uncertainty: UncertaintyConfig = Field(default_factory=UncertaintyConfig)

    @model_validator(mode="after")
    def _uncertainty_applies(self):
        u = self.uncertainty
        if self.disturbance.kind == "none":
            for name in ("disturbance_amplitude_scale", "disturbance_frequency_scale", "disturbance_phase"):
                if getattr(u, name) != UncertaintyConfig.model_fields[name].default:
                    raise FieldError(("uncertainty", name), "there is no disturbance to vary", getattr(u, name),
                                     "only with [disturbance] kind = 'seed' or 'harmonic'")
        return self

    def nominal(self, controller: str | None = None) -> Config:
        """The run configuration without the uncertainty, flown by ``controller`` (default: the file's
        controller, with its gain overrides; another preset flies with its own gains)."""
        data = self.model_dump(exclude={"uncertainty"})
        if controller is not None and controller != self.controller.name:
            data["controller"] = {**data["controller"], "name": controller, "outer": {}, "inner": {}}
        return Config(**data)


def draw(uncertainty: UncertaintyConfig, seed: int, runs) -> dict:
    """The draws of the run indices ``runs``: column name -> array (``DRAW_COLUMNS``)."""
    rows = []
    for i in runs:
        rng = np.random.default_rng([seed, i])
        row = []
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
    """``spec`` with the plant, disturbance, initial state and noise of row j of ``draws``."""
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
    return replace(spec, plant=plant, dist=dist, x0=x0, noise=sigma, seed=int(draws["noise_seed"][j]))


@dataclass(frozen=True)
class Plan:
    """A study: the nominal configuration of each controller (same draws for all), the uncertainty,
    the number of runs and the seed."""

    configs: dict  # controller name -> nominal Config, in table order
    uncertainty: UncertaintyConfig
    runs: int
    seed: int

    def __post_init__(self):
        if self.runs < 1:
            raise FieldError(("runs",), "a study needs at least one run", self.runs, "runs >= 1")
        if not 0 <= self.seed < 2**63:
            raise FieldError(("seed",), "out of range", self.seed, "0 <= seed < 2**63")
        shared_settings(self.configs.values())
        for config in self.configs.values():
            _check_offsets(config, self.uncertainty)

    @property
    def controllers(self) -> tuple:
        return tuple(self.configs)

    @property
    def settings(self) -> SimSettings:
        return shared_settings(self.configs.values())

    def specs(self) -> dict:
        return {name: build_spec(c) for name, c in self.configs.items()}

    def manifest(self) -> dict:
        """What identifies the study's results (the resumption of an interrupted study must match it)."""
        return {"format": FORMAT, "runs": self.runs, "seed": self.seed, "controllers": list(self.controllers),
                "configs": {n: c.model_dump() for n, c in self.configs.items()},
                "uncertainty": self.uncertainty.model_dump(), "kernel": core_digest()}


FORMAT = "quadtrack-montecarlo/1"


def _check_offsets(config: Config, u: UncertaintyConfig) -> None:
    """Refuse initial offsets that can start a run outside a funnel of its controller."""
    from .config import check_initial_funnel

    spec = build_spec(config)
    for pos, att in zip(u.initial_position, u.initial_attitude):
        for s in (L.PHI, L.THETA):
            if not abs(spec.x0[s] + att) < TILT_LIMIT:
                raise FieldError(("uncertainty", "initial_attitude"), "tilts the vehicle over",
                                 list(u.initial_attitude), f"|{L.STATE_NAMES[s]}(0) + offset| < {TILT_LIMIT:.6g} rad")
        x0 = spec.x0.copy()
        x0[L.X : L.Z + 1] += pos
        x0[L.PSI] += att
        try:
            check_initial_funnel(replace(spec, x0=x0))
        except FieldError as exc:
            field = "initial_position" if exc.path[1] == "position" else "initial_attitude"
            raise FieldError(("uncertainty", field), f"can start a run of {config.controller.name} outside a "
                             f"funnel: {exc.problem} ({exc.allowed})", list(getattr(u, field)),
                             "offsets that keep every initial error inside its funnel") from None


def plan_chunks(runs: int, chunk_size: int) -> list:
    """Consecutive run ranges of at most ``chunk_size`` runs."""
    return [range(a, min(a + chunk_size, runs)) for a in range(0, runs, chunk_size)]


def simulate_chunk(specs: dict, draws: dict, sigma: np.ndarray, settings: SimSettings):
    """Simulate the runs of one chunk for every controller: ``specs`` are the nominal RunSpecs by
    controller, ``draws`` the chunk's draws. Returns (metrics, status), controller-major."""
    n = len(draws["noise_seed"])
    batch = [perturbed(spec, draws, j, sigma) for spec in specs.values() for j in range(n)]
    result = simulate_batch(batch, settings)
    return result.metrics, result.status


def flatten(d: dict, prefix: str = "") -> dict:
    """Nested metrics as one level, ``{"a": {"x": 1}}`` -> ``{"a_x": 1}``; a list of names (such as
    the channels that never rose) as one comma-separated string, a table cell."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flatten(v, f"{prefix}{k}_"))
        else:
            out[f"{prefix}{k}"] = ",".join(v) if isinstance(v, list) else v
    return out


def run_row(metrics: dict) -> dict:
    """The table columns of one run's metrics: flattened, the worst funnel use and the success flag."""
    row = flatten({k: v for k, v in metrics.items() if k != "status_text"})
    for key in ("funnel_worst", "funnel_worst_late"):
        row[f"{key}_max"] = worst_channel(metrics, key)
    row["success"] = not metrics["diverged"] and metrics["funnel_exits"] == 0
    row["within_budget"] = not metrics["diverged"] and not budget_breach(metrics)
    return row


def chunk_rows(plan: Plan, runs: range, draws: dict, metrics: np.ndarray, status: np.ndarray) -> list:
    """Table rows of a simulated chunk, ordered by run then controller."""
    n, dt = len(runs), plan.settings.dt
    rows = []
    for j, i in enumerate(runs):
        for c, name in enumerate(plan.controllers):
            b = c * n + j
            row = {"run": i, "controller": name}
            row.update({col: draws[col][j].item() for col in DRAW_COLUMNS})
            row.update(run_row(run_metrics(metrics[b], int(status[b]), dt)))
            rows.append(row)
    return rows


PERCENTILES = (5, 95)
SUMMARY_SKIP = {"run", "noise_seed", "success", "within_budget", "diverged", "status"}
"""Columns that are not figures of merit (identifiers and flags)."""


def summarize(rows: list, plan: Plan) -> dict:
    """Per controller: the success rate (neither divergence nor funnel exit), the divergence count, and
    for every numeric column its mean, median and 5th / 95th percentile (numpy's linear interpolation)
    over the runs that did not diverge and have a value."""
    out = {}
    numeric = [k for k, v in rows[0].items() if k not in SUMMARY_SKIP and not isinstance(v, (str, bool))]
    for name in plan.controllers:
        mine = [r for r in rows if r["controller"] == name]
        kept = [r for r in mine if not r["diverged"]]
        stats = {}
        for col in numeric:
            values = np.array([r[col] for r in kept if r[col] is not None], dtype=float)
            values = values[np.isfinite(values)]
            if values.size == 0:
                stats[col] = {"mean": None, "median": None, "p5": None, "p95": None, "n": 0}
                continue
            lo, hi = np.percentile(values, PERCENTILES)
            stats[col] = {"mean": float(values.mean()), "median": float(np.median(values)),
                          "p5": float(lo), "p95": float(hi), "n": int(values.size)}
        statuses = {}
        for r in mine:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        out[name] = {"runs": len(mine), "success_rate": sum(r["success"] for r in mine) / len(mine),
                     "within_budget_rate": sum(r["within_budget"] for r in mine) / len(mine),
                     "diverged": len(mine) - len(kept), "statuses": statuses, "metrics": stats}
    return {"controllers": out, "runs": plan.runs, "seed": plan.seed,
            "uncertainty": plan.uncertainty.model_dump(),
            "simulation": next(iter(plan.configs.values())).simulation.model_dump(),
            "definitions": {**DEFINITIONS, **SUMMARY_DEFINITIONS}, "version": __version__}


SUMMARY_DEFINITIONS = {
    "success_rate": "share of runs that neither diverged nor left a funnel",
    "within_budget_rate": f"share of runs that did not diverge and kept every rotor thrust in {list(ROTOR_BUDGET)} N "
                          f"and the peak tilt at most {TILT_BUDGET} rad (the tuning budget)",
    "statistics": "mean, median, 5th and 95th percentile over the runs that did not diverge and have the "
                  "figure (max rise: the runs in which every channel rose; summary.json gives each count n)",
    "funnel_worst_max": "max over the channels and the run of |e| / funnel bound (< 1 inside); often set "
                        "at t = 0 by the initial error",
    "funnel_worst_late_max": f"max over the channels of |e| / funnel bound once each funnel has closed "
                             f"(rho <= {L.FUNNEL_CLOSED:g} rhoinf): how much of the prescribed steady-state band "
                             "the error uses",
}

# --- execution: chunk by chunk, in-process or on a Dask cluster, with the chunks kept on disk ---------

DEFAULT_CHUNK_SIZE = 50
"""Runs per chunk (times the number of controllers per compiled batch)."""
RESULT_FILES = ("runs.csv", "runs.parquet", "summary.json", "summary.md")


@dataclass
class Folder:
    """A study's output folder: ``study.json`` (the manifest), ``chunks/`` (one Parquet file per
    finished chunk) and, once every chunk is done, the ``RESULT_FILES``."""

    path: Path

    @property
    def manifest_path(self) -> Path:
        return self.path / "study.json"

    def chunk_path(self, c: int) -> Path:
        return self.path / "chunks" / f"chunk-{c:06d}.parquet"

    def open(self, manifest: dict, resume: bool, force: bool) -> int:
        """Claim the folder for ``manifest`` (its chunk size may be None on resumption: the stored one
        is kept). Returns the chunk size. A folder holding another study, or this one without
        ``resume``, is refused unless ``force``, which clears its chunks."""
        old = json.loads(self.manifest_path.read_text()) if self.manifest_path.exists() else None
        if old is not None and resume and not force:
            wanted = json.loads(json.dumps({**manifest, "chunk_size": manifest["chunk_size"] or old.get("chunk_size")}))
            if wanted != old:
                diff = sorted(k for k in set(wanted) | set(old) if wanted.get(k) != old.get(k))
                what = " and ".join(filter(None, (", ".join(diff[:-1]), diff[-1])))  # "a, b and c"
                raise OutputExists(f"{self.path} holds a different study (it differs in {what}); resume "
                                   f"with the same file and options, or pass --force to start over")
            return old["chunk_size"]
        if old is not None and not force:
            raise OutputExists(f"{self.path} holds a study; pass --resume to continue it or --force to start over")
        claim([self.path / name for name in RESULT_FILES], force or resume)
        for stale in (self.path / "chunks").glob("chunk-*.parquet"):
            stale.unlink()
        manifest = {**manifest, "chunk_size": manifest["chunk_size"] or DEFAULT_CHUNK_SIZE}
        write_json(self.manifest_path, manifest, force=True)
        return manifest["chunk_size"]

    def done(self, n_chunks: int) -> list:
        return [c for c in range(n_chunks) if self.chunk_path(c).exists()]

    def write_chunk(self, c: int, rows: list) -> None:
        with atomic_path(self.chunk_path(c), force=True) as tmp:
            pq.write_table(_table(rows), tmp)

    def read_chunks(self, n_chunks: int) -> list:
        return [row for c in range(n_chunks) for row in pq.read_table(self.chunk_path(c)).to_pylist()]

    def write_results(self, rows: list, summary: dict) -> None:
        with atomic_path(self.path / "runs.parquet", force=True) as tmp:
            pq.write_table(_table(rows), tmp)
        write_text(self.path / "runs.csv", _csv(rows), force=True)
        write_json(self.path / "summary.json", summary, force=True)
        write_text(self.path / "summary.md", markdown_summary(summary), force=True)


def _arrow_type(value):
    if isinstance(value, bool):
        return pa.bool_()
    if isinstance(value, int):
        return pa.int64()
    if isinstance(value, str):
        return pa.string()
    return pa.float64()  # a float, or None for a figure that does not exist in this run


def _table(rows: list):
    names = list(rows[0])
    schema = pa.schema([(n, _arrow_type(rows[0][n])) for n in names])
    return pa.Table.from_pylist(rows, schema=schema)


def _csv(rows: list) -> str:
    """CSV with one header line; floats with repr (17 significant digits, read back exactly), a missing
    figure as an empty field, flags as true/false."""
    def cell(v):
        if v is None:
            return ""
        if isinstance(v, bool):
            return "true" if v else "false"
        return repr(v) if isinstance(v, float) else str(v)

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(rows[0])
    writer.writerows([cell(v) for v in r.values()] for r in rows)
    return buf.getvalue()


def run_study(plan: Plan, chunk_size: int | None = None, out=None, resume: bool = False, force: bool = False,
              scheduler: str | None = None, on_chunk=None) -> tuple:
    """Simulate ``plan`` chunk by chunk and return ``(rows, summary)``.

    With ``out`` (a folder), each finished chunk is written at once (atomically) and ``resume``
    skips the chunks already there, so an interrupted study continues where it stopped and ends with
    the same table; the results are written when every chunk is done. With ``scheduler`` (an address),
    the chunks run on that Dask distributed cluster, else in this process on numba's threads.
    ``on_chunk(n_runs)`` is called per finished chunk.
    """
    folder = Folder(Path(out)) if out is not None else None
    manifest = {**plan.manifest(), "chunk_size": chunk_size}
    if folder is not None:
        chunk_size = folder.open(manifest, resume, force)
    chunk_size = chunk_size or DEFAULT_CHUNK_SIZE
    chunks = plan_chunks(plan.runs, chunk_size)
    done = set(folder.done(len(chunks))) if folder is not None else set()
    progress = on_chunk or (lambda n: None)
    for c in sorted(done):
        progress(len(chunks[c]))
    kept = {}

    def finish(c, draws, metrics, status):
        rows = chunk_rows(plan, chunks[c], draws, metrics, status)
        if folder is not None:
            folder.write_chunk(c, rows)
        else:
            kept[c] = rows
        progress(len(chunks[c]))

    todo = [c for c in range(len(chunks)) if c not in done]
    specs, sigma, settings = plan.specs(), plan.uncertainty.sigma(), plan.settings
    if scheduler is None:
        for c in todo:
            draws = draw(plan.uncertainty, plan.seed, chunks[c])
            finish(c, draws, *simulate_chunk(specs, draws, sigma, settings))
    else:
        _run_distributed(scheduler, todo, lambda c: draw(plan.uncertainty, plan.seed, chunks[c]),
                         specs, sigma, settings, finish)
    rows = folder.read_chunks(len(chunks)) if folder is not None else [r for c in sorted(kept) for r in kept[c]]
    summary = summarize(rows, plan)
    if folder is not None:
        folder.write_results(rows, summary)
    return rows, summary


SCHEDULER_TIMEOUT = "10s"
"""How long to try to reach a Dask scheduler before giving up."""


def _run_distributed(address, todo, draws_of, specs, sigma, settings, finish) -> None:
    """Run the chunks ``todo`` on the Dask cluster at ``address``; ``finish`` each as it completes."""
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ImportError("--scheduler needs dask.distributed: pip install 'quadtrack[distributed]'") from None
    try:
        client = Client(address, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(f"cannot reach the Dask scheduler at {address} ({exc})") from None
    with client:
        futures = {}
        for c in todo:
            draws = draws_of(c)
            futures[client.submit(simulate_chunk, specs, draws, sigma, settings, pure=False)] = (c, draws)
        try:
            for future in as_completed(futures):
                c, draws = futures[future]
                finish(c, draws, *future.result())
        finally:
            client.cancel(list(futures))
