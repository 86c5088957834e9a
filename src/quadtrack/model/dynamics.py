"""Seed Newton-Euler model of the quadrotor (seed equations of motion; controller-math section 1).

The seed writes the rotational equations with the Euler-angle rates in place of the body rates; that
is the seed's model, kept as the default plant.
"""

import math

from ..jit import jit
from ..layout import (
    DPHI, DPSI, DTHETA, P_GRAV, P_IX, P_IY, P_IZ, P_MASS, PHI, PSI, THETA, VX, VY, VZ,
)


@jit
def rotation_terms(phi, theta, psi):
    """Direction of the thrust in the inertial frame, the factors of U1 in the translational equations.

    Returns ``(cphi sth cpsi + sphi spsi, cphi sth spsi - sphi cpsi, cphi cth)``.
    """
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return (
        cphi * sth * cpsi + sphi * spsi,
        cphi * sth * spsi - sphi * cpsi,
        cphi * cth,
    )


@jit
def drift(x, p, out):
    """Drift terms f(x) of the six channels (controller-math section 1 table), written into ``out``.

    ``p`` is a physical-parameter row (truth for the plant, belief for a controller).
    """
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    out[0] = 0.0
    out[1] = 0.0
    out[2] = -p[P_GRAV]
    out[3] = (iy - iz) * x[DTHETA] * x[DPSI] / ix
    out[4] = (iz - ix) * x[DPHI] * x[DPSI] / iy
    out[5] = (ix - iy) * x[DPHI] * x[DTHETA] / iz


@jit
def derivative(x, u, d, p, xdot):
    """Time derivative of the 12-state seed model for inputs ``u = (U1..U4)`` and disturbance ``d``.

    ``d`` holds the six additive channel disturbances d_x .. d_psi (accelerations, as in the seed).
    """
    rx, ry, rz = rotation_terms(x[PHI], x[THETA], x[PSI])
    m = p[P_MASS]
    for i in range(6):
        xdot[i] = x[6 + i]
    xdot[VX] = u[0] / m * rx + d[0]
    xdot[VY] = u[0] / m * ry + d[1]
    xdot[VZ] = u[0] / m * rz - p[P_GRAV] + d[2]
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    xdot[DPHI] = (u[1] + (iy - iz) * x[DTHETA] * x[DPSI]) / ix + d[3]
    xdot[DTHETA] = (u[2] + (iz - ix) * x[DPHI] * x[DPSI]) / iy + d[4]
    xdot[DPSI] = (u[3] + (ix - iy) * x[DPHI] * x[DTHETA]) / iz + d[5]


@jit
def input_gain(p, channel):
    """Input gain G of one channel: 1/m for x, y, z; 1/I for phi, theta, psi."""
    if channel < 3:
        return 1.0 / p[P_MASS]
    return 1.0 / p[P_IX + channel - 3]
