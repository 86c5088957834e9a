"""The tracking task's arithmetic, compiled: action -> rotor thrusts, measurement -> observation, and
the reward of a step (docs/envs.md states them).

The action (4,) in [-1, 1] is one of three (``ACTIONS``, ``commands``): the four rotor thrusts, -1 and +1
the rotor range; or a command a flight stack takes, flown by the vehicle firmware's model
(``control/firmware.py``) and mixed into the rotor range with priority to roll and pitch: collective
thrust (-1 and +1: four times the rotor range's ends) with the attitude (roll and pitch +-ACTION_TILT_MAX,
yaw +-pi) or with the body rates (+-ACTION_RATE_MAX each).

Both environments run these functions: the single one through their cached entry points
(``envs/entry.py``), the vector one inlined in its batch step, so both do the same arithmetic.

The observation (float32, ``N_OBS`` slots, layout OB_*), from the measurement the sensors give:
position error p - p_d (m), yaw error psi - psi_d wrapped to [-pi, pi) (rad), velocity error
v - v_d (m/s), the rotation matrix body -> world (row-major), the body rates (rad/s), and the preview:
p_d(t + j PREVIEW_STEP) - p for j = 1..N_PREVIEW (m). Each slot is clipped to its bound
(``OBS_BOUND``: the monitor's sanity limits, beyond which the episode has terminated anyway); a
non-finite entry (a vehicle that has diverged) reads 0.
"""

import math

import numpy as np

from ..control import firmware
from ..control.firmware import IF_ATTITUDE, IF_CTBR, N_FW
from ..control.presets import TILT_BUDGET
from ..core.jit import alive, jit
from ..core.layout import MS_EULER, MS_OMEGA, MS_POS, MS_R, MS_VEL
from ..model.allocation import mix, thrusts_from_inputs
from ..simulation.monitor import POSITION_LIMIT, RATE_LIMIT, VELOCITY_LIMIT

N_PREVIEW = 3
"""Reference points ahead in the observation."""
PREVIEW_STEP = 0.1
"""Time between the preview's points (s): they are at t + 0.1, t + 0.2, t + 0.3 s."""

OB_POS, OB_YAW, OB_VEL, OB_R, OB_RATES, OB_PREVIEW = 0, 3, 4, 7, 16, 19
N_OBS = OB_PREVIEW + 3 * N_PREVIEW
OBS_NAMES = (
    ("e_x", "e_y", "e_z", "e_psi", "e_vx", "e_vy", "e_vz")
    + tuple(f"R{i}{k}" for i in range(3) for k in range(3))
    + ("p", "q", "r")
    + tuple(f"preview{j + 1}_{c}" for j in range(N_PREVIEW) for c in "xyz")
)
OBS_BOUND = np.array(
    [POSITION_LIMIT] * 3
    + [math.pi]
    + [VELOCITY_LIMIT] * 3
    + [1.0] * 9
    + [RATE_LIMIT] * 3
    + [POSITION_LIMIT] * 3 * N_PREVIEW
)
"""Bound of each observation slot: |obs[i]| <= OBS_BOUND[i]."""

# --- the task's parameters, one array (``task_array``) ------------------------------------------
TK_FMIN, TK_FMAX = 0, 1  # the rotor thrusts of actions -1 and +1 (N)
TK_HOVER = 2  # the nominal hover thrust m g / 4 of one rotor (N)
TK_DT = 3  # control period (s): the reward is a rate times dt
TK_W_YAW, TK_W_EFFORT = 4, 5  # weights of the yaw error and of the effort against the position error
TK_PENALTY = 6  # the reward of the step that terminates
TK_ACTION = 7  # what the action commands (``ACTIONS``: 0 rotors, 1 attitude, 2 ctbr)
TK_ARM, TK_KYAW = 8, 9  # the vehicle's allocation: arm (m) and yaw coefficient (m)
TK_FW = 10  # the firmware's parameters (control/firmware.py, layout FW_*)
N_TASK = TK_FW + N_FW

ACTIONS = firmware.INTERFACES
"""What an action commands, by code (TK_ACTION): rotor thrusts, collective thrust and attitude, or collective
thrust and body rates."""
ACTION_TILT_MAX = TILT_BUDGET
"""Roll and pitch of the attitude actions -1 and +1 (rad): the tuning budget's tilt."""
ACTION_RATE_MAX = 3.84
"""Body rates of the rate actions -1 and +1 (rad/s): 220 deg/s, PX4's default roll and pitch rate limit."""

_TWO_PI = 2.0 * math.pi


@jit
def wrap(a):
    """The angle ``a`` in [-pi, pi)."""
    return a - _TWO_PI * math.floor(a / _TWO_PI + 0.5)


@jit
def clip(v, bound):
    """``v`` clipped to [-bound, bound]; 0 when it is NaN."""
    if v > bound:
        return bound
    if v < -bound:
        return -bound
    if math.isnan(v):
        return 0.0
    return v


