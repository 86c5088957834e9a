"""Describing functions of the reaching laws and the harmonic balance of a channel under rotor lag and delay
(docs/results/describing.md).

A law is replaced by its first harmonic, u = -N(a, w) s for s = a sin(w t) (Boiko & Fridman, IEEE TAC
50(9), 2005; Shtessel, Edwards, Fridman & Levant, *Sliding Mode Control and Observation*, 2014, ch. 5).
The channel seen by its law (eq. L) is the one of channel.py with the actuator that is not instant: the
law sets the target s' of s = lam' + c lam (lam the error, or the funnel's transformed error; c the
surface's slope at 0), the command u_c = -c lam' + s'_target - r d_hat reaches the vehicle through the
rotors' limits (a static odd map, its describing function N_r of the command's amplitude), the rotor lag
tau and the delay T (the measurement delay plus half a control period of the zero-order hold),
G = e^(-pT) / (tau p + 1), and the observer's estimate d_hat = H (measured - believed acceleration),
H = L_obs / (p + L_obs), sees the part of the command the actuator has not yet delivered:

    L(a, p) = G_eff (c p + N (p + c)) / p^2,   G_eff = G N_r / (1 + H (G - 1) N_r).

A limit cycle solves the harmonic balance 1 + L(a, jw) = 0 (eq. HB). It is found where the loop frozen
at the amplitude a changes from unstable to stable along a (Nyquist's count on L, whose open-loop poles
are at 0 only) and refined as a root of eq. HB. It attracts when a larger oscillation meets a stable
frozen loop (Loeb's criterion in its amplitude form), and repels otherwise.

Pure numpy/scipy (not compiled): the laws are those of reaching.py, by name.
"""

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import root
from scipy.special import gammaln

_GL_T, _GL_W = np.polynomial.legendre.leggauss(64)
_GL_T, _GL_W = 0.5 * (_GL_T + 1.0), 0.5 * _GL_W  # on [0, 1]

DF_C1 = 1.1128
"""First-harmonic coefficient of |s|^1/2 sign s: N(a) = DF_C1 / sqrt(a) (Boiko & Fridman 2005)."""


def power_df(alpha: float, a):
    """Describing function of |s|^alpha sign s (eq. P).

    N(a) = (2 / sqrt(pi)) a^(alpha - 1) Gamma(alpha/2 + 1) / Gamma(alpha/2 + 3/2): alpha = 0 is the relay
    4 / (pi a), alpha = 1/2 gives 1.1128 / sqrt(a), alpha = 1 gives 1.

    Parameters
    ----------
    alpha : float
        The power, >= 0.
    a : float or array
        Amplitudes of s, > 0.

    Returns
    -------
    float or array
        N(a), real.
    """
    a = np.asarray(a, dtype=float)
    log_ratio = gammaln(alpha / 2.0 + 1.0) - gammaln(alpha / 2.0 + 1.5)
    return 2.0 / math.sqrt(math.pi) * np.exp(log_ratio + (alpha - 1.0) * np.log(a))


def sta_df(k1: float, k2: float, a, w):
    """Levant's super-twisting law s' = -k1 |s|^1/2 sign s + v, v' = -k2 sign s (eq. STA).

    Parameters
    ----------
    k1, k2 : float
        The gains.
    a : float
        Amplitude of s.
    w : float or array
        Frequencies (rad/s).

    Returns
    -------
    complex or array
        N(a, w) = 1.1128 k1 / sqrt(a) - j 4 k2 / (pi a w).
    """
    return k1 * power_df(0.5, a) - 1j * k2 * power_df(0.0, a) / w


def _exp_series(beta: float, a, shift: float):
    """sum_n beta^n / n! N_(n/2 + shift)(a): the describing function of e^(beta |s|^1/2) |s|^shift sign s,
    term by term (eq. P), an entire series with enough terms for its tail to be below 1e-17 of the sum."""
    a = np.atleast_1d(np.asarray(a, dtype=float))
    x = beta * np.sqrt(a)
    terms = int(40 + 4 * np.max(x, initial=0.0))
    n = np.arange(terms)[:, None]
    with np.errstate(divide="ignore"):
        log_pow = np.where(n > 0, n * np.log(np.maximum(beta, 1e-300)), 0.0)
    log_gamma = gammaln(n / 4.0 + shift / 2.0 + 1.0) - gammaln(n / 4.0 + shift / 2.0 + 1.5)
    log_term = log_pow - gammaln(n + 1.0) + log_gamma + (n / 2.0 + shift - 1.0) * np.log(a)
    if beta == 0.0:
        log_term = np.where(n == 0, log_term, -np.inf)
    return 2.0 / math.sqrt(math.pi) * np.exp(log_term).sum(axis=0)


