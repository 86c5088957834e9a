"""Prescribed-performance funnel and error transform (controller-math section 3).

rho(t) = (rho0 - rhoinf) exp(-kappa t) + rhoinf bounds the error: -delta+ rho < e < delta- rho.
lambda = 1/2 ln((delta+ + alpha) / (delta- - alpha)) with alpha = e / rho maps the funnel onto the
real line; a controller that keeps lambda bounded keeps e inside the funnel.
"""

import math

from ..core.jit import jit
from ..core.piece import Piece, Table
from .cascade_slots import G_CLIP, G_DMINUS, G_DPLUS, G_KAPPA, G_RHO0, G_RHOINF


@jit
def performance_from_decay(decay, rho0, rhoinf, kappa):
    """rho, rho' and rho'' from the decay factor exp(-kappa t), which funnels of one kappa share."""
    a = (rho0 - rhoinf) * decay
    return a + rhoinf, -kappa * a, kappa * kappa * a


@jit
def performance(t, rho0, rhoinf, kappa):
    """rho, rho' and rho'' at time t (section 3)."""
    return performance_from_decay(math.exp(-kappa * t), rho0, rhoinf, kappa)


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
def opening_width(e, rho, share, dplus, dminus):
    """The width w to add to the bound rho so that e takes the share ``share`` of it,
    |e| = share delta (rho + w) with the delta of e's side; 0 when e takes no more than that already
    (section 9: the funnel opened from the error)."""
    delta = dminus if e >= 0.0 else dplus
    return max(0.0, abs(e) / (delta * share) - rho)


@jit
def widened(funnel, width, decay, chi1, chi2, kchi):
    """The bound (b, b', b'') a law uses (section 9): the prescribed ``funnel`` (rho, rho', rho'')
    widened by the larger of ``width``, the width added when the funnel was last opened or widened
    (decaying as exp(-decay t)), and |chi1| of the saturation-aware widening. While |chi1| leads, the
    bound follows it (chi1' = chi2 - k chi1 exactly; chi1'' leaves out the input difference of the step,
    unknown before the law); once it falls behind, the width it reached decays smoothly, so the bound
    never shrinks faster than ``decay`` allows. Returns ``(b, b', b'', leads)``; ``funnel`` itself
    when nothing is added, so the options cost nothing while they are idle."""
    rho, rhod, rhodd = funnel
    chi = abs(chi1)
    if chi != 0.0 and chi >= width:
        sgn = math.copysign(1.0, chi1)
        chi1d = chi2 - kchi * chi1
        return rho + chi, rhod + sgn * chi1d, rhodd - sgn * kchi * (chi2 + chi1d), True
    if width == 0.0:
        return rho, rhod, rhodd, False
    return rho + width, rhod - decay * width, rhodd + decay * decay * width, False


@jit
def funnel_error_at(e, ed, xdd, funnel, g):
    """Transformed error of one channel against the funnel value ``funnel = (rho, rho', rho'')``
    (section 3); the deltas come from the gain row ``g``.

    Parameters: error e = x1 - x1d, its rate ed, the reference acceleration xdd = x1d''.
    Returns ``(lam, lam_dot, r, F, inside, m)`` with lam_dot = r beta, beta = e' - e rho'/rho, and
    F = F1 + F2 such that lam'' = r G u + r (f + d) + F. ``inside`` is False when e has left the
    funnel, where lambda does not exist (the other values are then zero). m = e^(-2|lam|) - 1, which the
    surface needs: e^(2 lam) = (delta+ + alpha) / (delta- - alpha) gives it without an exponential.
    With the clip share G_CLIP > 0 of the row, alpha beyond that share of its delta takes ``_clipped``'s
    linear continuation (0: no clip, the transform above everywhere).
    """
    dp, dm = g[G_DPLUS], g[G_DMINUS]
    rho, rhod, rhodd = funnel
    inv = 1.0 / rho
    alpha = e * inv
    if not (-dp < alpha < dm):
        return 0.0, 0.0, 0.0, 0.0, False, 0.0
    clip = g[G_CLIP]
    if clip > 0.0 and not (-clip * dp <= alpha <= clip * dm):
        return _clipped(e, ed, xdd, funnel, dp, dm, clip)
    ip, im = 1.0 / (dp + alpha), 1.0 / (dm - alpha)
    h = ip + im
    hp = im * im - ip * ip
    mu = rhod * inv  # rho'/rho
    r = 0.5 * h * inv
    beta = ed - e * mu
    rd = 0.5 * inv * (hp * beta * inv - mu * h)
    f1 = -r * (xdd + ed * mu + e * (rhodd * inv - mu * mu))
    diff = dp - dm + 2.0 * alpha  # (delta+ + alpha) - (delta- - alpha), the sign of lam
    m = -diff * ip if diff >= 0.0 else diff * im
    return 0.5 * math.log((dp + alpha) * im), r * beta, r, f1 + rd * beta, True, m


