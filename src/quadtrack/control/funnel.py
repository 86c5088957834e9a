"""Prescribed-performance funnel and error transform (controller-math section 3).

rho(t) = (rho0 - rhoinf) exp(-kappa t) + rhoinf bounds the error: -delta+ rho < e < delta- rho.
lambda = 1/2 ln((delta+ + alpha) / (delta- - alpha)) with alpha = e / rho maps the funnel onto the
real line; a controller that keeps lambda bounded keeps e inside the funnel.
"""

import math

from ..jit import jit
from ..layout import G_DMINUS, G_DPLUS, G_KAPPA, G_RHO0, G_RHOINF


@jit
def performance(t, rho0, rhoinf, kappa):
    """rho, rho' and rho'' at time t (section 3)."""
    a = (rho0 - rhoinf) * math.exp(-kappa * t)
    return a + rhoinf, -kappa * a, kappa * kappa * a


@jit
def transform(alpha, dplus, dminus):
    """lambda = S^-1(alpha) = 1/2 ln((delta+ + alpha) / (delta- - alpha)), for -delta+ < alpha < delta-."""
    return 0.5 * math.log((dplus + alpha) / (dminus - alpha))


@jit
def inverse_transform(lam, dplus, dminus):
    """alpha = S(lambda) = (delta- e^lambda - delta+ e^-lambda) / (e^lambda + e^-lambda)."""
    ep, em = math.exp(lam), math.exp(-lam)
    return (dminus * ep - dplus * em) / (ep + em)


@jit
def bound_ratio(e, rho, dplus, dminus):
    """How far e has used its funnel: e / (delta- rho) above zero, -e / (delta+ rho) below; >= 1 is out."""
    if e >= 0.0:
        return e / (dminus * rho)
    return -e / (dplus * rho)


@jit
def funnel_error(e, ed, xdd, t, g):
    """Transformed error of one channel with the funnel of gain row ``g`` (section 3).

    Parameters: error e = x1 - x1d, its rate ed, the reference acceleration xdd = x1d'', time t.
    Returns ``(lam, lam_dot, r, F, inside)`` with lam_dot = r beta, beta = e' - e rho'/rho, and
    F = F1 + F2 such that lam'' = r G u + r (f + d) + F. ``inside`` is False when e has left the
    funnel, where lambda does not exist (the other values are then zero).
    """
    dp, dm = g[G_DPLUS], g[G_DMINUS]
    rho, rhod, rhodd = performance(t, g[G_RHO0], g[G_RHOINF], g[G_KAPPA])
    alpha = e / rho
    if not (-dp < alpha < dm):
        return 0.0, 0.0, 0.0, 0.0, False
    ip, im = 1.0 / (dp + alpha), 1.0 / (dm - alpha)
    h = ip + im
    hp = im * im - ip * ip
    r = h / (2.0 * rho)
    beta = ed - e * rhod / rho
    rd = -rhod * h / (2.0 * rho * rho) + hp * (beta / rho) / (2.0 * rho)
    f1 = -r * (xdd + ed * rhod / rho + e * (rhodd / rho - (rhod / rho) ** 2))
    return 0.5 * math.log((dp + alpha) / (dm - alpha)), r * beta, r, f1 + rd * beta, True


@jit
def raw_error(e, ed, xdd, t, g):
    """No funnel: lambda = e, r = 1, F = -x1d'' (the conventional controllers of baselines.md)."""
    return e, ed, 1.0, -xdd, True


TR_RAW, TR_FUNNEL = 0, 1
TRANSFORM_NAMES = ("raw", "funnel")
"""Names of the error transforms, indexed by their code."""


@jit
def error_transform(code, e, ed, xdd, t, g):
    """The error transform with code ``code``: (e, e', x1d'', t, gains) -> (lam, lam', r, F, ok)."""
    if code == TR_FUNNEL:
        return funnel_error(e, ed, xdd, t, g)
    return raw_error(e, ed, xdd, t, g)
