"""``TrackingEnv``: one quadrotor tracking its configured reference, as a Gymnasium environment
(docs/envs.md: observation, action, reward, termination, seeding)."""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..core.layout import ST_OK, STATUS_NAMES
from ..core.validation import whole_number
from .episodes import Scenario, Vehicle, allocate, check_actions
from .task import OBS_BOUND

YAW_WEIGHT, EFFORT_WEIGHT, DIVERGENCE_PENALTY = 1.0, 0.01, 100.0
"""Default weights of the reward's yaw error (per rad^2, against the position error per m^2) and effort,
and the reward of the step that terminates."""


def spaces_of(scenario: Scenario) -> tuple:
    """The observation and action spaces of one vehicle: float32 boxes, the observation within
    ``task.OBS_BOUND``, the action in [-1, 1]^4."""
    bound = OBS_BOUND.astype(np.float32)
    return (spaces.Box(-bound, bound, dtype=np.float32), spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32))


class TrackingEnv(gym.Env):
    """A quadrotor of a quadtrack configuration tracking its reference, one control period a step.

    Parameters
    ----------
    config : Config, StudyConfig, dict, str or Path, optional
        The configuration (plant, reference, disturbance, initial state, ``[simulation]`` dt and
        duration), as a ``Config``, a dict of sections or a TOML file; an ``[uncertainty]`` section makes
        every reset draw the episode's plant, disturbance, initial state and measurement noise. None:
        the default configuration.
    yaw_weight, effort_weight : float
        Weights of the squared yaw error (rad) and of the effort in the reward, against the squared
        position error (m).
    divergence_penalty : float
        The reward of the step that terminates is ``-divergence_penalty``.
    action : {"rotors", "attitude", "ctbr"}
        What the action commands: the four rotor thrusts, or collective thrust with the attitude or with
        the body rates, flown by the vehicle firmware's model (``task.commands``, docs/envs.md).

    Notes
    -----
    Observation: 28 float32 (``task.OBS_NAMES``): position error, yaw error, velocity error, rotation
    matrix, body rates, the reference 0.1, 0.2, 0.3 s ahead relative to the position. Action (``action``):
    the four rotor thrusts, -1 and +1 the rotor range (the plant's limits, else 0 and 15 N); or the
    collective thrust (-1 and +1: four times the range's ends) and the attitude (roll and pitch
    +-``task.ACTION_TILT_MAX``, yaw +-pi) or the body rates (+-``task.ACTION_RATE_MAX``). Reward: -dt (|e_p|^2
    + yaw_weight e_psi^2 + effort_weight sum ((F_i - m g / 4) / range)^2). ``terminated`` when the monitor
    finds the vehicle diverged, ``truncated`` at the configured duration. ``info``: ``t``, the raw
    ``measurement`` (layout MS_*, noisy when the uncertainty says so), the ``reference`` (4, 3) at t and
    the ``status`` name, so a ``quadtrack.Controller`` can fly in the environment.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        config=None,
        yaw_weight: float = YAW_WEIGHT,
        effort_weight: float = EFFORT_WEIGHT,
        divergence_penalty: float = DIVERGENCE_PENALTY,
        action: str = "rotors",
    ):
        self.scenario = Scenario(config, yaw_weight, effort_weight, divergence_penalty, action)
        self.observation_space, self.action_space = spaces_of(self.scenario)
        self.vehicle = Vehicle(self.scenario, {name: a[0] for name, a in allocate(1, self.scenario.delay).items()})
        self._seed, self._episode, self._status = None, -1, ST_OK

    @property
    def config(self):
        """The configuration flown (a ``StudyConfig``: its ``nominal()`` is the run configuration)."""
        return self.scenario.config

    @property
    def steps(self) -> int:
        """Steps of an episode that does not diverge: duration / dt."""
        return self.scenario.settings.n_steps

    def action_of(self, thrusts) -> np.ndarray:
        """The action that commands the rotor ``thrusts`` (N), clipped to the rotor range."""
        return self.scenario.action_of(thrusts, (4,))

    def reset(self, *, seed=None, options=None):
        """Start the next episode; with ``seed``, episode 0 of that seed (the draws of run 0 of the
        Monte-Carlo study of that seed), then 1, 2... at each reset without one."""
        if seed is not None:
            whole_number("seed", seed, 0, 2**63 - 1)
        super().reset(seed=seed)
        if seed is not None or self._seed is None:
            self._seed = seed if seed is not None else int(self.np_random.integers(2**63))
            self._episode = -1
        self._episode += 1
        self.vehicle.start(self.scenario.episode(self._seed, self._episode))
        self._status = ST_OK
        return self.vehicle.obs.copy(), self._info()

    def step(self, action):
        """One control period with ``action`` (4,) on the rotors; returns (observation, reward, terminated,
        truncated, info)."""
        if self._seed is None:
            raise RuntimeError("step() before reset(): call reset() to start an episode first")
        reward, self._status = self.vehicle.step(check_actions(action, (4,)))
        terminated = self._status != ST_OK
        truncated = not terminated and self.vehicle.k >= self.steps
        return self.vehicle.obs.copy(), reward, terminated, truncated, self._info()

    def _info(self) -> dict:
        v = self.vehicle
        return {"t": v.t, "measurement": v.seen.copy(), "reference": v.r.copy(), "status": STATUS_NAMES[self._status]}
