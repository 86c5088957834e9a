"""Reaching laws: the target s' that a controller imposes on its sliding variable.

Every law has the signature ``law(s, e, g, z) -> (s_dot, z_dot, ok)``: sliding variable s, raw
tracking error e, the channel's gain row g (the law reads slots G_R0 .. G_R0+5), and the law's
internal state z (the super-twisting integral, or an integrator). It returns the target s', the rate
of its state and False when the law cannot be evaluated (an exponential gain about to overflow).
The slot meanings and admissible ranges of each law are in its registry record (``LAWS``).
"""

import math

from ..core.jit import jit
from ..core.piece import Parameter, Piece, Table
from .cascade_slots import G_R0

# beta sqrt|s| beyond which exp(2 beta sqrt|s|) would come close to overflowing a double (e^709).
_EXP_ARG_MAX = 300.0


@jit
def _sign(s):
    if s > 0.0:
        return 1.0
    if s < 0.0:
        return -1.0
    return 0.0


@jit
def exponential_super_twisting(s, e, g, z):
    """Super-twisting with exponential gain (paper's reaching law; controller-math section 5).

    Lambda1 = k exp(beta |s|^1/2) |s|^1/2 sign s,
    Lambda2' = -kp2 k^2 exp(2 beta |s|^1/2) sign(s) (1 + beta |s|^1/2),   s' = -kp1 Lambda1 + Lambda2.
    beta = 1 is the paper's law; beta = 0 is the constant-gain generalized super-twisting algorithm,
    equal to Levant's classic s' = -k1 |s|^1/2 sign s + v, v' = -k2 sign s with k1 = kp1 k, k2 = kp2 k^2.
    Slots: k, kp1, kp2, beta.
    """
    k, kp1, kp2, beta = g[G_R0], g[G_R0 + 1], g[G_R0 + 2], g[G_R0 + 3]
    sq = math.sqrt(abs(s))
    if beta * sq > _EXP_ARG_MAX:
        return 0.0, 0.0, False
    eg = math.exp(beta * sq)
    sg = _sign(s)
    lambda1 = k * eg * sq * sg
    return -kp1 * lambda1 + z, -kp2 * k * k * eg * eg * sg * (1.0 + beta * sq), True


@jit
def enhanced_exponential(s, e, g, z):
    """EERL (Mozayan et al., IEEE TIE 63(10):6148-6159, 2016; baselines.md).

    s' = -k / N(s, e) sign s, N = delta0 + (1 + 1/|e| - delta0) exp(-alpha |s|^p), with |e| floored at
    e_floor. Slots: k, delta0, alpha, p, e_floor.
    """
    k, delta0, alpha, p, e_floor = g[G_R0], g[G_R0 + 1], g[G_R0 + 2], g[G_R0 + 3], g[G_R0 + 4]
    n = delta0 + (1.0 + 1.0 / max(abs(e), e_floor) - delta0) * math.exp(-alpha * abs(s) ** p)
    return -k / n * _sign(s), 0.0, True


@jit
def fixed_time_power(s, e, g, z):
    """IFPRRL, ASSUMED FORM (no source defines the name; baselines.md): a double-power fixed-time law
    plus a linear term, s' = -k1 |s|^a1 sign s - k2 |s|^a2 sign s - k3 s, 0 < a1 < 1 < a2.
    Slots: k1, k2, k3, a1, a2.
    """
    k1, k2, k3, a1, a2 = g[G_R0], g[G_R0 + 1], g[G_R0 + 2], g[G_R0 + 3], g[G_R0 + 4]
    a = abs(s)
    return -(k1 * a**a1 + k2 * a**a2) * _sign(s) - k3 * s, 0.0, True


@jit
def proportional_integral(s, e, g, z):
    """Linear law with integral action, s' = -kp s - ki z, z' = s (z starts at 0).

    On s = e' + c e with the raw error this is the cascade of flight stacks (PX4): a P loop on the
    error, v_sp = v_d - c e, and a PI loop on the velocity error s = v - v_sp, with feed-forward.
    Since z = int(s) = e - e(0) + c int(e), it is the PID e'' = -Kd e' - Kp e - Ki I on e with
    Kd = c + kp, Kp = kp c + ki, Ki = ki c and the integral I = int(e) - e(0)/c (the velocity
    integrator starts at 0). Every stable PID with Ki > 0 has such a (c, kp, ki): -c is a real root of
    its characteristic polynomial. Slots: kp, ki.
    """
    return -g[G_R0] * s - g[G_R0 + 1] * z, s, True


@jit
def error_feedback(s, e, g, z):
    """s' = -k e. On s = e' + c e with the raw error it closes e'' = -c e' - k e: a PD on e with
    feed-forward and any damping (the outer loop of Lee et al.'s SE(3) controller, k_x = m k,
    k_v = m c). Slot: k.
    """
    return -g[G_R0] * e, 0.0, True


