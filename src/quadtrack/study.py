"""Run a set of configurations as one batch and collect JSON-ready results."""

import os
from dataclasses import asdict, dataclass, field

from . import __version__
from .config import Config, FieldError, build_spec, shared_settings
from .layout import N_REC
from .metrics import DEFINITIONS, run_metrics
from .simulation.run import SimSettings, simulate_batch

RECORD_COPIES = 2
"""Copies of the recorded series a recording command holds at its peak: the kernel's record array and
the per-run series cut from it."""


@dataclass
class Outcome:
    """One run's results: its configuration, metrics and (when recorded) time series."""

    config: Config
    metrics: dict
    series: dict | None = None


@dataclass
class Study:
    """Results keyed by scenario, then controller."""

    runs: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    def results(self) -> dict:
        """The metrics, {scenario: {controller: metrics}}."""
        return {s: {c: o.metrics for c, o in ctrls.items()} for s, ctrls in self.runs.items()}

    def to_json(self) -> dict:
        return {
            "scenarios": self.results(),
            "settings": self.settings,
            "definitions": DEFINITIONS,
            "version": __version__,
        }


def run_study(configs: dict, record: bool = True) -> Study:
    """Simulate ``configs`` ({scenario: {controller: Config}}) in one parallel batch.

    All configurations must share the simulation settings (checked)."""
    keys = [(s, c) for s, ctrls in configs.items() for c in ctrls]
    cfgs = [configs[s][c] for s, c in keys]
    settings = shared_settings(cfgs)
    if record:
        check_record_memory(settings, len(cfgs))
    result = simulate_batch([build_spec(c) for c in cfgs], settings, record=range(len(cfgs)) if record else ())
    # "configs" hold what was asked (a preset and its overrides), "designs" the controller as flown,
    # every gain resolved: a result stays unambiguous when the presets are retuned.
    study = Study(
        settings={
            "simulation": cfgs[0].simulation.model_dump(),
            "configs": {f"{s}/{c}": configs[s][c].model_dump() for s, c in keys},
            "designs": {f"{s}/{c}": asdict(configs[s][c].controller.design()) for s, c in keys},
        }
    )
    for i, (s, c) in enumerate(keys):
        outcome = Outcome(
            cfgs[i],
            run_metrics(result.metrics[i], int(result.status[i]), settings.dt),
            result.series(i) if record else None,
        )
        study.runs.setdefault(s, {})[c] = outcome
    return study


def check_record_memory(settings: SimSettings, runs: int, available: int | None = None) -> None:
    """Refuse, before anything is allocated, to record runs whose series would not fit in memory.

    Parameters
    ----------
    settings : SimSettings
        The runs' time settings (samples recorded: n_steps // record_every + 1).
    runs : int
        How many runs are recorded.
    available : int, optional
        Bytes of memory available (default: what the system has available now).

    Raises
    ------
    FieldError
        On ``simulation.record_every``, with the size needed and the interval that fits.
    """
    samples = settings.n_steps // settings.record_every + 1
    need = RECORD_COPIES * runs * samples * N_REC * 8
    available = _available_memory() if available is None else available
    if need > available:
        every = -(-settings.record_every * need // available)  # the smallest interval that fits
        raise FieldError(
            ("simulation", "record_every"),
            f"recording {samples:,} samples of {N_REC} columns for "
            f"{runs} run(s) needs about {need / 2**30:.1f} GiB of memory and {available / 2**30:.1f} "
            f"GiB are available",
            settings.record_every,
            f"record_every >= {every}, or no --out, which records nothing",
        )


def _available_memory() -> int:
    """Bytes of memory available to a new allocation (Linux: MemAvailable), else the free pages."""
    try:
        with open("/proc/meminfo") as f:
            return next(int(line.split()[1]) * 1024 for line in f if line.startswith("MemAvailable:"))
    except (OSError, StopIteration, ValueError):
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
