"""The paper's Newton-Euler model of the quadrotor (paper equations of motion; controller-math section 1).

The paper writes the rotational equations with the Euler-angle rates in place of the body rates; that
is the paper's model, kept as the default plant.
"""

import math

from ..core.jit import jit
from ..core.layout import DPHI, DPSI, DTHETA, P_GRAV, P_IX, P_IY, P_IZ, P_MASS, PHI, PSI, THETA, VX, VY, VZ


@jit
def attitude_trig(phi, theta, psi):
    """``(cos phi, sin phi, cos theta, sin theta, cos psi, sin psi)``, what the dynamics need of the attitude."""
    return math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)


@jit
def thrust_direction(trig):
    """``rotation_terms`` from the attitude's ``attitude_trig``."""
    cphi, sphi, cth, sth, cpsi, spsi = trig
    return (
        cphi * sth * cpsi + sphi * spsi,
        cphi * sth * spsi - sphi * cpsi,
        cphi * cth,
    )


@jit
def rotation_terms(phi, theta, psi):
    """Direction of the thrust in the inertial frame, the factors of U1 in the translational equations.

    Returns ``(cphi sth cpsi + sphi spsi, cphi sth spsi - sphi cpsi, cphi cth)``.
    """
    return thrust_direction(attitude_trig(phi, theta, psi))


@jit
def drift(x, body, out):
    """Drift terms f(x) of the six channels (controller-math section 1 table), written into ``out``.

    ``body`` is the ``rigid_body`` of a physical-parameter row (truth for the plant, belief for a
    controller).
    """
    grav, a_phi, a_theta, a_psi = body[1], body[5], body[6], body[7]
    out[0] = 0.0
    out[1] = 0.0
    out[2] = -grav
    out[3] = a_phi * x[DTHETA] * x[DPSI]
    out[4] = a_theta * x[DPHI] * x[DPSI]
    out[5] = a_psi * x[DPHI] * x[DTHETA]


@jit
def rigid_body(p):
    """The constants of the equations of motion for the parameter row p, computed once per run so that
    a step divides by nothing: ``(1/m, g, 1/ix, 1/iy, 1/iz, (iy - iz)/ix, (iz - ix)/iy, (ix - iy)/iz)``."""
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    return (1.0 / p[P_MASS], p[P_GRAV], 1.0 / ix, 1.0 / iy, 1.0 / iz, (iy - iz) / ix, (iz - ix) / iy, (ix - iy) / iz)


@jit
def derivative(x, u, d, p, xdot):
    """Time derivative of the 12-state paper model for inputs ``u = (U1..U4)`` and disturbance ``d``.

    ``d`` holds the six additive channel disturbances d_x .. d_psi (accelerations, as in the paper).
    """
    derivative_at(x, attitude_trig(x[PHI], x[THETA], x[PSI]), u, d, rigid_body(p), xdot)


@jit
def derivative_at(x, trig, u, d, body, xdot):
    """``derivative`` with the ``attitude_trig`` of x and the plant's ``rigid_body`` already known."""
    inv_m, grav, inv_ix, inv_iy, inv_iz, a_phi, a_theta, a_psi = body
    rx, ry, rz = thrust_direction(trig)
    for i in range(6):
        xdot[i] = x[6 + i]
    a = u[0] * inv_m
    xdot[VX] = a * rx + d[0]
    xdot[VY] = a * ry + d[1]
    xdot[VZ] = a * rz - grav + d[2]
    xdot[DPHI] = u[1] * inv_ix + a_phi * x[DTHETA] * x[DPSI] + d[3]
    xdot[DTHETA] = u[2] * inv_iy + a_theta * x[DPHI] * x[DPSI] + d[4]
    xdot[DPSI] = u[3] * inv_iz + a_psi * x[DPHI] * x[DTHETA] + d[5]


@jit
def input_gain(p, channel):
    """Input gain G of one channel: 1/m for x, y, z; 1/I for phi, theta, psi."""
    if channel < 3:
        return 1.0 / p[P_MASS]
    return 1.0 / p[P_IX + channel - 3]
