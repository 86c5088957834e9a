"""Virtual inputs to desired attitude and total thrust, and back (controller-math section 2)."""

import math

from ..core.jit import jit
from .dynamics import rotation_terms


@jit
def extract(ux, uy, uz, psi_d, uz_min, tan_tilt_max):
    """Desired roll, pitch and total thrust U1 from the outer loop's virtual inputs.

    theta_d = atan((ux cpsi_d + uy spsi_d) / uz), phi_d = atan(cos theta_d (ux spsi_d - uy cpsi_d) / uz),
    U1 = uz / (cos theta_d cos phi_d). The inverse is exact when u_z > 0 and the tilt of the
    commanded thrust, atan(|(ux, uy)| / uz) = acos(cos phi_d cos theta_d), is at most ``tilt_max``.
    A command with u_z below ``uz_min`` is raised to it; a steeper command has its horizontal part
    scaled down to the tilt bound, which keeps its direction (the lateral acceleration the position
    loop asked for points the same way) and its vertical part. Both are reported through the returned
    flag. ``tan_tilt_max`` is tan(tilt_max), a constant of the controller computed once. Returns
    ``(phi_d, theta_d, U1, limited)``.
    """
    limited = False
    if not uz >= uz_min:  # also catches NaN
        uz = uz_min
        limited = True
    horizontal = math.hypot(ux, uy)
    reach = uz * tan_tilt_max  # the largest horizontal part within the tilt bound
    if horizontal > reach:
        if math.isinf(horizontal):  # the direction of the infinite components, or inf * 0 gives NaN
            ux = math.copysign(1.0, ux) if math.isinf(ux) else 0.0
            uy = math.copysign(1.0, uy) if math.isinf(uy) else 0.0
            horizontal = math.hypot(ux, uy)
        ux, uy = ux * (reach / horizontal), uy * (reach / horizontal)
        limited = True
    cpsi, spsi = math.cos(psi_d), math.sin(psi_d)
    tan_theta = (ux * cpsi + uy * spsi) / uz
    theta_d = math.atan(tan_theta)
    cos_theta = 1.0 / math.sqrt(1.0 + tan_theta * tan_theta)  # cos(atan y) without a cosine
    tan_phi = cos_theta * (ux * spsi - uy * cpsi) / uz
    phi_d = math.atan(tan_phi)
    cos_phi = 1.0 / math.sqrt(1.0 + tan_phi * tan_phi)
    return phi_d, theta_d, uz / (cos_theta * cos_phi), limited


@jit
def virtual_inputs(u1, phi, theta, psi):
    """Forward map: the virtual inputs ``(ux, uy, uz)`` that thrust U1 produces at an attitude."""
    rx, ry, rz = rotation_terms(phi, theta, psi)
    return u1 * rx, u1 * ry, u1 * rz
