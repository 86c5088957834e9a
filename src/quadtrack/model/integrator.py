"""Fixed-step RK4 of the plant with the input held over the step (zero-order hold)."""

from ..core.angle_sum import add_angle
from ..core.jit import jit
from ..core.layout import N_STATE
from ..scenario.disturbances import disturbance
from .dynamics import derivative_at


@jit
def _stage(x, k, a, out):
    for i in range(N_STATE):
        out[i] = x[i] + a * k[i]


@jit
def _stage_trig(trig, k, a):
    """``attitude_trig`` of the stage state x + a k from that of x (k[3:6] are the Euler-angle rates)."""
    cphi, sphi = add_angle(trig[0], trig[1], a * k[3])
    cth, sth = add_angle(trig[2], trig[3], a * k[4])
    cpsi, spsi = add_angle(trig[4], trig[5], a * k[5])
    return cphi, sphi, cth, sth, cpsi, spsi


@jit
def rk4(x, u, t, h, body, dist_code, dist, src, d, w, trig):
    """Advance ``x`` in place by one RK4 step of length h from time t.

    ``body`` is the plant's ``dynamics.rigid_body``; ``dist_code``, ``dist``, ``src`` the disturbance (its
    kind, parameters and ``disturbances.sources``); ``trig`` is ``dynamics.attitude_trig`` of x. The
    stages' trig come from it by the addition theorem (``angle_sum.add_angle``) instead of three more sines and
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
