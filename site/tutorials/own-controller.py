# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # Fly your own controller
#
# `quadtrack.simulate(config, controller=obj)` flies any object with two methods on the same plant,
# disturbance, noise, monitor and metrics as the compiled presets:
#
# - `reset(measurement, t)`: called once, at t = 0, with the first measurement;
# - `step(t, measurement, reference) -> thrusts`: four rotor thrust commands (N) every control period.
#
# A measurement is the array a plant hands out (position, ZYX Euler angles, velocity, Euler-angle rates,
# body rates, rotation matrix; `quadtrack.core.layout` names the slots `MS_*`), and a reference is a (4, 3)
# array: rows x, y, z, psi, columns value, rate and acceleration.
#
# Here a controller of one's own is built from a compiled unit: the tuned PID (`quadtrack.Controller`)
# with a limit of its own on every rotor command, flown on the paper's disturbed scenario on unlimited
# rotors, next to the PID alone. The compiled PID already holds its commands to its belief's rotor range
# (0 to 15 N, the paper vehicle's); the object around it holds them to 12 N.

# %%
import numpy as np

import quadtrack


class LimitedPID:
    """The tuned PID preset, each rotor command held to [low, high] N."""

    def __init__(self, low, high):
        self.pid, self.low, self.high = quadtrack.Controller("pid"), low, high

    def reset(self, measurement, t):
        self.pid.reset(measurement, t)

    def step(self, t, measurement, reference):
        return np.clip(self.pid.step(t, measurement, reference), self.low, self.high)


# %% [markdown]
# Ten seconds of the disturbed scenario, once with the compiled PID alone and once with the Python
# object around it:

# %%
config = {"controller": {"name": "pid"}, "disturbance": {"kind": "paper"}, "simulation": {"duration": 10.0}}
for label, controller in (("PID", None), ("PID, commands in [0, 12] N", LimitedPID(0.0, 12.0))):
    run = quadtrack.simulate(config, controller=controller, record=False)
    e_z, peak = run.metrics["mean_abs_error"]["z"], run.metrics["peak_rotor_thrust"]
    print(f"{label:27} {run.status}  mean |e_z| {e_z:.4f} m  peak F {peak:.2f} N")

# %% [markdown]
# A controller written in Python runs at Python speed (about 10 us a step for quadtrack's part, plus the
# controller's). `examples/lqr_controller.py` flies a complete controller of one's own, an LQR about
# hover; the [Python API](../python-api.md#a-controller-of-ones-own) lists the optional `diagnostics`
# and `status` a controller may report.
