"""Rotor allocation U = A F and its inverse (paper's rotor equations; controller-math section 2).

Rows of A, seed order: U1 = F1+F2+F3+F4, U2 = (F4-F2) L, U3 = (F3-F1) L, U4 = (F4+F2-F1-F3) k_yaw.
The paper uses k_yaw = L; a real rotor has a drag-to-thrust coefficient of about 0.01-0.02 m.
"""

import numpy as np

from ..core.jit import jit


def mixer(arm, yaw_coefficient):
    """The allocation matrix A (4 x 4) for arm length L and yaw coefficient k_yaw."""
    return np.array(
        [
            [1.0, 1.0, 1.0, 1.0],
            [0.0, -arm, 0.0, arm],
            [-arm, 0.0, arm, 0.0],
            [-yaw_coefficient, yaw_coefficient, -yaw_coefficient, yaw_coefficient],
        ]
    )


@jit
def thrusts_from_inputs(u, arm, kyaw, f):
    """Rotor thrusts F = A^-1 U, in closed form, written into ``f``."""
    a = 0.25 * u[0]
    b = 0.5 * u[1] / arm
    c = 0.5 * u[2] / arm
    w = 0.25 * u[3] / kyaw
    f[0] = a - c - w
    f[1] = a - b + w
    f[2] = a + c - w
    f[3] = a + b + w


@jit
def inputs_from_thrusts(f, arm, kyaw, u):
    """Inputs U = A F written into ``u``."""
    u[0] = f[0] + f[1] + f[2] + f[3]
    u[1] = (f[3] - f[1]) * arm
    u[2] = (f[2] - f[0]) * arm
    u[3] = (f[3] + f[1] - f[0] - f[2]) * kyaw


@jit
def limit_thrusts(f, f_min, f_max):
    """Clip each rotor thrust to [f_min, f_max]; returns True when any rotor is then at a limit (clipped to
    it, or commanded to it by a controller that clipped first)."""
    at_limit = False
    for i in range(4):
        if f[i] <= f_min:
            f[i] = f_min
            at_limit = True
        elif f[i] >= f_max:
            f[i] = f_max
            at_limit = True
    return at_limit
