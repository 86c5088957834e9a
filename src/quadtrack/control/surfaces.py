"""Sliding surface on the transformed error (controller-math section 4).

s = lam' + g(lam) q(lam), g = 1 + c1 ln(c2 cosh lam), q = c3 lam + c4 sig^a(lam), so that
s' = lam'' + K lam' with K = s_e1 + s_e2 = c1 tanh(lam) q + g (c3 + c4 a |lam|^(a-1)).
c1 = c4 = 0 gives the linear surface s = lam' + c3 lam with K = c3; one function serves both.
"""

import math

from ..core.jit import jit
from .cascade_slots import G_A, G_C1, G_C2, G_C3, G_C4


@jit
def cosh_terms(x, c, m):
    """``(ln(c cosh x), tanh x)`` from m = e^(-2|x|) - 1, without overflow for large |x|:
    ln(c cosh x) = |x| + ln(c (2 + m) / 2) and tanh |x| = -m / (2 + m)."""
    return abs(x) + math.log(0.5 * c * (2.0 + m)), math.copysign(-m / (2.0 + m), x)


@jit
def surface(lam, lam_dot, g):
    """Sliding variable and its lam'-coefficient: returns ``(s, K)`` with s' = lam'' + K lam'."""
    return surface_given(lam, lam_dot, g, math.expm1(-2.0 * abs(lam)))


@jit
def surface_given(lam, lam_dot, g, m):
    """``surface`` with m = e^(-2|lam|) - 1 given (the funnel transform has it without an exponential)."""
    c1, c3, c4, a = g[G_C1], g[G_C3], g[G_C4], g[G_A]
    al = abs(lam)
    # |lam|^(a-1) (a > 1; exp and log are cheaper than pow), and the gain's terms: both only when used,
    # so the linear surface c1 = c4 = 0 costs no transcendental function
    pw1 = math.exp((a - 1.0) * math.log(al)) if c4 != 0.0 and al > 0.0 else 0.0
    q = c3 * lam + c4 * math.copysign(al * pw1, lam)
    lc, th = cosh_terms(lam, g[G_C2], m) if c1 != 0.0 else (0.0, 0.0)
    gain = 1.0 + c1 * lc
    dq = c3 + c4 * a * pw1
    return lam_dot + gain * q, c1 * th * q + gain * dq
