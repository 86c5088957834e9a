"""Sets of scenarios a controller is tuned or tested on: the paper's two scenarios, or runs drawn from a
study file's ``[uncertainty]`` by the Monte-Carlo machinery (``montecarlo.draws``).

A ``ScenarioSet`` is a list of parts, each a study configuration (the nominal run and its
uncertainty), a draw seed and a range of run indices: run i of a part draws from
``numpy.random.default_rng([seed, i])`` exactly as run i of ``quadtrack montecarlo`` with that file
and seed. A held-out set takes the run indices after the training set's (``ScenarioSet.after``), so
its draws come from other generators and never repeat a training scenario, whichever file it uses.
"""

import math
from dataclasses import dataclass, replace

from ..config import build_spec, shared_settings
from ..control import cascade
from ..control.design import Design
from ..control.modules import param_row
from ..model.vehicles import VEHICLES
from ..montecarlo import Plan, StudyConfig, draw, perturbed
from ..simulation.run import SimSettings
from .paper import REALISTIC_PLANT, SCENARIOS, scenario_config

VEHICLE_LAG_SCALE = (0.8, 1.25)
"""Range of the rotor lag a vehicle's scenarios draw, as multiples of its preset's tau_m."""
VEHICLE_UNCERTAINTY = {
    "mass_scale": (0.9, 1.1),
    "inertia_scale": (0.9, 1.1),
    "disturbance_amplitude_scale": (0.5, 1.5),
    "disturbance_frequency_scale": (0.5, 2.0),
    "disturbance_phase": (0.0, 2.0 * math.pi),
    "initial_position": (-0.1, 0.1),
    "initial_attitude": (-0.1, 0.1),
    "weak_rotor": (0.9, 1.0),
}
"""What a vehicle's scenarios draw beside its rotor lag and the sensors' delay (``vehicle_study``)."""


@dataclass(frozen=True)
class Part:
    """Runs ``runs`` of the study ``study`` drawn with ``seed``, named ``label`` (the scenario names are
    ``label`` for a single run, else ``label[i]``)."""

    label: str
    study: StudyConfig
    seed: int
    runs: range

    def names(self) -> list:
        return [self.label] if len(self.runs) == 1 else [f"{self.label}[{i}]" for i in self.runs]


@dataclass(frozen=True)
class ScenarioSet:
    """The scenarios of a tuning or a test, in order; every controller flies the same ones."""

    parts: tuple

    def __post_init__(self):
        shared_settings(p.study for p in self.parts)

    @property
    def settings(self) -> SimSettings:
        return self.parts[0].study.simulation.settings()

    def names(self) -> list:
        return [n for p in self.parts for n in p.names()]

    def __len__(self) -> int:
        return sum(len(p.runs) for p in self.parts)

    def check(self, controller: str) -> None:
        """Refuse (FieldError) draws that can start a run of ``controller`` outside one of its funnels."""
        for p in self.parts:
            Plan({controller: p.study.nominal(controller)}, p.study.uncertainty, len(p.runs), p.seed)

    def specs(self, controller: str) -> list:
        """The RunSpecs of every scenario, flown by the preset ``controller``."""
        out = []
        for p in self.parts:
            spec = build_spec(p.study.nominal(controller))
            draws = draw(p.study.uncertainty, p.seed, p.runs)
            sigma = p.study.uncertainty.sigma()
            out += [perturbed(spec, draws, j, sigma, p.study.plant) for j in range(len(p.runs))]
        return out

    def after(self, study: StudyConfig, runs: int, label: str = "held-out") -> "ScenarioSet":
        """``runs`` scenarios of ``study`` drawn with the first part's seed at the run indices after
        every index this set uses: a held-out set that shares no draw with this one."""
        return self.after_each({label: study}, runs)

    def after_each(self, studies: dict, runs: int) -> "ScenarioSet":
        """``after`` for several studies (label -> StudyConfig): ``runs`` scenarios of each, pooled."""
        start = max(p.runs.stop for p in self.parts)
        return pooled(studies, runs, self.parts[0].seed, start)

    def manifest(self) -> list:
        """What identifies the set (a resumed tuning must fly the same scenarios)."""
        return [
            {"label": p.label, "study": p.study.model_dump(), "seed": p.seed, "runs": [p.runs.start, p.runs.stop]}
            for p in self.parts
        ]


def seed_set() -> ScenarioSet:
    """The paper's two scenarios (scenarios.py), each one run without uncertainty."""
    return ScenarioSet(tuple(Part(s, StudyConfig(**scenario_config(s).model_dump()), 0, range(1)) for s in SCENARIOS))


def vehicle_study(name: str) -> StudyConfig:
    """The scenarios ``quadtrack tune --vehicle NAME`` tunes on: the paper's disturbed trajectory, 10 s, flown by
    the rigid body of vehicle preset ``name`` (its rotor lag, limits and aerodynamics) with the realistic
    state-estimate noise (``paper.REALISTIC_PLANT``); per run its rotor lag drawn in ``VEHICLE_LAG_SCALE``
    times the preset's, the sensors' delay 0-2 control periods, and ``VEHICLE_UNCERTAINTY``: mass and inertia
    +-10 %, the disturbance's amplitude, frequency and phase, the start +-0.1 m and +-0.1 rad, one rotor at
    90-100 %. The controller's belief is the nominal preset."""
    if name not in VEHICLES:
        raise ValueError(f"unknown vehicle {name!r}; choose one of {', '.join(VEHICLES)}")
    tau_m = VEHICLES[name]["rotors"]["tau_m"]  # type: ignore[index]
    lag = [tau_m * k for k in VEHICLE_LAG_SCALE]
    return StudyConfig.model_validate(
        {
            "plant": {**REALISTIC_PLANT, "vehicle": name},
            "disturbance": {"kind": "paper"},
            "simulation": {"duration": 10.0},
            "uncertainty": {**VEHICLE_UNCERTAINTY, "plant": {"rotors.tau_m": lag, "sensors.delay": [0, 2]}},
        }
    )


def drawn_set(study: StudyConfig, runs: int, seed: int, label: str = "train") -> ScenarioSet:
    """Runs 0..runs-1 of ``study`` drawn with ``seed``."""
    return pooled({label: study}, runs, seed)


def pooled(studies: dict, runs: int, seed: int, start: int = 0) -> ScenarioSet:
    """``runs`` runs of each study (label -> StudyConfig, sharing [simulation]) drawn with ``seed``,
    pooled in that order: e.g. one study per reference, so that the set spans several. Study j takes the
    run indices start + j runs .. start + (j + 1) runs - 1, so no two scenarios share a generator (the
    same index would draw the same start and mass in every study)."""
    return ScenarioSet(
        tuple(
            Part(label, study, seed, range(start + j * runs, start + (j + 1) * runs))
            for j, (label, study) in enumerate(studies.items())
        )
    )


def with_design(specs: list, d: Design) -> list:
    """``specs`` flown by the design ``d`` (its controller, pieces and gains, the specs' own loop settings
    and belief) instead of their own."""
    return [
        replace(
            s,
            structure=s.structure._replace(controller=d.code),
            params=param_row(d.params(cascade.settings(s.params), s.model)),
            funnel=d.funnel_rows(),
        )
        for s in specs
    ]