@jit
def capped_exponential_super_twisting(s, e, g, z):
    """Super-twisting with the exponential gain capped: kappa(s) = min(exp(beta |s|^1/2), kappa_max).

    phi1 = k kappa(s) |s|^1/2 sign s and phi2 = phi1' phi1, the generalized super-twisting pair of
    the paper's law (``exponential_super_twisting``) with its gain bounded:
    Lambda1 = phi1, Lambda2' = -kp2 k^2 kappa^2 sign(s) (1 + beta |s|^1/2) below the cap and
    -kp2 k^2 kappa_max^2 sign s above it (there phi1 = k kappa_max |s|^1/2 sign s, so phi1' phi1 = k^2
    kappa_max^2 / 2, the 1/2 folded into kp2 as in the paper's law): beyond |s| = (ln kappa_max / beta)^2 the
    law is Levant's classic one with k1 = kp1 k kappa_max, k2 = kp2 k^2 kappa_max^2, whose limit cycle
    under a rotor lag is attracting (docs/lag-aware.md). kappa_max = 1 is the constant-gain law; below the
    cap it equals the paper's law bit for bit. Slots: k, kp1, kp2, beta, kappa_max.
    """
    k, kp1, kp2, beta, kmax = g[G_R0], g[G_R0 + 1], g[G_R0 + 2], g[G_R0 + 3], g[G_R0 + 4]
    sq = math.sqrt(abs(s))
    sg = _sign(s)
    if beta * sq < math.log(kmax):
        eg = math.exp(beta * sq)
        growth = 1.0 + beta * sq
    else:
        eg, growth = kmax, 1.0
    lambda1 = k * eg * sq * sg
    return -kp1 * lambda1 + z, -kp2 * k * k * eg * eg * sg * growth, True


@jit
def generalized_super_twisting(s, e, g, z):
    """The generalized super-twisting algorithm (Moreno & Osorio, IEEE TAC 57(4):1035-1040, 2012):

    phi1 = |s|^1/2 sign s + beta s,  phi2 = phi1' phi1 = 1/2 sign s + 3/2 beta |s|^1/2 sign s + beta^2 s,
    s' = -k1 phi1 + v,  v' = -k2 phi2.
    The linear terms make it fast far from s = 0, and the ratio phi2 / phi1 stays bounded (it tends to
    beta), unlike an exponential gain's. beta = 0 is Levant's classic law with k2 / 2 for its k2.
    Slots: k1, k2, beta.
    """
    k1, k2, beta = g[G_R0], g[G_R0 + 1], g[G_R0 + 2]
    sq = math.sqrt(abs(s))
    sg = _sign(s)
    phi1 = sq * sg + beta * s
    phi2 = 0.5 * sg + 1.5 * beta * sq * sg + beta * beta * s
    return -k1 * phi1 + z, -k2 * phi2, True


RL_EXP_STA, RL_EERL, RL_IFPRRL, RL_PI, RL_PD, RL_CAPPED_STA, RL_GSTA = range(7)


@jit
def _unknown(s, e, g, z):
    """A law no record has: NaN, so that such a run ends as a non-finite state instead of flying another
    law (a compiled kernel cannot raise)."""
    return math.nan, math.nan, True


# Ranges: gains positive (beta = 0, k3 = 0 and ki = 0 switch a term off); EERL's 0 < delta0 < 1
# (Mozayan et al.); the fixed-time law's exponents 0 < a1 < 1 < a2; a gain cap kappa_max >= 1 (1: constant gain).
LAW = "reaching law"
LAWS = Table(
    LAW,
    (
        Piece(
            LAW,
            "exp_super_twisting",
            RL_EXP_STA,
            exponential_super_twisting,
            "super-twisting with exponential gain, the paper's (beta = 0: constant gain)",
            (Parameter("k", gt=0), Parameter("kp1", gt=0), Parameter("kp2", gt=0), Parameter("beta", ge=0)),
        ),
        Piece(
            LAW,
            "eerl",
            RL_EERL,
            enhanced_exponential,
            "enhanced exponential reaching law (Mozayan et al. 2016)",
            (
                Parameter("k", gt=0),
                Parameter("delta0", gt=0, lt=1),
                Parameter("alpha", gt=0),
                Parameter("p", gt=0),
                Parameter("e_floor", gt=0),
            ),
        ),
        Piece(
            LAW,
            "ifpprl",
            RL_IFPRRL,
            fixed_time_power,
            "double-power fixed-time law plus a linear term (assumed form)",
            (
                Parameter("k1", gt=0),
                Parameter("k2", gt=0),
                Parameter("k3", ge=0),
                Parameter("a1", gt=0, lt=1),
                Parameter("a2", gt=1),
            ),
        ),
        Piece(
            LAW,
            "pi",
            RL_PI,
            proportional_integral,
            "linear law with integral action (a PID with the raw error)",
            (Parameter("kp", gt=0), Parameter("ki", ge=0)),
        ),
        Piece(
            LAW,
            "pd",
            RL_PD,
            error_feedback,
            "error feedback s' = -k e (a PD with the raw error)",
            (Parameter("k", gt=0),),
        ),
        Piece(
            LAW,
            "capped_super_twisting",
            RL_CAPPED_STA,
            capped_exponential_super_twisting,
            "super-twisting with the exponential gain capped at kappa_max (bounded gain)",
            (
                Parameter("k", gt=0),
                Parameter("kp1", gt=0),
                Parameter("kp2", gt=0),
                Parameter("beta", ge=0),
                Parameter("kappa_max", ge=1),
            ),
        ),
        Piece(
            LAW,
            "gsta",
            RL_GSTA,
            generalized_super_twisting,
            "generalized super-twisting algorithm (Moreno & Osorio 2012)",
            (Parameter("k1", gt=0), Parameter("k2", gt=0), Parameter("beta", ge=0)),
        ),
    ),
    _unknown,
)
"""The registry records of the reaching laws; parameters are the gain slots from G_R0."""

reaching_law = LAWS.dispatch
"""``reaching_law(code, s, e, g, z)``: the reaching law with code ``code`` (NaN for an unknown code)."""

REACHING_NAMES = LAWS.names
"""Names of the reaching laws, indexed by their code."""
PARAMETERS = tuple(law.names for law in LAWS.pieces)
"""Slot names of each law's parameters, in slot order from G_R0."""
