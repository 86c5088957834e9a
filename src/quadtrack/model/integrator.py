"""Fixed-step RK4 of the plant with the input held over the step (zero-order hold)."""

import math

from ..disturbances import disturbance
from ..jit import jit
from ..layout import N_STATE
from .dynamics import derivative_at

SMALL_ANGLE = 0.03
"""rad: below it the series of sin and cos below are exact to double round-off (next terms < 1e-19)."""


@jit
def _stage(x, k, a, out):
    for i in range(N_STATE):
        out[i] = x[i] + a * k[i]


@jit
def _rotate(c, s, delta):
    """(cos, sin) of angle + delta from (c, s) of the angle, by the addition theorem; cos delta and
    sin delta by their Taylor series when delta is small, the usual case within one step."""
    if abs(delta) < SMALL_ANGLE:
        d2 = delta * delta
        sd = delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)))
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)))
    else:
        cd, sd = math.cos(delta), math.sin(delta)
    return c * cd - s * sd, s * cd + c * sd


@jit
def _stage_trig(trig, k, a):
    """``attitude_trig`` of the stage state x + a k from that of x (k[3:6] are the Euler-angle rates)."""
    cphi, sphi = _rotate(trig[0], trig[1], a * k[3])
    cth, sth = _rotate(trig[2], trig[3], a * k[4])
    cpsi, spsi = _rotate(trig[4], trig[5], a * k[5])
    return cphi, sphi, cth, sth, cpsi, spsi


@jit
def rk4(x, u, t, h, body, dist_code, dist, src, d, w, trig):
    """Advance ``x`` in place by one RK4 step of length h from time t.

    ``body`` is the plant's ``dynamics.rigid_body``; ``dist_code``, ``dist``, ``src`` the disturbance (its
    kind, parameters and ``disturbances.sources``); ``trig`` is ``dynamics.attitude_trig`` of x. The
    stages' trig come from it by the addition theorem (``_rotate``) instead of three more sines and
    cosines per stage, equal to round-off.
    ``d`` holds the channel disturbances at t on entry and at t + h on return, so consecutive steps
    evaluate each stage time once (the end of one step is the start of the next). ``w`` is a tuple of
    six scratch arrays of length at least 12 (four stage slopes, one stage state, the disturbances at t + h/2);
    separate arrays rather than rows of one keep the step free of reference counting, and loops instead
    of array expressions keep it free of allocations.
    """
    k1, k2, k3, k4, xs, d_mid = w
    derivative_at(x, trig, u, d, body, k1)
    _stage(x, k1, 0.5 * h, xs)
    disturbance(dist_code, t + 0.5 * h, dist, src, d_mid)
    derivative_at(xs, _stage_trig(trig, k1, 0.5 * h), u, d_mid, body, k2)
    _stage(x, k2, 0.5 * h, xs)
    derivative_at(xs, _stage_trig(trig, k2, 0.5 * h), u, d_mid, body, k3)
    _stage(x, k3, h, xs)
    disturbance(dist_code, t + h, dist, src, d)
    derivative_at(xs, _stage_trig(trig, k3, h), u, d, body, k4)
    for i in range(N_STATE):
        x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
