"""quadtrack as a Gymnasium environment: a PD policy on the observation and a quadtrack controller on the
raw measurement, flown through the same environment, and their returns.

    python examples/gym_env.py [OUT_FOLDER]   (the folder is not used: nothing is written)

The environment (``quadtrack.envs``, docs/envs.md) is the paper's disturbed scenario, 5 s at 1 kHz, with the
plant's mass drawn within +-10 % at each reset. The PD policy (``PDPolicy``) reads the 28 observations
only; the tuned PID preset (``quadtrack.Controller("pid")``) reads ``info["measurement"]`` and
``info["reference"]``, and its rotor thrusts become the action through ``env.action_of``. Both fly
episode 0 of seed 1, so the same draw. Nothing is trained.
"""

import gymnasium as gym

import quadtrack
from quadtrack.envs import ENV_ID, PDPolicy  # importing quadtrack.envs registers ENV_ID

CONFIG = {"disturbance": {"kind": "paper"}, "simulation": {"duration": 5.0}, "uncertainty": {"mass_scale": [0.9, 1.1]}}


def episode(env, act, seed: int) -> tuple:
    """Return, steps and final status of one episode; ``act(obs, info)`` gives the action."""
    obs, info = env.reset(seed=seed)
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        total, steps, done = total + reward, steps + 1, terminated or truncated
    return total, steps, info["status"]


def main():
    env = gym.make(ENV_ID, config=CONFIG)
    pd = PDPolicy(env.unwrapped)
    controller = quadtrack.Controller(env.unwrapped.config.nominal("pid"))

    def pid(obs, info):
        if info["t"] == 0.0:
            controller.reset(info["measurement"], 0.0)
        return env.unwrapped.action_of(controller.step(info["t"], info["measurement"], info["reference"]))

    print(f"{ENV_ID}: observation {env.observation_space.shape}, action {env.action_space.shape} in [-1, 1]")
    for name, act in (("PD policy (observation)", lambda obs, info: pd(obs)), ("quadtrack pid (measurement)", pid)):
        total, steps, status = episode(env, act, seed=1)
        print(f"{name:28} return {total:9.4f}  ({steps} steps, {status})")


if __name__ == "__main__":
    main()
