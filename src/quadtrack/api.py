"""The Python API: configurations in, runs out.

>>> import quadtrack
>>> run = quadtrack.simulate(quadtrack.load_config({"disturbance": {"kind": "paper"}}))
>>> run.status, round(run.metrics["mean_abs_error"]["z"], 4)
('ok', 0.0098)

``simulate`` flies the configured controller in the compiled kernel, or any controller object of the
``reset``/``step`` contract (``simulation/stepped.py``) from Python on the same plant, monitor and
metrics; ``simulate_many`` runs a list of configurations as one parallel batch.
"""

import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ._version import __version__
from .config import Config, FieldError, build_spec, shared_settings
from .core.layout import N_REC
from .core.validation import controller_object, flag, path_like, plain_name
from .objects import as_config
from .simulation.metrics import DEFINITIONS, run_metrics
from .simulation.run import BatchResult, SimSettings, simulate_batch
from .simulation.stepped import fly


def load_config(source) -> Config:
    """A validated configuration from a TOML file's path, a dict of sections, a controller preset's
    name (``"ppstsmc"``, ``"pid"``, ...) or a ``Config``; every field left out takes the paper's value.

    Raises pydantic's ``ValidationError`` (``quadtrack.config.explain`` gives its one line) or
    ``ConfigFileError`` for a file that cannot be read."""
    return as_config(source)


@dataclass
class Run:
    """One simulated run: its configuration, metrics (``quadtrack.simulation.metrics.DEFINITIONS``) and, when
    recorded, its time series (column name -> array, ``layout.REC_COLUMNS``)."""

    config: Config
    metrics: dict
    series: dict | None = None

    @property
    def status(self) -> str:
        """``"ok"``, or why the run stopped (``layout.STATUS_NAMES``)."""
        return self.metrics["status"]

    @property
    def controller(self) -> str:
        return self.config.controller.name

    def _repr_html_(self) -> str:
        """The run in a notebook: status, headline metrics and, when recorded, a small figure of the errors."""
        from .reports.notebook import run_html

        return run_html(self.controller, self.metrics, self.series)

    def to_pandas(self):
        """The time series as a pandas DataFrame indexed by t (s); its ``attrs`` carry the run's status
        and ``success`` (``metrics.succeeded``)."""
        import pandas as pd

        series = self._series()
        frame = pd.DataFrame({k: v for k, v in series.items() if k != "t"}, index=pd.Index(series["t"], name="t"))
        frame.attrs.update(status=self.metrics["status"], success=self.metrics["success"])
        return frame

    def recorded(self, scenario: str = "run"):
        """The run as a ``saved.RecordedRun`` named ``scenario``: what ``save`` writes and ``plot`` draws."""
        from .results import saved

        self._series()
        return saved.from_run(scenario, self.controller, self)

    def save(self, stem, kinds=("npz",), force: bool = False) -> list:
        """Save as a saved run (``docs/saved-runs.md``): ``stem.npz`` and the exports listed in ``kinds``
        (``"csv"``, ``"mat"``); returns the paths."""
        from .results import saved

        name = plain_name(Path(path_like("stem", stem)).name, "stem")  # what ``quadtrack plot`` reads back
        return saved.save(self.recorded(name), stem, kinds, flag("force", force))

    def plot(self, folder, names=None, force: bool = False, formats=("png", "svg")) -> list:
        """Draw the run's figures (those of ``quadtrack plot``; ``names`` a selection of them, such as
        ``("tracking", "errors")``) as ``formats`` (PNG and SVG) into ``folder``; returns the paths."""
        import matplotlib.pyplot as plt

        from .reports import figures

        recorded = self.recorded()
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        paths = []
        for name, _caption, build in figures.plan([recorded]):
            if names is not None and name not in names:
                continue
            fig = build()
            paths += figures.save(fig, folder / name, force, formats)
            plt.close(fig)
        return paths

    def _series(self) -> dict:
        if self.series is None:
            raise ValueError("this run was simulated with record=False: it has metrics but no time series")
        return self.series


def _run(config: Config, result: BatchResult, i: int) -> Run:
    series = result.series(i) if i in result.recorded else None
    return Run(config, run_metrics(result.metrics[i], int(result.status[i]), result.settings.dt), series)


def simulate(config, controller=None, record: bool = True) -> Run:
    """Simulate one configured run (anything ``load_config`` takes).

    ``controller``: None flies the configured controller in the compiled kernel; an object with
    ``reset(measurement, t)`` and ``step(t, measurement, reference) -> rotor thrusts`` is flown from
    Python in its place (``docs/python-api.md``), judged by the same monitor. ``record``: keep the time
    series."""
    config = as_config(config)
    record = flag("record", record)
    spec, settings = build_spec(config), config.simulation.settings()
    if controller is None:
        result = simulate_batch([spec], settings, record=(0,) if record else ())
    else:
        result = fly(spec, settings, controller_object("controller", controller), record)
    return _run(config, result, 0)


def simulate_many(configs, controller=None, record: bool = False) -> list:
    """Simulate several configurations (sharing their ``[simulation]`` settings) and return their runs
    in order. Without ``controller`` they run as one parallel compiled batch; ``controller`` is a
    function config -> controller object, called once per run, whose controllers fly from Python."""
    configs = [as_config(c) for c in configs]
    if not configs:
        raise ValueError("simulate_many needs at least one configuration")
    if controller is not None:
        if not callable(controller):
            raise TypeError(
                f"controller must be a function config -> controller object, got {type(controller).__name__}"
            )
        return [simulate(c, controller(c), record) for c in configs]
    result = simulate_batch(
        [build_spec(c) for c in configs], shared_settings(configs), record=range(len(configs)) if record else ()
    )
    return [_run(c, result, i) for i, c in enumerate(configs)]


RECORD_COPIES = 2
"""Copies of the recorded series a recording command holds at its peak: the kernel's record array and
the per-run series cut from it."""


@dataclass
class Grid:
    """The runs of ``simulate_grid``, keyed by scenario, then controller."""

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


def simulate_grid(configs: dict, record: bool = True) -> Grid:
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
    grid = Grid(
        settings={
            "simulation": cfgs[0].simulation.model_dump(),
            "configs": {f"{s}/{c}": configs[s][c].model_dump() for s, c in keys},
            "designs": {f"{s}/{c}": asdict(configs[s][c].controller.design()) for s, c in keys},
        }
    )
    for i, (s, c) in enumerate(keys):
        run = Run(
            cfgs[i],
            run_metrics(result.metrics[i], int(result.status[i]), settings.dt),
            result.series(i) if record else None,
        )
        grid.runs.setdefault(s, {})[c] = run
    return grid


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


class Summary(dict):
    """A Monte-Carlo study's summary (the dict of summary.json, ``montecarlo.summarize``), which Jupyter
    shows as the outcomes and headline figures per controller and a small figure of their spread."""

    def _repr_html_(self) -> str:
        from .reports.notebook import summary_html

        return summary_html(self)


def montecarlo(plan, **options) -> Summary:
    """Run the Monte-Carlo study ``plan`` (``montecarlo.Plan``) and return its ``Summary``;
    ``options`` are ``montecarlo.run_study``'s (chunk_size, out, resume, force, scheduler, on_chunk)."""
    from .montecarlo import run_study

    return Summary(run_study(plan, **options))