def exp_sta_df(k: float, kp1: float, kp2: float, beta: float, a, w):
    """The paper's exponential-gain super-twisting law (reaching.exponential_super_twisting; eq. EXP).

    Lambda1 = k e^(beta |s|^1/2) |s|^1/2 sign s, Lambda2' = -kp2 k^2 e^(2 beta |s|^1/2) (1 + beta |s|^1/2)
    sign s, s' = -kp1 Lambda1 + Lambda2. Expanding e^(beta x) = sum beta^n x^n / n! makes each part a
    series of power laws (eq. P):

        N = kp1 k S(beta, 1/2) - j kp2 k^2 [S(2 beta, 0) + beta S(2 beta, 1/2)] / w,

    S(b, q) = sum_n b^n / n! N_(n/2 + q)(a). beta = 0 is ``sta_df`` with k1 = kp1 k, k2 = kp2 k^2.

    Parameters
    ----------
    k, kp1, kp2, beta : float
        The law's slots.
    a : float
        Amplitude of s.
    w : float or array
        Frequencies (rad/s).

    Returns
    -------
    complex or array
        N(a, w).
    """
    p = kp1 * k * _exp_series(beta, a, 0.5)
    q = kp2 * k * k * (_exp_series(2.0 * beta, a, 0.0) + beta * _exp_series(2.0 * beta, a, 0.5))
    return p - 1j * q / w


def odd_harmonic(f, a: float, theta_cut: float | None = None) -> float:
    """The describing function of the odd static law f (eq. F1), (4 / (pi a)) int_0^(pi/2) f(a sin th) sin th dth.

    Gauss-Legendre on [0, cut] with th = cut t^2 (a |s|^1/2 term is smooth in t), and on [cut, pi/2]
    where f has a kink or a jump at ``theta_cut``.

    Parameters
    ----------
    f : callable
        The law, vectorised over an array of its input.
    a : float
        Amplitude of the input, > 0.
    theta_cut : float, optional
        The phase in (0, pi/2) of f's kink or jump.

    Returns
    -------
    float
        N(a).
    """
    cut = math.pi / 2 if theta_cut is None else theta_cut
    th = cut * _GL_T**2
    total = float(np.sum(_GL_W * 2.0 * cut * _GL_T * f(a * np.sin(th)) * np.sin(th)))
    if cut < math.pi / 2:
        th = cut + (math.pi / 2 - cut) * _GL_T
        total += (math.pi / 2 - cut) * float(np.sum(_GL_W * f(a * np.sin(th)) * np.sin(th)))
    return 4.0 / (math.pi * a) * total


def capped_sta_df(k: float, kp1: float, kp2: float, beta: float, kappa_max: float, a: float, w):
    """The super-twisting law with its exponential gain capped (reaching.capped_exponential_super_twisting).

    kappa = min(e^(beta |s|^1/2), kappa_max). Below the cap's amplitude s_c = (ln kappa_max / beta)^2 it is
    ``exp_sta_df``; above it eq. F1 numerically, split where a sin th = s_c (the proportional term has a
    kink there, the integral's a jump).

    Parameters
    ----------
    k, kp1, kp2, beta, kappa_max : float
        The law's slots.
    a : float
        Amplitude of s.
    w : float or array
        Frequencies (rad/s).

    Returns
    -------
    complex or array
        N(a, w).
    """
    s_c = (math.log(kappa_max) / beta) ** 2 if beta > 0.0 else 0.0
    if a <= s_c:
        return exp_sta_df(k, kp1, kp2, beta, a, w)
    cut = math.asin(s_c / a)

    def kappa(x):
        return np.where(x < s_c, np.exp(beta * np.sqrt(x)), kappa_max)

    def growth(x):
        return np.where(x < s_c, 1.0 + beta * np.sqrt(x), 1.0)

    p = odd_harmonic(lambda x: kp1 * k * kappa(x) * np.sqrt(x), a, cut)
    q = odd_harmonic(lambda x: kp2 * k * k * kappa(x) ** 2 * growth(x), a, cut)
    return p - 1j * q / np.asarray(w, dtype=float)


