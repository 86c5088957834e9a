"""Sliding surface on the transformed error (controller-math section 4).

s = lam' + g(lam) q(lam), g = 1 + c1 ln(c2 cosh lam), q = c3 lam + c4 sig^a(lam), so that
s' = lam'' + K lam' with K = s_e1 + s_e2 = c1 tanh(lam) q + g (c3 + c4 a |lam|^(a-1)).
c1 = c4 = 0 gives the linear surface s = lam' + c3 lam with K = c3; one function serves both.
"""

import math

from ..jit import jit
from ..layout import G_A, G_C1, G_C2, G_C3, G_C4

_LN2 = math.log(2.0)


@jit
def log_cosh(x):
    """ln cosh x without overflow for large |x|."""
    ax = abs(x)
    return ax + math.log1p(math.exp(-2.0 * ax)) - _LN2


@jit
def surface(lam, lam_dot, g):
    """Sliding variable and its lam'-coefficient: returns ``(s, K)`` with s' = lam'' + K lam'."""
    c1, c3, c4, a = g[G_C1], g[G_C3], g[G_C4], g[G_A]
    al = abs(lam)
    pw = al**a
    q = c3 * lam + c4 * math.copysign(pw, lam)
    gain = 1.0 + c1 * (math.log(g[G_C2]) + log_cosh(lam))
    dq = c3 + (c4 * a * pw / al if al > 0.0 else 0.0)
    return lam_dot + gain * q, c1 * math.tanh(lam) * q + gain * dq
