"""Gymnasium environments on quadtrack's compiled plant (docs/envs.md); ``pip install 'quadtrack[rl]'``.

``TrackingEnv`` flies one vehicle of a configuration, ``TrackingVectorEnv`` N of them inside one
compiled call; ``PDPolicy`` is a baseline that reads the observation only. Importing this package
registers ``quadtrack/Tracking-v0`` (``gymnasium.make``; ``gymnasium.make_vec`` builds the vector
environment)::

    import gymnasium as gym
    import quadtrack.envs

    env = gym.make("quadtrack/Tracking-v0", config={"reference": {"kind": "hover", "params": {"z": 1.0}}})
"""

import gymnasium

from .baseline import PDPolicy
from .tracking import TrackingEnv
from .vector import TrackingVectorEnv

__all__ = ["ENV_ID", "PDPolicy", "TrackingEnv", "TrackingVectorEnv"]

ENV_ID = "quadtrack/Tracking-v0"
"""The registered id of the environments."""

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        ENV_ID, entry_point="quadtrack.envs:TrackingEnv", vector_entry_point="quadtrack.envs:TrackingVectorEnv"
    )
