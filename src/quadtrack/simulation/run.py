"""Run API: pack runs into the kernel's arrays, call the compiled kernel, unpack the results.

A ``RunSpec`` is one fully numeric configuration (what the kernel sees for one run); ``simulate``
runs one spec and ``simulate_batch`` a list of specs, in parallel.
"""

from dataclasses import dataclass, field

import numpy as np

from ..control.modules import N_CPARAM
from ..core.layout import (
    M_N_SAMPLES,
    M_T_END,
    M_T_STATUS,
    N_DIST,
    N_FUNNEL,
    N_METRIC,
    N_NOISE,
    N_PLANT,
    N_REC,
    N_REF,
    N_SIM,
    N_STATE,
    N_TRUTH,
    REC_COLUMNS,
    S_DT,
    S_NSTEP,
    S_NSUB,
    S_REC_EVERY,
    ST_OK,
    STATUS_NAMES,
)
from .kernel import Structure, run_batch
from .registry import check_structure


@dataclass(frozen=True)
class SimSettings:
    """Time settings shared by every run of a batch.

    dt: control period (s), the plant is stepped n_sub times per period by RK4; duration (s);
    record_every: keep one recorded sample every that many control steps.
    """

    dt: float = 1e-3
    duration: float = 20.0
    n_sub: int = 1
    record_every: int = 1

    @property
    def n_steps(self) -> int:
        """Control steps after t = 0 (the run has n_steps + 1 samples)."""
        return int(round(self.duration / self.dt))

    def array(self) -> np.ndarray:
        a = np.zeros(N_SIM)
        a[S_DT], a[S_NSTEP], a[S_NSUB], a[S_REC_EVERY] = self.dt, self.n_steps, self.n_sub, self.record_every
        return a


@dataclass(frozen=True, eq=False)
class RunSpec:
    """One run in the kernel's terms: structure codes and the numeric arrays (core/layout.py)."""

    structure: Structure
    plant: np.ndarray  # (N_TRUTH,) truth
    model: np.ndarray  # (N_PLANT,) the controller's belief
    params: np.ndarray  # (N_CPARAM,) the controller's parameter row (its module's layout)
    funnel: np.ndarray  # (6, N_FUNNEL) the prescribed funnel the monitor judges the run against
    ref: np.ndarray  # (N_REF,)
    dist: np.ndarray  # (6, N_DIST)
    x0: np.ndarray  # (12,)
    noise: np.ndarray = field(default_factory=lambda: np.zeros(N_NOISE))  # (N_NOISE,) std of the measured state
    seed: int = 0  # seed of the measurement noise and the wind, 0 <= seed < 2**63

    def __post_init__(self):
        check_structure(self.structure)
        if not 0 <= self.seed < 2**63:
            raise ValueError(f"RunSpec.seed must be in [0, 2**63), got {self.seed}")
        shapes = {
            "plant": (N_TRUTH,),
            "model": (N_PLANT,),
            "params": (N_CPARAM,),
            "funnel": (6, N_FUNNEL),
            "ref": (N_REF,),
            "dist": (6, N_DIST),
            "x0": (N_STATE,),
            "noise": (N_NOISE,),
        }
        for name, shape in shapes.items():
            if np.shape(getattr(self, name)) != shape:
                raise ValueError(f"RunSpec.{name} must have shape {shape}, got {np.shape(getattr(self, name))}")


@dataclass
class BatchResult:
    """Kernel outputs: metrics (N, N_METRIC) in layout M_*, status codes (N,), and the recorded series
    (n_rec, n_samples, N_REC) of the runs listed in ``recorded`` (their batch indices, in order)."""

    metrics: np.ndarray
    status: np.ndarray
    records: np.ndarray
    recorded: tuple
    settings: SimSettings

    def status_name(self, i: int) -> str:
        return STATUS_NAMES[int(self.status[i])]

    def series(self, i: int) -> dict:
        """Recorded time series of batch run i as a dict of column name -> array, cut at its last
        valid sample (a run that stopped early has no samples after it)."""
        row = self.recorded.index(i)
        m = self.metrics[i]
        last = int(m[M_N_SAMPLES]) - 1  # the last step folded into the metrics
        if self.status[i] != ST_OK and m[M_T_STATUS] == m[M_T_END]:
            last -= 1  # a run stopped inside a step: its last sample was measured but not recorded
        n = last // self.settings.record_every + 1 if last >= 0 else 0
        data = self.records[row, :n]
        return {name: data[:, j].copy() for j, name in enumerate(REC_COLUMNS)}


def simulate_batch(specs, settings: SimSettings = SimSettings(), record=()) -> BatchResult:
    """Simulate runs in parallel; ``record`` lists the batch indices whose full time series to keep."""
    specs = list(specs)
    if not specs:
        raise ValueError("simulate_batch needs at least one run")
    n = len(specs)
    codes = np.array([tuple(s.structure) for s in specs], dtype=np.int64)
    stack = {
        name: np.ascontiguousarray(np.stack([getattr(s, name) for s in specs]), dtype=np.float64)
        for name in ("plant", "model", "params", "funnel", "ref", "dist", "x0", "noise")
    }
    seeds = np.array([s.seed for s in specs], dtype=np.int64)
    record = tuple(int(i) for i in record)
    rec_slot = np.full(n, -1, dtype=np.int64)
    for row, i in enumerate(record):
        rec_slot[i] = row
    n_samples = settings.n_steps // settings.record_every + 1
    records = np.zeros((len(record), n_samples, N_REC))
    metrics = np.zeros((n, N_METRIC))
    status = np.zeros(n, dtype=np.int64)
    run_batch(
        codes,
        stack["plant"],
        stack["model"],
        stack["params"],
        stack["funnel"],
        stack["ref"],
        stack["dist"],
        settings.array(),
        stack["x0"],
        stack["noise"],
        seeds,
        rec_slot,
        records,
        metrics,
        status,
    )
    return BatchResult(metrics, status, records, record, settings)


def simulate(spec: RunSpec, settings: SimSettings = SimSettings(), record=True) -> BatchResult:
    """Simulate one run (recording its time series unless ``record`` is False)."""
    return simulate_batch([spec], settings, record=(0,) if record else ())
