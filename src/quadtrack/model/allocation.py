"""Rotor allocation U = A F and its inverse (paper's rotor equations; controller-math section 2).

Rows of A, seed order: U1 = F1+F2+F3+F4, U2 = (F4-F2) L, U3 = (F3-F1) L, U4 = (F4+F2-F1-F3) k_yaw.
The paper uses k_yaw = L; a real rotor has a drag-to-thrust coefficient of about 0.01-0.02 m.
"""

import numpy as np

from ..core.jit import alive, jit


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


MIXERS = ("clip", "prioritised")
"""The rotor mixings by code: ``clip`` clips each rotor thrust of A^-1 U alone; ``prioritised`` gives
roll and pitch first, the collective thrust second and yaw last what the rotors have (``mix``)."""
PRIORITISED = float(MIXERS.index("prioritised"))
"""The code of the prioritised mixing, as a controller's parameter row holds it."""


@jit
def mix(f, u, kyaw, f_min, f_max, prioritised):
    """The rotor thrusts ``f`` = A^-1 U of the inputs ``u`` (``thrusts_from_inputs``) brought into
    [f_min, f_max] in place: unchanged where they fit; else each rotor clipped alone, or with
    ``prioritised`` as flight stacks mix (``_desaturate``). Returns whether a rotor is at a limit (clipped
    to it, or commanded to it).

    A yaw torque costs a real rotor 10-40 times the thrust difference a roll torque of the same size does
    (k_yaw 0.005-0.03 m against L 0.04-0.25 m), so a plain clip lets a yaw error take the roll and pitch
    authority a vehicle needs to stay upright."""
    fits = min(f[0], f[1], f[2], f[3]) >= f_min and max(f[0], f[1], f[2], f[3]) <= f_max
    if prioritised and not fits:
        _desaturate(0.25 * u[0], 0.25 * u[3] / kyaw, f_min, f_max, f)
    return alive(limit_thrusts(f, f_min, f_max), f, u)


@jit
def _desaturate(a, w, f_min, f_max, f):
    """Thrusts ``f`` = A^-1 U (collective share ``a``, yaw share ``w``: rotors 2 and 4 carry +w, 1 and 3 -w)
    brought into [f_min, f_max]. First the thrusts of (U1, U2, U3, 0): above the range they are shifted down
    together (the collective gives way to roll and pitch); below it, or wider than the range, their roll
    and pitch part is scaled down about the collective share (kept in range), never raised: a vehicle
    does not climb to make room for a torque. Then the largest share of the yaw part in [0, 1] that keeps
    every rotor in range."""
    for i in range(4):
        f[i] -= w if i % 2 else -w
    hi, lo = max(f[0], f[1], f[2], f[3]), min(f[0], f[1], f[2], f[3])
    if hi > f_max and hi - lo <= f_max - f_min:
        for i in range(4):
            f[i] -= hi - f_max
        a -= hi - f_max
    centre, scale = min(max(a, f_min), f_max), 1.0
    for i in range(4):
        d = f[i] - a
        if centre + d > f_max:
            scale = min(scale, (f_max - centre) / d)
        elif centre + d < f_min:
            scale = min(scale, (f_min - centre) / d)
    if scale < 1.0 or centre != a:
        for i in range(4):
            f[i] = centre + scale * (f[i] - a)
    share = 1.0
    for i in range(4):
        y = w if i % 2 else -w
        room = f_max - f[i] if y > 0.0 else f_min - f[i]
        if y != 0.0:
            share = min(share, max(room / y, 0.0))
    for i in range(4):
        f[i] += share * (w if i % 2 else -w)
    return alive(None, f)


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