@jit
def _clipped(e, ed, xdd, funnel, dp, dm, clip):
    """``funnel_error_at`` beyond the clip share ``clip`` of the funnel: lambda continued linearly in alpha
    past alpha_c = clip delta (the delta of e's side), lambda = lambda(alpha_c) + h(alpha_c) (alpha -
    alpha_c) / 2, so that its gain r = h(alpha_c) / (2 rho) stays the one at the clip instead of growing
    without bound at the edge; lambda is continuous with its first derivative there, and F, which holds
    the curvature term h'(alpha) alpha'^2 / 2 that the continuation has not (h' = 0 beyond), jumps."""
    rho, rhod, rhodd = funnel
    inv = 1.0 / rho
    alpha = e * inv
    ac = clip * dm if alpha > 0.0 else -clip * dp
    ip, im = 1.0 / (dp + ac), 1.0 / (dm - ac)
    h = ip + im
    mu = rhod * inv
    r = 0.5 * h * inv
    beta = ed - e * mu
    rd = -0.5 * inv * mu * h
    f1 = -r * (xdd + ed * mu + e * (rhodd * inv - mu * mu))
    lam = 0.5 * math.log((dp + ac) * im) + 0.5 * h * (alpha - ac)
    return lam, r * beta, r, f1 + rd * beta, True, math.expm1(-2.0 * abs(lam))


@jit
def funnel_error(e, ed, xdd, t, g):
    """``funnel_error_at`` with the funnel of gain row ``g`` evaluated at time t."""
    return funnel_error_at(e, ed, xdd, performance(t, g[G_RHO0], g[G_RHOINF], g[G_KAPPA]), g)


@jit
def raw_error(e, ed, xdd, funnel, g):
    """No funnel: lambda = e, r = 1, F = -x1d'' (the conventional controllers of baselines.md)."""
    return e, ed, 1.0, -xdd, True, math.expm1(-2.0 * abs(e))


TR_RAW, TR_FUNNEL = 0, 1


@jit
def _unknown(e, ed, xdd, funnel, g):
    """A transform no record has: NaN (the run ends as non-finite)."""
    return math.nan, math.nan, math.nan, math.nan, True, math.nan


TRANSFORM = "error transform"
TRANSFORMS = Table(
    TRANSFORM,
    (
        Piece(TRANSFORM, "raw", TR_RAW, raw_error, "no funnel: lambda = e, the conventional controllers'"),
        Piece(
            TRANSFORM,
            "funnel",
            TR_FUNNEL,
            funnel_error_at,
            "prescribed performance: lambda maps the channel's funnel onto the real line",
        ),
    ),
    _unknown,
)
"""The registry records of the error transforms; their parameters are the channel's funnel (``Funnel``)."""

error_transform = TRANSFORMS.dispatch
"""``error_transform(code, e, ed, xdd, funnel, g)``: (e, e', x1d'', (rho, rho', rho''), gains) -> (lam, lam',
r, F, ok, e^(-2|lam|) - 1) of the transform with code ``code`` (NaN for an unknown code)."""

TRANSFORM_NAMES = TRANSFORMS.names
"""Names of the error transforms, indexed by their code."""
