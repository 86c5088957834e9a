"""``PDPolicy``: a cascaded PD on ``TrackingEnv``'s observation, the baseline any learned policy should
beat. It knows the controller's model of the configuration (mass, inertia, arm), nothing else."""

import math

import numpy as np

from ..model.allocation import mixer
from .task import OB_POS, OB_R, OB_RATES, OB_VEL, OB_YAW

TILT_COMMAND_MAX = 0.5
"""Bound on the commanded roll and pitch (rad)."""


class PDPolicy:
    """Position PD -> the acceleration it wants -> roll, pitch and collective thrust; attitude PD ->
    the torques; the allocation -> rotor thrusts -> the environment's action.

    Parameters
    ----------
    env : TrackingEnv
        The environment whose observations it reads and whose actions it gives.
    position : (float, float)
        Proportional (1/s^2) and derivative (1/s) gains of the position loop.
    attitude, yaw : (float, float)
        The same for roll and pitch, and for yaw.
    """

    def __init__(self, env, position=(4.0, 3.0), attitude=(400.0, 40.0), yaw=(25.0, 10.0)):
        p = env.config.model.resolve(env.config.plant)  # the controller's belief, as every controller gets
        self.mass, self.g, self.inertia = p.mass, p.gravity, np.array([p.ix, p.iy, p.iz])
        yaw_coefficient = p.arm if p.yaw_coefficient is None else p.yaw_coefficient
        self.allocation = np.linalg.inv(mixer(p.arm, yaw_coefficient))  # F = A^-1 U
        self.position, self.attitude, self.yaw, self.env = position, attitude, yaw, env

    def __call__(self, obs) -> np.ndarray:
        """The action for the observation ``obs``."""
        obs = np.asarray(obs, dtype=np.float64)
        (kp, kd), (ka, kr), (ky, kw) = self.position, self.attitude, self.yaw
        acc = -kp * obs[OB_POS : OB_POS + 3] - kd * obs[OB_VEL : OB_VEL + 3]
        rot = obs[OB_R : OB_R + 9].reshape(3, 3)
        phi, theta, psi = math.atan2(rot[2, 1], rot[2, 2]), -math.asin(rot[2, 0]), math.atan2(rot[1, 0], rot[0, 0])
        c, s = math.cos(psi), math.sin(psi)
        # hover dynamics in the heading frame: x'' = g theta, y'' = -g phi
        theta_d = np.clip((c * acc[0] + s * acc[1]) / self.g, -TILT_COMMAND_MAX, TILT_COMMAND_MAX)
        phi_d = np.clip((s * acc[0] - c * acc[1]) / self.g, -TILT_COMMAND_MAX, TILT_COMMAND_MAX)
        rates = obs[OB_RATES : OB_RATES + 3]
        u = np.array(
            [
                self.mass * (self.g + acc[2]) / (math.cos(phi) * math.cos(theta)),
                self.inertia[0] * (ka * (phi_d - phi) - kr * rates[0]),
                self.inertia[1] * (ka * (theta_d - theta) - kr * rates[1]),
                self.inertia[2] * (-ky * obs[OB_YAW] - kw * rates[2]),
            ]
        )
        return self.env.action_of(self.allocation @ u)
