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
from ..control.cascade_slots import (
    C_INTERFACE,
    C_TILT_MAX,
    G_C1,
    G_C2,
    G_C3,
    G_DMINUS,
    G_DPLUS,
    G_LOBS,
    G_R0,
    G_RHO0,
    G_RHOINF,
    G_START,
)
from ..control.describing import LAWS_WITH_DF, Channel, predict
from ..control.firmware import IF_ROTORS
from ..control.funnel import TR_FUNNEL
from ..control.modules import CASCADE
from ..control.reaching import LAWS
from ..core import layout as L
from ..model.allocation import thrusts_from_inputs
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


def _rotor_knees(spec: RunSpec, index: int, scale: float) -> tuple:
    """The rotors' limits on channel ``index``'s command (``describing.saturation_df``), in the law's units
    of acceleration (``scale`` per N m): about hover, half the channel's rotors thrust less and half more
    (``allocation.thrusts_from_inputs``), and the realised input follows the command with slope 1 until
    the first half reaches its bound, then with slope 1/2 until the second does."""
    p = spec.plant
    lo, hi = p[L.P_FMIN], p[L.P_FMAX]
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return ()
    u, f = np.zeros(4), np.zeros(4)
    u[index - 2] = 1.0
    thrusts_from_inputs(u, p[L.P_ARM], p[L.P_KYAW], f)
    beta = float(np.max(np.abs(f)))  # N of rotor thrust per N m of the channel's input
    hover = 0.25 * p[L.P_MASS] * p[L.P_GRAV]
    return ((0.5, scale * (hover - lo) / beta), (0.5, scale * (hi - hover) / beta))


def channel(spec: RunSpec, dt: float, index: int) -> Channel:
    """The attitude channel ``index`` (3 phi, 4 theta, 5 psi) of a run as its reaching law sees it
    (``describing.Channel``): its law and gain slots, the surface's slope at 0 (1 + c1 ln c2) c3, the
    plant's rotor lag, the measurement delay plus half a control period, the observer's gain, the rotors'
    limits and, under the funnel transform, its steady funnel. A ValueError names what cannot be analysed."""
    if spec.structure.controller != CASCADE:
        raise ValueError("the run's controller is not the cascade: it has no reaching law to analyse")
    law = LAWS.names[int(spec.params[cascade.CP_INNER_LAW])]
    if law not in LAWS_WITH_DF:
        raise ValueError(f"reaching law {law!r} has no describing function; known: {', '.join(LAWS_WITH_DF)}")
    g = cascade.gain_rows(spec.params)[index]
    c = (1.0 + g[G_C1] * math.log(g[G_C2])) * g[G_C3]
    gain = 1.0 / spec.model[L.P_IX + index - 3]  # the belief's input gain, by which the law's u is divided
    funnel, r = None, 1.0
    if spec.params[cascade.CP_INNER_TRANSFORM] == TR_FUNNEL:
        funnel = (float(g[G_RHOINF]), float(g[G_DPLUS]), float(g[G_DMINUS]))
        r = 2.0 / ((g[G_DPLUS] + g[G_DMINUS]) * g[G_RHOINF])
    return Channel(
        law,
        tuple(float(v) for v in g[G_R0 : G_R0 + 6]),
        float(c),
        float(spec.plant[L.P_TAU_M]),
        (float(spec.plant[L.P_DELAY]) + 0.5) * dt,
        float(g[G_LOBS]),
        _rotor_knees(spec, index, r * gain),
        float(r),
        funnel,
        float(spec.funnel[index, L.FN_RHOINF]),
    )


def start_amplitude(spec: RunSpec, index: int) -> float:
    """The amplitude of s that channel ``index`` (3, 4, 5) starts from: its surface's slope at 0 times the
    first error (the start's angle against the reference's yaw, roll and pitch commanded level), through the
    funnel's transform under the funnel, lam = atanh(alpha / delta) with alpha / delta = |e(0)| / (delta
    rho(0)), at most the opened funnel's share ``G_START``."""
    g = cascade.gain_rows(spec.params)[index]
    r = np.zeros((4, 3))
    reference_at(spec.structure.reference, 0.0, spec.ref, r)
    e0 = abs(spec.x0[L.MS_EULER + index - 3] - (r[3, 0] if index == 5 else 0.0))
    c = (1.0 + g[G_C1] * math.log(g[G_C2])) * g[G_C3]
    if spec.params[cascade.CP_INNER_TRANSFORM] != TR_FUNNEL:
        return float(c * e0)
    delta = 0.5 * (g[G_DPLUS] + g[G_DMINUS])
    share = e0 / (delta * g[G_RHO0])  # an opened funnel holds e(0) at the share G_START
    if g[G_START] > 0.0:
        share = min(share, g[G_START])
    return float(c * math.atanh(min(share, 0.95)))


def predicted_oscillation(spec: RunSpec, dt: float) -> np.ndarray:
    """The amplitude of each attitude channel's error (rad; 3) in the limit cycle the harmonic balance
    predicts for the inner loop (``describing.predict`` of ``channel`` from ``start_amplitude``): 0 when it
    converges to rest, when the controller is not the cascade, or when the vehicle's firmware flies the
    attitude (``[controller] interface``: the inner law is not in the loop); inf when it is predicted to diverge."""
    out = np.zeros(3)
    if spec.structure.controller != CASCADE or LAWS.names[int(spec.params[cascade.CP_INNER_LAW])] not in LAWS_WITH_DF:
        return out
    if spec.params[cascade.CP_CTRL + C_INTERFACE] != IF_ROTORS:  # the firmware's loops fly the attitude
        return out
    for j in range(3):
        pred = predict(channel(spec, dt, 3 + j), start_amplitude(spec, 3 + j))
        out[j] = math.inf if not pred.stable else pred.cycle.e if pred.cycle is not None else 0.0
    return out


def oscillation_feasibility(spec: RunSpec, dt: float) -> str:
    """A one-line warning when a channel's steady band rho_inf (of the prescribed funnel) is below its
    predicted oscillation (``predicted_oscillation``; 0 on x, y, z, whose lag is the attitude loop's; inf
    for a loop predicted to diverge) plus three standard deviations of the noise measured on its error,
    else "" (module docstring)."""
    osc = np.concatenate([np.zeros(3), predicted_oscillation(spec, dt)])
    sigma = spec.noise[:6]
    short = [
        f"{L.CHANNELS[c]}: rho_inf {spec.funnel[c, L.FN_RHOINF]:.4g} < "
        + (f"{osc[c]:.3g} + 3 x {sigma[c]:.3g}" if math.isfinite(osc[c]) else "a loop predicted to diverge")
        for c in range(6)
        if spec.funnel[c, L.FN_RHOINF] < osc[c] + 3.0 * sigma[c]
    ]
    if not short:
        return ""
    return (
        "warning: the funnel's steady band is narrower than the predicted oscillation plus three noise "
        "standard deviations (" + "; ".join(short) + "): the run cannot stay in its band in every case"
    )
