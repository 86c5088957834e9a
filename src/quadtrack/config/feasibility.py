"""Whether the prescribed funnel can be kept on the rotors of a configuration: a necessary condition,
stated at configuration time (docs/controller-math.md section 9; Hopfe, Ilchmann and Ryan, IEEE TAC
55(2), 2010, state such feasibility conditions for funnel control under saturation).

The position loop must give, along each axis, the reference's acceleration, the channel's disturbance
and the acceleration the funnel demands of the start. An error e(0) brought down as fast as a funnel of
rate kappa closes, e0 exp(-kappa t), needs kappa^2 |e0| at the start. With those per axis, a_x, a_y and
a_z (upwards), the collective thrust and tilt needed are

    T = m sqrt(a_x^2 + a_y^2 + (g + a_z)^2),   tilt = atan(hypot(a_x, a_y) / (g + a_z)),

and the plant's rotors give at most 4 rotor_max (and at least 4 rotor_min, against a descent that asks
for less than m (g - a_down)). When a need exceeds what the rotors or the tilt bound allow, the funnel
cannot be kept from this start in every case: the options that widen and re-open it
(``funnel_options``) are then what keeps the run going, and success (the band once the funnel has
closed) is still possible. The condition ignores the attitude loop and the cross-coupling: it is
necessary, not sufficient.

``oscillation_feasibility`` states a second necessary condition: the funnel's steady band rho_inf of each
channel must hold the oscillation the loop is predicted to keep plus three standard deviations of the
measurement noise on that error (docs/lag-aware.md, "Feasibility under lag and noise").
"""

import math

import numpy as np

from ..control import cascade
from ..control.cascade_slots import C_TILT_MAX, G_C1, G_C2, G_C3, G_DMINUS, G_DPLUS, G_R0
from ..control.funnel import TR_FUNNEL, inverse_transform
from ..control.modules import CASCADE
from ..control.reaching import RL_CAPPED_STA, RL_EXP_STA, RL_GSTA
from ..core import layout as L
from ..scenario.disturbances import DISTURBANCES
from ..simulation.entry import reference_at
from ..simulation.run import RunSpec

REFERENCE_STEP = 0.01
"""Sampling step (s) of the reference's acceleration over the run."""


def tilt_bound(spec: RunSpec) -> float:
    """The commanded tilt's bound of the run's controller: the cascade's ``tilt_max`` (the run's controller is
    the cascade for every configuration), else no bound below a right angle."""
    if spec.structure.controller != CASCADE:
        return math.pi / 2
    return float(spec.params[cascade.CP_CTRL + C_TILT_MAX])


def reference_acceleration(spec: RunSpec, duration: float) -> np.ndarray:
    """The largest |x_d''|, |y_d''|, |z_d''| (m/s^2) of the reference over [0, duration], sampled every
    ``REFERENCE_STEP``."""
    r = np.zeros((4, 3))
    peak = np.zeros(3)
    for t in np.arange(0.0, duration + REFERENCE_STEP / 2, REFERENCE_STEP):
        reference_at(spec.structure.reference, float(t), spec.ref, r)
        peak = np.maximum(peak, np.abs(r[:3, 2]))
    return peak


def funnel_feasibility(spec: RunSpec, duration: float, start_offset=(0.0, 0.0, 0.0), mass_scale: float = 1.0) -> str:
    """A one-line warning when the prescribed funnel cannot be kept on the plant's rotors from the
    start of ``spec`` (each position error made larger by ``start_offset``, the mass scaled by
    ``mass_scale``: a study's worst case), else "" (module docstring)."""
    r = np.zeros((4, 3))
    reference_at(spec.structure.reference, 0.0, spec.ref, r)
    e0 = np.abs(spec.x0[:3] - r[:3, 0]) + np.abs(np.asarray(start_offset, dtype=float))
    kappa = spec.funnel[:3, L.FN_KAPPA]
    peak = DISTURBANCES.by_code(spec.structure.disturbance).peak
    assert peak is not None, "every disturbance record gives its peak"
    dist = np.array([peak(row) for row in spec.dist[:3]])
    a = reference_acceleration(spec, duration) + kappa**2 * e0 + dist
    m, g = spec.plant[L.P_MASS] * mass_scale, spec.plant[L.P_GRAV]
    need = m * math.sqrt(a[0] ** 2 + a[1] ** 2 + (g + a[2]) ** 2)
    tilt = math.atan2(math.hypot(a[0], a[1]), g + a[2])
    tilt_max = tilt_bound(spec)
    most, least = 4.0 * spec.plant[L.P_FMAX], 4.0 * spec.plant[L.P_FMIN]
    short = []
    if need > most:
        short.append(f"{need:.1f} N of collective thrust, the rotors give {most:.1f} N")
    if least > m * (g - a[2]):
        short.append(f"{max(m * (g - a[2]), 0.0):.1f} N to descend, the rotors give no less than {least:.1f} N")
    if tilt > tilt_max:
        short.append(f"a tilt of {tilt:.2f} rad, tilt_max is {tilt_max:.2f} rad")
    if not short:
        return ""
    return (
        "warning: the prescribed funnel cannot be kept from this start in every case: it needs "
        + "; ".join(short)
        + f" (per axis x, y, z: {a[0]:.2f}, {a[1]:.2f}, {a[2]:.2f} m/s^2 = reference + kappa^2 |e(0)| + disturbance)"
    )