def gsta_df(k1: float, k2: float, beta: float, a, w):
    """The generalized super-twisting law (reaching.generalized_super_twisting): phi1 = |s|^1/2 sign s + beta s,
    phi2 = 1/2 sign s + 3/2 beta |s|^1/2 sign s + beta^2 s, s' = -k1 phi1 + v, v' = -k2 phi2.

    Parameters
    ----------
    k1, k2, beta : float
        The law's slots.
    a : float
        Amplitude of s.
    w : float or array
        Frequencies (rad/s).

    Returns
    -------
    complex or array
        N(a, w) = k1 (N_1/2 + beta) - j k2 (N_0 / 2 + 3/2 beta N_1/2 + beta^2) / w (eq. P, term by term).
    """
    lead = k1 * (power_df(0.5, a) + beta)
    return lead - 1j * k2 * (0.5 * power_df(0.0, a) + 1.5 * beta * power_df(0.5, a) + beta**2) / w


def eerl_df(k: float, delta0: float, alpha: float, p: float, e_floor: float, c: float, a: float, w):
    """EERL s' = -k / M(s, e) sign s, M = delta0 + (1 + 1/max(|e|, e_floor) - delta0) e^(-alpha |s|^p)
    (reaching.enhanced_exponential; eq. EERL), a two-input law.

    On s = e' + c e the error of s = a sin th is e = a / |jw + c| sin(th - psi), psi = atan(w / c); N =
    -(b1 + j a1) / a (eq. F2; b1, a1 the first sine and cosine Fourier coefficients of u) by composite
    Gauss-Legendre between the zeros of s and e (0, psi, pi, psi + pi), vectorised over the frequencies.

    Parameters
    ----------
    k, delta0, alpha, p, e_floor : float
        The law's slots.
    c : float
        The surface's slope.
    a : float
        Amplitude of s.
    w : float or array
        Frequencies (rad/s).

    Returns
    -------
    array
        N(a, w), one per frequency.
    """
    w = np.atleast_1d(np.asarray(w, dtype=float))
    psi = np.arctan2(w, c)[:, None]
    amp_e = (a / np.hypot(w, c))[:, None]
    zero = 0.0 * psi
    breaks = np.stack([zero, psi, math.pi + zero, psi + math.pi, 2 * math.pi + zero], axis=-1)
    pieces = 4
    frac = (np.arange(pieces)[:, None] + _GL_T[None, :]).ravel() / pieces  # nodes of one segment, in [0, 1]
    weight = np.tile(_GL_W, pieces) / pieces
    lo, hi = breaks[..., :-1], breaks[..., 1:]  # (nw, 1, 4)
    th = (lo + (hi - lo) * frac[None, :, None]).reshape(len(w), -1)
    dth = np.broadcast_to((hi - lo) * weight[None, :, None], (len(w), frac.size, 4)).reshape(len(w), -1)
    s, e = a * np.sin(th), amp_e * np.sin(th - psi)
    m = delta0 + (1.0 + 1.0 / np.maximum(np.abs(e), e_floor) - delta0) * np.exp(-alpha * np.abs(s) ** p)
    u = -k / m * np.sign(s) * dth
    b1, a1 = np.sum(u * np.sin(th), axis=1) / math.pi, np.sum(u * np.cos(th), axis=1) / math.pi
    return -(b1 + 1j * a1) / a


LAWS_WITH_DF = ("exp_super_twisting", "capped_super_twisting", "gsta", "ifpprl", "eerl", "pi", "pd")
"""The reaching laws (names of reaching.LAWS) ``describing_function`` knows."""
INTEGRAL = ("exp_super_twisting", "capped_super_twisting", "gsta", "pi")
"""The laws with an integral term: one more integrator in the loop."""


