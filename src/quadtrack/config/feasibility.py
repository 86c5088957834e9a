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
"""

import math

import numpy as np

from .. import layout as L
from ..control import cascade
from ..control.units import CASCADE
from ..disturbances import DISTURBANCES
from ..simulation.entry import reference_at
from ..simulation.run import RunSpec

REFERENCE_STEP = 0.01
"""Sampling step (s) of the reference's acceleration over the run."""


def tilt_bound(spec: RunSpec) -> float:
    """The commanded tilt's bound of the run's controller: the cascade's ``tilt_max`` (the run's controller is
    the cascade for every configuration), else no bound below a right angle."""
    if spec.structure.controller != CASCADE:
        return math.pi / 2
    return float(spec.params[cascade.CP_CTRL + L.C_TILT_MAX])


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
