"""Wind: a constant mean plus Dryden turbulence (MIL-F-8785C), each world axis a shaping filter driven by
seeded white noise, discretised by Tustin's rule at the control period and held over it.

Along world x (longitudinal) H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + (L_u / V) s); along y and z
(lateral, vertical) H(s) = sigma sqrt(2 L / (pi V)) (1 + 2 sqrt(3) (L / V) s) / (1 + (2 L / V) s)^2.
Both are (K (1 + c s) / (1 + T s)^2) with c = T for the first, and integral_0^inf |H(jw)|^2 dw = sigma^2,
so white noise of intensity pi (samples of variance pi / dt) gives the variance sigma^2.
The noise of control step k of a run is a pure function of (run seed, k) (``counter_rng.normal_quad`` on its
own stream), like the measurement noise: a run's wind is the same alone or in a batch.
"""

import math

from ..core.counter_rng import normal_quad
from ..core.jit import jit
from ..core.layout import P_AIRSPEED, P_GUST_LENGTH, P_GUST_SIGMA, P_WIND
from .rigid_body_slots import PS_GUST, PS_WIND

WIND_STREAM = 1
"""The counter word that separates the wind's draws from the measurement noise's (stream 0)."""


@jit
def shaping(axis, sigma, length, airspeed):
    """(K, c, T) of the Dryden filter of world axis ``axis`` (0 longitudinal, else lateral/vertical)."""
    k = sigma * math.sqrt(2.0 * length / (math.pi * airspeed))
    if axis == 0:
        return k, length / airspeed, length / airspeed
    return k, 2.0 * math.sqrt(3.0) * length / airspeed, 2.0 * length / airspeed


@jit
def tustin(k, c, tc, dt):
    """Coefficients (b0, b1, b2, a1, a2) of K (1 + c s) / (1 + T s)^2 (T = ``tc``) by Tustin's rule,
    s = (2 / dt) (1 - z^-1) / (1 + z^-1)."""
    g = 2.0 / dt
    p0, p1, q0, q1 = 1.0 + c * g, 1.0 - c * g, 1.0 + tc * g, 1.0 - tc * g
    d0 = q0 * q0
    return k * p0 / d0, k * (p0 + p1) / d0, k * p1 / d0, 2.0 * q0 * q1 / d0, q1 * q1 / d0


@jit
def filter_step(ps, at, coefficients, x):
    """One step of the filter whose two states are ``ps[at:at + 2]`` (transposed direct form II) for the
    input x; returns its output."""
    b0, b1, b2, a1, a2 = coefficients
    y = b0 * x + ps[at]
    ps[at] = b1 * x - a1 * y + ps[at + 1]
    ps[at + 1] = b2 * x - a2 * y
    return y


@jit
def gusts_on(p):
    """Whether the parameter row ``p`` has turbulence."""
    return (p[P_GUST_SIGMA] > 0.0) | (p[P_GUST_SIGMA + 1] > 0.0) | (p[P_GUST_SIGMA + 2] > 0.0)


@jit
def hold(ps, p, seed, k, dt):
    """The wind over control period k into ``ps[PS_WIND:PS_WIND + 3]``: the mean plus the turbulence
    filters stepped once with that period's noise."""
    for i in range(3):
        ps[PS_WIND + i] = p[P_WIND + i]
    if not gusts_on(p):
        return
    n0, n1, n2, _ = normal_quad(seed, k, 0, WIND_STREAM)
    scale = math.sqrt(math.pi / dt)
    _gust(ps, p, 0, scale * n0, dt)
    _gust(ps, p, 1, scale * n1, dt)
    _gust(ps, p, 2, scale * n2, dt)


@jit
def _gust(ps, p, axis, x, dt):
    sigma = p[P_GUST_SIGMA + axis]
    if sigma > 0.0:
        k, c, tc = shaping(axis, sigma, p[P_GUST_LENGTH + axis], p[P_AIRSPEED])
        ps[PS_WIND + axis] += filter_step(ps, PS_GUST + 2 * axis, tustin(k, c, tc, dt), x)