def describing_function(law: str, params, a: float, w, c: float = 0.0):
    """N(a, w) of a reaching law, u = -N s (eq. HB): closed forms or series where they exist (eqs. STA,
    EXP, P), numerical first harmonics otherwise (CAP, EERL).

    Parameters
    ----------
    law : str
        A name of ``LAWS_WITH_DF``.
    params : sequence of float
        Its gain slots from G_R0, in the order of its registry record.
    a : float
        Amplitude of s, > 0.
    w : float or array
        Frequencies (rad/s), > 0.
    c : float
        The surface's slope at 0, for the laws that read the raw error e (eerl, pd).

    Returns
    -------
    complex array
        N(a, w), of the shape of ``w``.
    """
    a, w = float(a), np.asarray(w, dtype=float)
    p = tuple(float(x) for x in params) + (0.0,) * 6
    if law == "exp_super_twisting":
        return exp_sta_df(p[0], p[1], p[2], p[3], a, w)
    if law == "capped_super_twisting":
        return capped_sta_df(p[0], p[1], p[2], p[3], p[4], a, w)
    if law == "gsta":
        return gsta_df(p[0], p[1], p[2], a, w)
    if law == "ifpprl":
        return (p[0] * power_df(p[3], a) + p[1] * power_df(p[4], a) + p[2]) + 0j * w
    if law == "eerl":
        return eerl_df(p[0], p[1], p[2], p[3], p[4], c, a, w.ravel()).reshape(w.shape)
    if law == "pi":
        return params[0] - 1j * params[1] / w
    if law == "pd":
        return params[0] / (1j * w + c)
    raise ValueError(f"reaching law {law!r} has no describing function; known: {', '.join(LAWS_WITH_DF)}")


def saturation_df(knees, amplitude):
    """Describing function of the rotors' limits on a channel's command, sum_i w_i clip(x, -d_i, d_i).

    Each clip's is 1 below its knee d and (2 / pi) (asin(d / A) + (d / A) sqrt(1 - (d / A)^2)) above it.

    Parameters
    ----------
    knees : sequence of (float, float)
        The pairs (w_i, d_i); the weights sum to 1 (the map's slope at 0).
    amplitude : array
        Amplitudes A of the command.

    Returns
    -------
    array
        N_r(A), in (0, 1].
    """
    amp = np.asarray(amplitude, dtype=float)
    out = np.zeros_like(amp)
    for weight, d in knees:
        x = np.clip(d / np.maximum(amp, 1e-300), 0.0, 1.0)
        out += weight * (2.0 / math.pi) * (np.arcsin(x) + x * np.sqrt(1.0 - x * x))
    return out


@dataclass(frozen=True)
class Channel:
    """A channel as its reaching law sees it (eq. L).

    ``law`` and ``params`` (a name of ``LAWS_WITH_DF`` and its slots), the surface's slope ``c`` at 0, the
    rotor lag ``tau`` (s), the loop's ``delay`` (s: the measurement delay plus half a control period), the
    observer's gain ``observer`` (1/s; 0: none), the rotors' limits ``knees`` (``saturation_df``; in the
    law's units of acceleration, () for none), and for the attitude error's amplitude: ``r`` (lam per
    unit of e at 0), ``funnel`` (rho, delta+, delta-) of a funnel loop (None for the raw error) and the
    monitored band ``rho_inf``.
    """

    law: str
    params: tuple
    c: float
    tau: float
    delay: float
    observer: float = 0.0
    knees: tuple = ()
    r: float = 1.0
    funnel: tuple | None = None
    rho_inf: float = math.inf

    def loop(self, a: float, w):
        """L(a, jw) of eq. L at the s amplitude a and the frequencies w (rad/s; an array)."""
        w = np.asarray(w, dtype=float)
        p = 1j * w
        n = describing_function(self.law, self.params, a, w, self.c)
        g = np.exp(-p * self.delay) / (self.tau * p + 1.0)
        h = self.observer / (p + self.observer)
        lead = self.c * p + n * (p + self.c)
        n_r = np.ones_like(w)
        if self.knees:  # the command's amplitude depends on N_r through the observer: a fixed point
            command = np.abs(lead) * a / np.abs(p + self.c)
            for _ in range(16):
                n_r = 0.5 * (n_r + saturation_df(self.knees, command / np.abs(1.0 + h * (g - 1.0) * n_r)))
        return g * n_r / (1.0 + h * (g - 1.0) * n_r) * lead / p**2

    def error_amplitude(self, a: float, w: float) -> float:
        """The error's amplitude of an s amplitude a at w: lam = s / (jw + c), e = lam / r, or through the
        funnel's inverse transform e = rho alpha(lam) for a funnel loop."""
        lam = a / math.hypot(w, self.c)
        if self.funnel is None:
            return lam / self.r
        rho, dplus, dminus = self.funnel
        x = min(lam, 30.0)
        return rho * abs((dminus * math.exp(x) - dplus * math.exp(-x)) / (math.exp(x) + math.exp(-x)))