@jit
def unit(a):
    """The action entry ``a`` as a float64 clipped to [-1, 1]."""
    return min(max(np.float64(a), -1.0), 1.0)


@jit
def rotor_level(a, task):
    """The rotor thrust (N) of the action entry ``a``: -1 is TK_FMIN, +1 TK_FMAX, linearly, clipped to them."""
    lo, hi = task[TK_FMIN], task[TK_FMAX]
    return lo + 0.5 * (unit(a) + 1.0) * (hi - lo)


@jit
def thrust_commands(action, task, f_cmd):
    """Rotor thrust commands (N) of the normalised ``action`` (4,), each entry's ``rotor_level``."""
    for i in range(4):
        f_cmd[i] = rotor_level(action[i], task)


@jit
def firmware_workspace():
    """Scratch of ``commands``: the attitude setpoint and its SO(3) errors (3, 3) each, their rotations (18),
    the rate setpoints (3), U (4) and the mixed thrusts (4)."""
    return np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(18), np.zeros(3), np.zeros(4), np.zeros(4)


@jit
def commands(action, task, seen, z, work, f_cmd):
    """Rotor thrust commands (N) into ``f_cmd`` of the normalised ``action`` (4,) of kind TK_ACTION (module
    docstring) for the sensed measurement ``seen``: directly (``thrust_commands``), or through the firmware's
    loops with their integrals ``z`` (3, stepped) and mixed. ``work``: the firmware's scratch
    (``firmware_workspace``)."""
    att, err, rot, omega_sp, u, f_wanted = work
    kind = task[TK_ACTION]
    thrust_commands(action, task, f_cmd)  # the rotor action's thrusts, replaced below for a firmware action
    u[0] = 4.0 * rotor_level(action[0], task)
    tilt = (ACTION_TILT_MAX, ACTION_TILT_MAX, math.pi)
    for j in range(3):
        att[j, 0], att[j, 1], att[j, 2] = unit(action[1 + j]) * tilt[j], 0.0, 0.0
    firmware.rate_setpoint(seen, att, task[TK_FW + firmware.FW_KATT], rot, err, omega_sp)
    for j in range(3):
        omega_sp[j] = unit(action[1 + j]) * ACTION_RATE_MAX if kind == IF_CTBR else omega_sp[j]
    firmware.torques(task, TK_FW, z, 0, seen, omega_sp, u)
    thrusts_from_inputs(u, task[TK_ARM], task[TK_KYAW], f_wanted)
    held = mix(f_wanted, u, task[TK_KYAW], task[TK_FMIN], task[TK_FMAX], True)
    firmware.integrate(task, TK_FW, z, 0, seen, omega_sp, held)
    flies = (kind == IF_ATTITUDE) | (kind == IF_CTBR)
    for i in range(4):
        f_cmd[i] = f_wanted[i] if flies else f_cmd[i]
    return alive(None, action, task, seen, z, work, f_cmd)


@jit
def observe(seen, r, preview, out):
    """The observation (layout OB_*) of the measurement ``seen`` against the reference ``r`` (4, 3) and
    the reference ``preview`` (N_PREVIEW, 4, 3) ahead, into ``out`` (N_OBS,)."""
    for i in range(3):
        out[OB_POS + i] = clip(seen[MS_POS + i] - r[i, 0], POSITION_LIMIT)
        out[OB_VEL + i] = clip(seen[MS_VEL + i] - r[i, 1], VELOCITY_LIMIT)
        out[OB_RATES + i] = clip(seen[MS_OMEGA + i], RATE_LIMIT)
    out[OB_YAW] = clip(wrap(seen[MS_EULER + 2] - r[3, 0]), math.pi)
    for i in range(9):
        out[OB_R + i] = clip(seen[MS_R + i], 1.0)
    for j in range(N_PREVIEW):
        for i in range(3):
            out[OB_PREVIEW + 3 * j + i] = clip(preview[j, i, 0] - seen[MS_POS + i], POSITION_LIMIT)


@jit
def reward(meas, r, f, task):
    """The reward of a step that ends at the true measurement ``meas`` against the reference ``r``, the
    rotors having given ``f``: -dt (|p - p_d|^2 + w_yaw e_psi^2 + w_effort sum_i ((f_i - f_hover) / span)^2),
    span = TK_FMAX - TK_FMIN."""
    position = 0.0
    for i in range(3):
        e = meas[MS_POS + i] - r[i, 0]
        position += e * e
    yaw = wrap(meas[MS_EULER + 2] - r[3, 0])
    span = task[TK_FMAX] - task[TK_FMIN]
    effort = 0.0
    for i in range(4):
        x = (f[i] - task[TK_HOVER]) / span
        effort += x * x
    return -task[TK_DT] * (position + task[TK_W_YAW] * yaw * yaw + task[TK_W_EFFORT] * effort)
