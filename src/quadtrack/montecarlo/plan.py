"""A study's plan: the controllers' nominal configurations, the uncertainty, the number of runs and the
seed, what identifies its results (``Plan.manifest``), and its chunks of consecutive runs."""

from dataclasses import dataclass, replace

from ..config import Config, FieldError, build_spec, shared_settings
from ..core import layout as L
from ..core.jit import core_digest
from ..results.output import counted
from ..simulation.monitor import TILT_LIMIT
from ..simulation.run import SimSettings
from .uncertainty import UncertaintyConfig

FORMAT = "quadtrack-montecarlo/1"
MAX_ROWS = 10**7
"""Most runs x controllers of one study: the summary reads each column of the table whole (8 bytes a
row), so this bounds its memory to about 80 MB a column whatever --runs asks."""


@dataclass(frozen=True)
class Plan:
    """A study: the nominal configuration of each controller (same draws for all), the uncertainty,
    the number of runs and the paper."""

    configs: dict  # controller name -> nominal Config, in table order
    uncertainty: UncertaintyConfig
    runs: int
    seed: int

    def __post_init__(self):
        if self.runs < 1:
            raise FieldError(("runs",), "a study needs at least one run", self.runs, "runs >= 1")
        if self.runs * len(self.configs) > MAX_ROWS:
            raise FieldError(
                ("runs",),
                f"too many runs for one study of {counted(len(self.configs), 'controller')}",
                self.runs,
                f"runs x controllers <= {MAX_ROWS:,}; split the study over seeds",
            )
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
        return {
            "format": FORMAT,
            "runs": self.runs,
            "seed": self.seed,
            "controllers": list(self.controllers),
            "configs": {n: c.model_dump() for n, c in self.configs.items()},
            "uncertainty": self.uncertainty.model_dump(),
            "kernel": core_digest(),
        }


def _check_offsets(config: Config, u: UncertaintyConfig) -> None:
    """Refuse initial offsets that can start a run outside a funnel of its controller."""
    from ..config import check_initial_funnel

    spec = build_spec(config)
    for pos, att in zip(u.initial_position, u.initial_attitude):
        for s in (L.PHI, L.THETA):
            if not abs(spec.x0[s] + att) < TILT_LIMIT:
                raise FieldError(
                    ("uncertainty", "initial_attitude"),
                    "tilts the vehicle over",
                    list(u.initial_attitude),
                    f"|{L.STATE_NAMES[s]}(0) + offset| < {TILT_LIMIT:.6g} rad",
                )
        x0 = spec.x0.copy()
        x0[L.X : L.Z + 1] += pos
        x0[L.PSI] += att
        try:
            check_initial_funnel(replace(spec, x0=x0))
        except FieldError as exc:
            field = "initial_position" if exc.path[1] == "position" else "initial_attitude"
            raise FieldError(
                ("uncertainty", field),
                f"can start a run of {config.controller.name} outside a funnel: {exc.problem} ({exc.allowed})",
                list(getattr(u, field)),
                "offsets that keep every initial error inside its funnel",
            ) from None


@dataclass(frozen=True)
class Chunks:
    """The runs 0..runs-1 as consecutive ranges of at most ``size`` runs; ``chunks[c]`` is chunk c's
    range, computed when asked so that a study of many runs holds no list of them."""

    runs: int
    size: int

    def __len__(self) -> int:
        return (self.runs + self.size - 1) // self.size

    def __getitem__(self, c: int) -> range:
        if not 0 <= c < len(self):
            raise IndexError(c)
        return range(c * self.size, min((c + 1) * self.size, self.runs))