DF_C1 = 1.1128
"""First-harmonic coefficient of |s|^1/2 sign s: N(a) = DF_C1 / sqrt(a) (Boiko & Fridman, IEEE TAC 2005)."""


def _sta_gains(law: int, g: np.ndarray):
    """Small-signal gains (k1, k2) of a super-twisting law in Levant's form s' = -k1 |s|^1/2 sign s + v,
    v' = -k2 sign s (its gains at s -> 0), or None for a law that is not a super-twisting one."""
    p = g[G_R0 : G_R0 + 3]
    if law in (RL_EXP_STA, RL_CAPPED_STA):
        return p[1] * p[0], p[2] * p[0] ** 2
    if law == RL_GSTA:
        return p[0], 0.5 * p[1]
    return None


def sta_limit_cycle(k1: float, k2: float, tau: float, delay: float):
    """Amplitude a of s and frequency w (rad/s) of the limit cycle of Levant's super-twisting law on
    s' = u acting through a first-order lag tau (s) and a pure delay (s): the first-harmonic balance
    W(jw) N(a, w) = -1, W = e^(-jw delay) / (jw (tau jw + 1)), N = DF_C1 k1 / sqrt(a) - j 4 k2 / (pi a w).
    With phi(w) = atan(1 / (w tau)) - w delay the phase lag N must have, it is the lowest root of
    4 k2 sqrt(1 + w^2 tau^2) cos^2 phi = pi DF_C1^2 k1^2 sin phi, with sqrt(a) = DF_C1 k1 /
    (w sqrt(1 + w^2 tau^2) cos phi); for delay = 0 the closed form a = 1.309 tau^2 k2^2 / k1^2,
    w = 0.986 k1 / (tau sqrt(k2)). (0, inf) without lag and delay (no cycle)."""
    if tau <= 0.0 and delay <= 0.0:
        return 0.0, math.inf

    def phase(w):
        return math.atan2(1.0, w * tau) - w * delay

    def balance(w):
        ph = phase(w)
        lead = 4.0 * k2 * math.sqrt(1.0 + (w * tau) ** 2) * math.cos(ph) ** 2
        return lead - math.pi * DF_C1**2 * k1**2 * math.sin(ph)

    lo, hi = 1e-3, 1e-3
    while phase(hi) > 0.0 and balance(hi) < 0.0:
        lo, hi = hi, 2.0 * hi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if phase(mid) > 0.0 and balance(mid) < 0.0 else (lo, mid)
    w = 0.5 * (lo + hi)
    root_a = DF_C1 * k1 / (w * math.sqrt(1.0 + (w * tau) ** 2) * math.cos(phase(w)))
    return root_a**2, w


def predicted_oscillation(spec: RunSpec, dt: float) -> np.ndarray:
    """The amplitude of each attitude channel's error (rad; 3) in the limit cycle ``sta_limit_cycle``
    predicts for the inner loop's super-twisting law under the plant's rotor lag tau_m and its delay (the
    measurement delay plus half a control period of the zero-order hold). s to e through the surface's
    slope K0 at 0, (1 + c1 ln c2) c3: |e| = a / sqrt(w^2 + K0^2) on the raw error; under the funnel
    transform that is the amplitude of lambda, and |e| = rho_inf alpha(lambda). 0 for the other laws (no
    prediction) and without lag and delay."""
    out = np.zeros(3)
    if spec.structure.controller != CASCADE:
        return out
    gains = cascade.gain_rows(spec.params)
    tau, delay = spec.plant[L.P_TAU_M], (spec.plant[L.P_DELAY] + 0.5) * dt
    for j in range(3):
        g = gains[3 + j]
        k = _sta_gains(int(spec.params[cascade.CP_INNER_LAW]), g)
        if k is None:
            continue
        a, w = sta_limit_cycle(k[0], k[1], tau, delay)
        slope = (1.0 + g[G_C1] * math.log(g[G_C2])) * g[G_C3]
        amp = a / math.hypot(w, slope) if a > 0.0 else 0.0
        if spec.params[cascade.CP_INNER_TRANSFORM] == TR_FUNNEL:
            amp = spec.funnel[3 + j, L.FN_RHOINF] * inverse_transform(amp, g[G_DPLUS], g[G_DMINUS])
        out[j] = amp
    return out


def oscillation_feasibility(spec: RunSpec, dt: float) -> str:
    """A one-line warning when a channel's steady band rho_inf (of the prescribed funnel) is below its
    predicted oscillation (``predicted_oscillation``; 0 on x, y, z, whose lag is the attitude loop's)
    plus three standard deviations of the noise measured on its error, else "" (module docstring)."""
    osc = np.concatenate([np.zeros(3), predicted_oscillation(spec, dt)])
    sigma = spec.noise[:6]
    short = [
        f"{L.CHANNELS[c]}: rho_inf {spec.funnel[c, L.FN_RHOINF]:.4g} < {osc[c]:.3g} + 3 x {sigma[c]:.3g}"
        for c in range(6)
        if spec.funnel[c, L.FN_RHOINF] < osc[c] + 3.0 * sigma[c]
    ]
    if not short:
        return ""
    return (
        "warning: the funnel's steady band is narrower than the predicted oscillation plus three noise "
        "standard deviations (" + "; ".join(short) + "): the run cannot stay in its band in every case"
    )
