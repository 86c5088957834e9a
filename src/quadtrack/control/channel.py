"""One channel's control law, assembled from an error transform, the surface and a reaching law.

u = 1/(G r) [ -F - K lam' + s'_target - r (f + d_hat) ]            (controller-math section 6)

with (lam, lam', r, F) from the error transform (F = F1 + F2), (s, K) from the surface
(s' = lam'' + K lam') and s'_target from the reaching law. The closed loop then obeys
s' = s'_target + r (d - d_hat). With the raw-error transform (r = 1, F = -x1d'') and the linear
surface this is the conventional u = 1/G [x1d'' - f - c e' + s'_target - d_hat] of baselines.md.
"""

from ..core.jit import jit
from .funnel import error_transform
from .reaching import reaching_law
from .surfaces import surface_given


@jit
def control(transform, law, e, ed, xdd, funnel, f, gain, d_hat, g, z):
    """Control input of one channel.

    ``transform`` and ``law`` are the codes of an error transform and a reaching law; ``funnel`` is the
    channel's (rho, rho', rho'') at this step.
    Returns ``(u, s, z_dot, ok)``; ``ok`` is False when the error left the funnel or the law could not
    be evaluated, and then u is meaningless.
    """
    lam, lam_dot, r, big_f, inside, m = error_transform(transform, e, ed, xdd, funnel, g)
    s, k_surf = surface_given(lam, lam_dot, g, m)
    s_dot, z_dot, ok = reaching_law(law, s, e, g, z)
    u = (-big_f - k_surf * lam_dot + s_dot - r * (f + d_hat)) / (gain * r)
    return u, s, z_dot, inside and ok
