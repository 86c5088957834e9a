"""Run a set of configurations as one batch and collect JSON-ready results."""

from dataclasses import asdict, dataclass, field

from . import __version__
from .config import Config, build_spec, shared_settings
from .metrics import DEFINITIONS, run_metrics
from .simulation.run import simulate_batch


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
    result = simulate_batch([build_spec(c) for c in cfgs], settings,
                            record=range(len(cfgs)) if record else ())
    # "configs" hold what was asked (a preset and its overrides), "designs" the controller as flown,
    # every gain resolved: a result stays unambiguous when the presets are retuned.
    study = Study(settings={"simulation": cfgs[0].simulation.model_dump(),
                            "configs": {f"{s}/{c}": configs[s][c].model_dump() for s, c in keys},
                            "designs": {f"{s}/{c}": asdict(configs[s][c].controller.design()) for s, c in keys}})
    for i, (s, c) in enumerate(keys):
        outcome = Outcome(cfgs[i], run_metrics(result.metrics[i], int(result.status[i]), settings.dt),
                          result.series(i) if record else None)
        study.runs.setdefault(s, {})[c] = outcome
    return study