W_GRID = np.logspace(-1, 4.5, 440)
"""Frequencies (rad/s) the phase crossings are looked for on."""
A_GRID = np.logspace(-7, 4, 89)
"""Amplitudes of s the harmonic balance is scanned over."""


def loop_type(ch: Channel) -> int:
    """The number of integrators of L at low frequency (eq. L): 1 / p^2 with a surface slope c > 0 (1 / p
    with c = 0), one more for a law with an integral term."""
    return (2 if ch.c > 0.0 else 1) + (ch.law in INTEGRAL)


def _grid(ch: Channel):
    """The frequency grid of a channel: every 4th point for EERL, whose N is a quadrature per frequency."""
    return W_GRID[::4] if ch.law == "eerl" else W_GRID


def crossings(ch: Channel, a: float) -> list:
    """The crossings of -180 degrees by L(a, jw): (frequency, |L|, +1 rising or -1 falling) each, the
    frequency by linear interpolation of the unwrapped phase in log w. A loop of two integrators starts at
    -180 degrees: one that starts below (its lag outweighs its lead at low frequency) has crossed it at
    w -> 0+, falling, with |L| -> inf (the contour's small arc at 0), listed as (0, inf, -1)."""
    w = _grid(ch)
    loop = ch.loop(a, w)
    ph = np.unwrap(np.angle(loop))
    kind = loop_type(ch)
    start = -0.5 * math.pi * kind  # the low-frequency end's phase
    ph = ph - 2.0 * math.pi * np.round((ph[0] - start) / (2.0 * math.pi)) + math.pi
    out = [(0.0, math.inf, -1)] if kind == 2 and ph[0] < 0.0 else []
    for i in np.flatnonzero(np.sign(ph[:-1]) * np.sign(ph[1:]) < 0):
        f = ph[i] / (ph[i] - ph[i + 1])
        wx = float(np.exp((1 - f) * np.log(w[i]) + f * np.log(w[i + 1])))
        out.append((wx, float(abs(ch.loop(a, np.array([wx]))[0])), 1 if ph[i + 1] > ph[i] else -1))
    return out


def quasi_stable(ch: Channel, a: float) -> bool:
    """Nyquist's criterion for the loop frozen at the s amplitude a (eq. L, open-loop poles at 0 only): the
    signed count of the crossings of -180 degrees with |L| > 1 (rising +1, falling -1; ``crossings``) is 1
    for a loop of three integrators (its contour's small arc at 0 crosses twice more, falling), else 0. An
    oscillation of amplitude a shrinks where this is True and grows where it is False."""
    count = sum(d for _, mag, d in crossings(ch, a) if mag > 1.0)
    return count == (1 if loop_type(ch) == 3 else 0)


@dataclass(frozen=True)
class LimitCycle:
    """A solution of the harmonic balance (eq. HB): s amplitude ``a``, frequency ``w`` (rad/s), whether it
    ``attracting``, and the error's amplitude ``e``."""

    a: float
    w: float
    attracting: bool
    e: float


def balance_root(ch: Channel, a: float, w: float) -> tuple:
    """The root of 1 + L(a, jw) = 0 (eq. HB) nearest (a, w), by Powell's hybrid method in (ln a, ln w);
    ``(a, w)`` unchanged when it does not converge (a law with a kink at the cycle's amplitude)."""

    def residual(x):
        x = np.clip(x, -30.0, 30.0)  # the search may step far: keep exp() finite
        z = 1.0 + ch.loop(math.exp(x[0]), np.array([math.exp(x[1])]))[0]
        return [z.real, z.imag]

    sol = root(residual, [math.log(a), math.log(w)], method="hybr")
    if sol.success and abs(sol.x[0] - math.log(a)) < 1.0 and abs(sol.x[1] - math.log(w)) < 1.0:
        return math.exp(sol.x[0]), math.exp(sol.x[1])
    return a, w


