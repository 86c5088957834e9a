"""``TrackingVectorEnv``: N quadrotors of one configuration stepped inside one compiled call
(``envs/entry.step_batch``), as a Gymnasium vector environment.

Sub-environment j is a ``TrackingEnv`` reset with seed S + j when the vector is reset with seed S, and
each resets itself on the step after its episode ends (Gymnasium's next-step autoreset) to its next
episode; the tests hold it to N single environments, bit for bit.
"""

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..core.layout import ST_OK, STATUS_NAMES
from ..core.validation import whole_number
from .entry import step_batch
from .episodes import Scenario, Vehicle, allocate, check_actions
from .tracking import DIVERGENCE_PENALTY, EFFORT_WEIGHT, YAW_WEIGHT, spaces_of

_NAMES = np.array(STATUS_NAMES, dtype=object)

MAX_ENVS = 65_536
"""The most vehicles one vector environment holds (each a ``Vehicle`` object and its rows, a few KiB)."""


class TrackingVectorEnv(VectorEnv):
    """``num_envs`` vehicles of one configuration (``TrackingEnv``'s parameters), stepped together.

    Parameters
    ----------
    num_envs : int
        Number of vehicles.
    config, yaw_weight, effort_weight, divergence_penalty, action
        As for ``TrackingEnv``.

    Notes
    -----
    Observations (num_envs, 28), rewards, ``terminated`` and ``truncated`` (num_envs,); ``info`` holds
    ``t`` (num_envs,), ``measurement`` (num_envs, N_MEAS), ``reference`` (num_envs, 4, 3) and ``status``
    (names), each with its mask ``_t``, ``_measurement``... (all true), as Gymnasium's vector info.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        config=None,
        yaw_weight: float = YAW_WEIGHT,
        effort_weight: float = EFFORT_WEIGHT,
        divergence_penalty: float = DIVERGENCE_PENALTY,
        action: str = "rotors",
    ):
        num_envs = self.num_envs = whole_number("num_envs", num_envs, 1, MAX_ENVS)
        self.scenario = Scenario(config, yaw_weight, effort_weight, divergence_penalty, action)
        self.single_observation_space, self.single_action_space = spaces_of(self.scenario)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.arrays = allocate(num_envs, self.scenario.delay)
        self.vehicles = [
            Vehicle(self.scenario, {name: a[j] for name, a in self.arrays.items()}) for j in range(num_envs)
        ]
        self._k, self._seeds = np.zeros(num_envs, dtype=np.int64), np.zeros(num_envs, dtype=np.int64)
        self._study: int | None = None
        self._episode = np.full(num_envs, -1)
        self._status = np.zeros(num_envs, dtype=np.int64)
        self._reward = np.zeros(num_envs)
        self._ended = np.zeros(num_envs, dtype=np.bool_)

    @property
    def config(self):
        """The configuration flown (a ``StudyConfig``)."""
        return self.scenario.config

    def action_of(self, thrusts) -> np.ndarray:
        """The actions that command the rotor ``thrusts`` (num_envs, 4) (N), clipped to the rotor range."""
        return self.scenario.action_of(thrusts, (self.num_envs, 4))

    def reset(self, *, seed=None, options=None):
        """Start every vehicle's next episode; with ``seed`` S, vehicle j starts episode 0 of seed S + j."""
        if seed is not None:
            whole_number("seed", seed, 0, 2**63 - self.num_envs)
        super().reset(seed=seed)
        if seed is not None or self._study is None:
            self._study = seed if seed is not None else int(self.np_random.integers(2**63))
            self._episode[:] = -1
        for j in range(self.num_envs):
            self._start(j)
        self._ended[:] = False
        return self.arrays["obs"].copy(), self._info()

    def step(self, actions):
        """One control period of every vehicle with ``actions`` (num_envs, 4); a vehicle whose episode
        ended at the previous step starts its next one instead (reward 0)."""
        if self._study is None:
            raise RuntimeError("step() before reset(): call reset() to start the episodes first")
        actions = check_actions(actions, self.action_space.shape)
        restart = np.flatnonzero(self._ended)
        for j in restart:
            self._start(j)
        a = self.arrays
        step_batch(
            self.scenario.codes,
            a["plant"],
            a["dist"],
            self.scenario.spec.ref,
            a["noise"],
            self._seeds,
            self.scenario.task,
            self.scenario.settings.dt,
            self.scenario.settings.n_sub,
            ~self._ended,
            actions,
            a["ps"],
            a["meas"],
            a["seen"],
            a["history"],
            a["d"],
            a["r"],
            a["f"],
            a["z"],
            a["obs"],
            self._k,
            self._reward,
            self._status,
        )
        self._reward[restart] = 0.0
        terminated = self._status != ST_OK
        truncated = ~terminated & (self._k >= self.scenario.settings.n_steps)
        self._ended = terminated | truncated
        return a["obs"].copy(), self._reward.copy(), terminated, truncated, self._info()

    def _start(self, j: int) -> None:
        assert self._study is not None  # reset() sets it before any episode starts
        self._episode[j] += 1
        v = self.vehicles[j]
        v.start(self.scenario.episode(self._study + j, int(self._episode[j])))
        self._k[j], self._seeds[j], self._status[j] = 0, v.seed, ST_OK

    def _info(self) -> dict:
        a = self.arrays
        info = {
            "t": self._k * self.scenario.settings.dt,
            "measurement": a["seen"].copy(),
            "reference": a["r"].copy(),
            "status": _NAMES[self._status],
        }
        every = np.ones(self.num_envs, dtype=np.bool_)
        return {**info, **{f"_{key}": every.copy() for key in info}}
