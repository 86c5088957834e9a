"""What the environments fly: a configuration with its uncertainty (``Scenario``), the draws of each
episode, and one vehicle stepped through the kernel's compiled units (``Vehicle``).

Episode i after a reset with seed S flies the draws of run i of the Monte-Carlo study of seed S
(``quadtrack montecarlo --seed S``): ``draw(uncertainty, S, [i])`` applied by ``perturbed``. Without an
``[uncertainty]`` section every episode flies the configuration as it is.
"""

import math
from dataclasses import replace

import numpy as np

from ..config import Config, build_spec, read
from ..control.firmware import FW_DT, FW_J, FW_KATT, N_FW, N_FW_STATE
from ..control.presets import ROTOR_BUDGET
from ..core.layout import (
    N_DIAG,
    N_DIST,
    N_MEAS,
    N_NOISE,
    N_OBSERVABLE,
    N_TRUTH,
    P_ARM,
    P_DELAY,
    P_FMAX,
    P_FMIN,
    P_GRAV,
    P_IX,
    P_KYAW,
    P_MASS,
    ST_OK,
)
from ..core.validation import finite_array, finite_number, real_array
from ..model.plants import N_PLANT_STATE
from ..montecarlo import StudyConfig, draw, perturbed
from ..simulation import entry, step
from ..simulation.kernel import CODE_DISTURBANCE, CODE_PLANT, CODE_REFERENCE
from ..simulation.stepped import world
from . import entry as task_entry
from .task import (
    ACTIONS,
    N_OBS,
    N_PREVIEW,
    N_TASK,
    PREVIEW_STEP,
    TK_ACTION,
    TK_ARM,
    TK_DT,
    TK_FMAX,
    TK_FMIN,
    TK_FW,
    TK_HOVER,
    TK_KYAW,
    TK_PENALTY,
    TK_W_EFFORT,
    TK_W_YAW,
)


def study_config(source) -> StudyConfig:
    """A configuration with its ``[uncertainty]`` (none: nothing varies) from a ``StudyConfig``, a
    ``Config``, a dict of sections or a TOML file's path; None is the default configuration."""
    if isinstance(source, StudyConfig):
        return source
    if source is None:
        return StudyConfig()
    if isinstance(source, Config):
        return StudyConfig.model_validate(source.model_dump())
    return StudyConfig.model_validate(source if isinstance(source, dict) else read(source))


def rotor_range(plant: np.ndarray) -> tuple:
    """The rotor thrusts (N) of the actions -1 and +1: the plant's limits, or ``ROTOR_BUDGET`` where it
    has none."""
    lo = plant[P_FMIN] if math.isfinite(plant[P_FMIN]) else ROTOR_BUDGET[0]
    hi = plant[P_FMAX] if math.isfinite(plant[P_FMAX]) else ROTOR_BUDGET[1]
    if not lo < hi:
        raise ValueError(
            f"the rotor range [{lo:g}, {hi:g}] N of the actions is empty: give [plant] both rotor_min and rotor_max"
        )
    return float(lo), float(hi)


class Scenario:
    """The configuration an environment flies and its task parameters (``task.TK_*``)."""

    def __init__(self, config, yaw_weight: float, effort_weight: float, divergence_penalty: float, action: str):
        if action not in ACTIONS:
            raise ValueError(f"action must be one of {', '.join(ACTIONS)}, got {action!r}")
        self.action = action
        self.config = study_config(config)
        self.spec = build_spec(self.config)
        if "sensors.delay" in self.config.uncertainty.plant:  # the buffers are sized once, from the nominal delay
            raise ValueError(
                "uncertainty.plant: sensors.delay is not drawn in an environment; set [plant.sensors] delay"
            )
        self.delay = int(self.spec.plant[P_DELAY])  # the sensors' delay in control periods
        self.settings = self.config.simulation.settings()
        self.sigma = self.config.uncertainty.sigma()
        self.codes = np.array(
            [self.spec.structure[c] for c in (CODE_PLANT, CODE_REFERENCE, CODE_DISTURBANCE)], dtype=np.int64
        )
        self.task = np.zeros(N_TASK)
        self.task[TK_FMIN], self.task[TK_FMAX] = rotor_range(self.spec.plant)
        self.task[TK_HOVER] = self.spec.plant[P_MASS] * self.spec.plant[P_GRAV] / 4.0
        self.task[TK_DT] = self.settings.dt
        self.task[TK_W_YAW] = finite_number("yaw_weight", yaw_weight)
        self.task[TK_W_EFFORT] = finite_number("effort_weight", effort_weight)
        self.task[TK_PENALTY] = finite_number("divergence_penalty", divergence_penalty)
        self.task[TK_ACTION] = ACTIONS.index(action)
        self.task[TK_ARM], self.task[TK_KYAW] = self.spec.model[P_ARM], self.spec.model[P_KYAW]
        vehicle = self.config.plant.vehicle
        fw = self.task[TK_FW : TK_FW + N_FW]
        fw[FW_KATT : FW_KATT + 3] = self.config.controller.firmware.gains(vehicle)
        fw[FW_J : FW_J + 3] = self.spec.model[P_IX : P_IX + 3]
        fw[FW_DT] = self.settings.dt

    def episode(self, seed: int, i: int):
        """The ``RunSpec`` of episode i after a reset with ``seed``: run i of the Monte-Carlo study ``seed``."""
        return perturbed(self.spec, draw(self.config.uncertainty, seed, [i]), 0, self.sigma, self.config.plant)

    def action_of(self, thrusts, shape: tuple) -> np.ndarray:
        """The normalised action (float32, clipped to [-1, 1]) that commands the rotor ``thrusts`` (N) of
        ``shape``; ValueError when they are not finite or the actions command no rotor thrusts."""
        if self.action != "rotors":
            raise ValueError(f"action_of gives rotor actions; this environment's actions are {self.action!r}")
        lo, hi = self.task[TK_FMIN], self.task[TK_FMAX]
        a = 2.0 * (finite_array("thrusts", thrusts, shape) - lo) / (hi - lo) - 1.0
        return np.clip(a, -1.0, 1.0).astype(np.float32)