def _refine(ch: Channel, lo: float, hi: float, steps: int = 10) -> float:
    """The amplitude in [lo, hi] where ``quasi_stable`` changes (bisection in log a)."""
    below = quasi_stable(ch, lo)
    for _ in range(steps):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if quasi_stable(ch, mid) == below else (lo, mid)
    return math.sqrt(lo * hi)


def limit_cycles(ch: Channel, amplitudes=A_GRID) -> list:
    """Every limit cycle of the channel (eq. HB) over ``amplitudes``, lowest first: where the frozen loop
    changes from growing to shrinking (attracting) or back (repelling), refined by bisection, its frequency
    that of the crossing of -180 degrees with |L| nearest 1 (or where |L| is nearest 1 when the phase
    balance holds at every frequency), then polished by ``balance_root``."""
    stable = np.array([quasi_stable(ch, float(a)) for a in amplitudes])
    out = []
    for i in np.flatnonzero(stable[:-1] != stable[1:]):
        a = _refine(ch, float(amplitudes[i]), float(amplitudes[i + 1]))
        found = [x for x in crossings(ch, a) if x[0] > 0.0]
        if found:
            w = min(found, key=lambda x: abs(math.log(x[1])))[0]
        else:  # the phase balance holds at every frequency (no delay, c = 0): the gain's balance picks w
            grid = _grid(ch)
            w = float(grid[np.argmin(np.abs(np.log(np.abs(ch.loop(a, grid)))))])
        a, w = balance_root(ch, a, w)
        out.append(LimitCycle(a, w, bool(stable[i + 1]), ch.error_amplitude(a, w)))
    return out


@dataclass(frozen=True)
class Prediction:
    """What the harmonic balance predicts from a small start: ``stable`` (the oscillation stays bounded),
    the ``cycle`` it settles on (None: it converges to rest, or it diverges) and every cycle found."""

    stable: bool
    cycle: LimitCycle | None
    cycles: tuple

    def keeps(self, band: float) -> bool:
        """Whether the loop stays bounded with its error's oscillation inside ``band``."""
        return self.stable and (self.cycle is None or self.cycle.e < band)


def predict(ch: Channel, start: float | None = None) -> Prediction:
    """The prediction from an oscillation of s amplitude ``start`` (None: the smallest of A_GRID). Where the
    frozen loop is unstable at ``start`` the oscillation grows to the lowest attracting cycle above it, and
    diverges without one; where it is stable it shrinks to the highest attracting cycle below it, or to
    rest (a loop stable at every small amplitude: a linear law within the rotors' limits).

    Parameters
    ----------
    ch : Channel
        The channel.
    start : float, optional
        The amplitude of s the oscillation starts from.

    Returns
    -------
    Prediction
        Bounded or not, the cycle reached and every cycle found.
    """
    a0 = float(A_GRID[0]) if start is None else max(float(start), float(A_GRID[0]))
    cycles = tuple(limit_cycles(ch))
    attracting = [c for c in cycles if c.attracting]
    if quasi_stable(ch, a0):
        below = [c for c in attracting if c.a < a0]
        return Prediction(True, below[-1] if below else None, cycles)
    above = [c for c in attracting if c.a >= a0]
    return Prediction(bool(above), above[0] if above else None, cycles)


def critical(ch: Channel, field: str, lo: float, hi: float, start: float | None = None, steps: int = 9) -> float:
    """The smallest rotor lag (``field`` "tau") or loop delay ("delay") in [lo, hi] (s) at which the channel
    diverges or its predicted oscillation leaves the band rho_inf (``Prediction.keeps``), by bisection.

    Parameters
    ----------
    ch : Channel
        The channel; its own lag or delay is replaced.
    field : str
        "tau" or "delay".
    lo, hi : float
        The range searched (s); a loop delay is never below the hold's half period.
    start : float, optional
        The amplitude of s the oscillation starts from (``predict``).
    steps : int
        Bisection steps.

    Returns
    -------
    float
        The critical value (s): nan when the channel fails already at ``lo``, inf when not at ``hi``.
    """
    if field not in ("tau", "delay"):
        raise ValueError(f"field must be 'tau' or 'delay', got {field!r}")

    def keeps(x):
        return predict(replace(ch, **{field: x}), start).keeps(ch.rho_inf)

    if not keeps(lo):
        return math.nan
    if keeps(hi):
        return math.inf
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if keeps(mid) else (lo, mid)
    return hi