ROWS = {
    "plant": (N_TRUTH,),
    "dist": (6, N_DIST),
    "noise": (N_NOISE,),
    "ps": (N_PLANT_STATE,),
    "meas": (N_MEAS,),
    "seen": (N_MEAS,),
    "d": (6,),
    "r": (4, 3),
    "f": (4,),
    "z": (N_FW_STATE,),
}
"""The float64 arrays of one vehicle: its episode's plant, disturbance and noise, its plant state, the
true and the sensed measurement, the disturbance now, the reference now, the rotor thrusts given and the
integrals of its firmware's rate loop (``control/firmware.py``; firmware actions only)."""


def allocate(n: int, delay: int) -> dict:
    """The arrays of n vehicles (``ROWS``, ``obs`` in float32, and ``history``, the sensors' last
    ``delay`` + 1 true observables), one row each."""
    arrays = {name: np.zeros((n, *shape)) for name, shape in ROWS.items()}
    arrays["obs"] = np.zeros((n, N_OBS), dtype=np.float32)
    arrays["history"] = np.zeros((n, delay + 1, N_OBSERVABLE))
    return arrays


def check_actions(actions, shape) -> np.ndarray:
    """Actions as the float32 array of ``shape`` the task takes; TypeError if not real numbers, ValueError
    if another shape or not finite (after the rounding to float32, so 1e39 is refused too)."""
    with np.errstate(over="ignore"):  # a value beyond float32 becomes inf, refused below
        a = np.ascontiguousarray(real_array("actions", actions, shape), dtype=np.float32)
    if not np.isfinite(a).all():
        raise ValueError(f"actions must be finite float32 values, got {a.flat[np.flatnonzero(~np.isfinite(a))[0]]}")
    return a


class Vehicle:
    """One vehicle on its rows ``rows`` (``allocate``; the vector environment's rows are views of its
    arrays), started and stepped through the kernel's compiled units (``simulation/entry.py``)."""

    # its rows (``ROWS``), set from ``rows`` by name
    plant: np.ndarray
    dist: np.ndarray
    noise: np.ndarray
    ps: np.ndarray
    meas: np.ndarray
    seen: np.ndarray
    d: np.ndarray
    r: np.ndarray
    f: np.ndarray
    z: np.ndarray
    obs: np.ndarray
    history: np.ndarray

    def __init__(self, scenario: Scenario, rows: dict):
        self.scenario = scenario
        for name, a in rows.items():
            setattr(self, name, a)
        self.preview = np.zeros((N_PREVIEW, 4, 3))
        self.f_cmd, self.u = np.zeros(4), np.zeros(4)
        fresh = entry.run_vehicle(0, False)
        self._scratch, self._pwork = fresh.scratch, fresh.pwork  # the sensors' and the integrator's scratch
        self._idle, self._diag = entry.run_unjudged(), np.full(N_DIAG, np.nan)
        self.k, self.seed = 0, 0
        self.world: step.World | None = None

    @property
    def t(self) -> float:
        """The vehicle's time k dt (a product, as in the kernel)."""
        return self.k * self.scenario.settings.dt

    @property
    def vehicle(self) -> step.Vehicle:
        """Its rows as the step's ``Vehicle``."""
        return step.Vehicle(
            self.ps, self.meas, self.seen, self.history, self._scratch, self.f, self.u, self.d, self._pwork
        )

    def start(self, spec) -> None:
        """Start the episode ``spec`` (a ``RunSpec``) at t = 0 (``step.start``)."""
        s = self.scenario
        self.plant[:], self.dist[:], self.noise[:] = spec.plant, spec.dist, spec.noise
        self.seed, self.k = spec.seed, 0
        self.world = world(replace(spec, plant=self.plant, dist=self.dist, noise=self.noise), s.settings)
        entry.run_start(self.world, self.vehicle, spec.x0)
        self.f[:], self.z[:] = 0.0, 0.0
        entry.reference_at(s.codes[1], 0.0, s.spec.ref, self.r)
        self._observe()

    def step(self, action) -> tuple:
        """One control period with the normalised ``action`` (4,) float32 (``step.act``, unjudged, then
        ``step.perceive``); returns (reward, status code)."""
        s = self.scenario
        task_entry.commands(action, s.task, self.seen, self.z, self.f_cmd)
        v = self.vehicle
        moved = entry.run_act(self.world, v, self._idle, self.k, self.k + 1, self.r, self.f_cmd, self._diag, ST_OK)
        self.k += 1
        status = int(entry.run_perceive(self.world, v, self.k, self.r)) if moved == ST_OK else int(moved)
        self._observe()
        reward = task_entry.step_reward(self.meas, self.r, self.f, s.task) if status == ST_OK else -s.task[TK_PENALTY]
        return float(reward), status

    def _observe(self) -> None:
        """The observation at the vehicle's time from the sensed measurement (the true one without
        sensors), the reference and its preview."""
        s = self.scenario
        if self.world is not None and not self.world.with_sensors:
            self.seen[:] = self.meas
        code, refp, t = s.codes[1], s.spec.ref, self.t
        for i in range(N_PREVIEW):
            entry.reference_at(code, t + (i + 1) * PREVIEW_STEP, refp, self.preview[i])
        task_entry.observation(self.seen, self.r, self.preview, self.obs)
