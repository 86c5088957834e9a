"""Attitude errors of the inner loop: per-channel Euler-angle errors, or the geometric errors on SO(3)
of Lee, Leok and McClamroch, "Geometric tracking control of a quadrotor UAV on SE(3)", CDC 2010.

Every kind writes ``out`` (3 x 3): row j is the channel phi, theta, psi; the columns are (e, e', a_d),
the error the channel law acts on, its rate and the reference acceleration. The inner loop then runs
the same channel law as every other loop (``channel.control``) with the raw-error transform, which
gives lam = e, lam' = e', F = -a_d, that is u_j = I_j [a_d - K e' + s'_target - f_j - d_hat_j].

Euler (code 0): e = angle - angle_d, e' = rate - rate_d, a_d = angle_d'' (the seed's channels).

Geometric (code 1), the attitude errors and moment of Lee et al.:

    e_R = 1/2 vee(R_d^T R - R^T R_d),   e_Omega = Omega - R^T R_d Omega_d,
    a_d = R^T R_d Omega_d' - Omega x (R^T R_d Omega_d)

The seed's rotational drift is f = -J^-1 (Omega x J Omega), so with the linear surface (c = k_Omega)
and the ``pd`` law s' = -k_R e_R the channel law is Lee's moment

    M = -k_R e_R - k_Omega e_Omega + Omega x J Omega - J (hat(Omega) R^T R_d Omega_d - R^T R_d Omega_d')

with its gains normalised by J (Lee's k_R, k_Omega are J k_R, J k_Omega here, as in RotorPy's
SE3Control), plus - J d_hat when the observer runs. ``collective_thrust`` gives Lee's thrust
f = F_des . R e3.

Rates. The seed's plant integrates the Euler angles with (phi', theta', psi') and uses the same three
numbers as the body rates in Euler's equations, J Omega' = M - Omega x J Omega. Here, as in the seed,
Omega := (phi', theta', psi') and Omega_d := (phi_d', theta_d', psi_d'), Omega_d' likewise, and
R = R(phi, theta, psi) with the ZYX convention of the seed's translational equations. The approximation:
on this plant R' = R hat(Omega) does not hold (true body rates are W(phi, theta) times the Euler rates,
W = I + O(angle)), so e_R evolves with an error of order |angle| |rate| against Lee's kinematics; his
almost-global exponential stability is not claimed here, only its first-order behaviour about hover.

Desired attitude: R_d = R(phi_d, theta_d, psi_d) from the cascade's filtered commands. Its third column
is b3_d = F_des / |F_des| as in Lee; its heading is the ZYX yaw psi_d, where Lee projects
b1_d = (cos psi_d, sin psi_d, 0) onto the plane normal to b3_d; the two differ at second order in tilt.
"""

import math

from ..jit import jit
from ..model.dynamics import rotation_terms
from ..piece import Piece, Table

ATT_EULER, ATT_GEOMETRIC = 0, 1


@jit
def rotation(phi, theta, psi, out):
    """R = Rz(psi) Ry(theta) Rx(phi) into ``out`` (3 x 3); its third column is ``rotation_terms``."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    out[0, 0], out[0, 1], out[0, 2] = cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf
    out[1, 0], out[1, 1], out[1, 2] = sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf
    out[2, 0], out[2, 1], out[2, 2] = -st, ct * sf, ct * cf


@jit
def euler_errors(x, att, work, out):
    """Per-channel Euler-angle errors; ``att`` rows phi, theta, psi: desired (value, rate, acceleration)."""
    for j in range(3):
        out[j, 0] = x[3 + j] - att[j, 0]
        out[j, 1] = x[9 + j] - att[j, 1]
        out[j, 2] = att[j, 2]


@jit
def geometric_errors(x, att, work, out):
    """e_R, e_Omega and a_d of Lee et al. (module docstring); ``work`` (3, 3, 3) holds R, R_d, R^T R_d."""
    r, rd, q = work[0], work[1], work[2]
    rotation(x[3], x[4], x[5], r)
    rotation(att[0, 0], att[1, 0], att[2, 0], rd)
    for i in range(3):
        for k in range(3):
            q[i, k] = r[0, i] * rd[0, k] + r[1, i] * rd[1, k] + r[2, i] * rd[2, k]
    # w = Q Omega_d into column 1 and Q Omega_d' into column 2, then finish both in place
    for i in range(3):
        out[i, 1] = q[i, 0] * att[0, 1] + q[i, 1] * att[1, 1] + q[i, 2] * att[2, 1]
        out[i, 2] = q[i, 0] * att[0, 2] + q[i, 1] * att[1, 2] + q[i, 2] * att[2, 2]
    w0, w1, w2 = out[0, 1], out[1, 1], out[2, 1]
    o0, o1, o2 = x[9], x[10], x[11]
    out[0, 0] = 0.5 * (q[1, 2] - q[2, 1])  # 1/2 vee(Q^T - Q)
    out[1, 0] = 0.5 * (q[2, 0] - q[0, 2])
    out[2, 0] = 0.5 * (q[0, 1] - q[1, 0])
    out[0, 1], out[1, 1], out[2, 1] = o0 - w0, o1 - w1, o2 - w2
    out[0, 2] -= o1 * w2 - o2 * w1
    out[1, 2] -= o2 * w0 - o0 * w2
    out[2, 2] -= o0 * w1 - o1 * w0


@jit
def attitude_errors(code, x, att, work, out):
    """The attitude errors of kind ``code`` into ``out`` (rows phi, theta, psi; columns e, e', a_d); NaN for
    an unknown code (the run ends as non-finite)."""
    if code == ATT_EULER:
        euler_errors(x, att, work, out)
    elif code == ATT_GEOMETRIC:
        geometric_errors(x, att, work, out)
    else:
        out[:, :] = math.nan


@jit
def collective_thrust(code, u1, phi_c, theta_c, psi_c, x):
    """Total thrust: the cascade's U1 = |F_des| (Euler), or Lee's f = F_des . R e3 (geometric), with
    F_des = U1 b3_c along the commanded attitude and R e3 the current thrust axis; NaN for an unknown code."""
    if code == ATT_EULER:
        return u1
    if code == ATT_GEOMETRIC:
        bx, by, bz = rotation_terms(phi_c, theta_c, psi_c)
        rx, ry, rz = rotation_terms(x[3], x[4], x[5])
        return u1 * (bx * rx + by * ry + bz * rz)
    return math.nan


ATTITUDE = "attitude error"
ATTITUDES = Table(ATTITUDE, (
    Piece(ATTITUDE, "euler", ATT_EULER, euler_errors, "per-channel Euler-angle errors, the seed's"),
    Piece(ATTITUDE, "geometric", ATT_GEOMETRIC, geometric_errors,
          "the SO(3) attitude errors of Lee, Leok and McClamroch (2010)"),
), attitude_errors)
"""The registry records of the inner-loop attitude errors."""

ATTITUDE_NAMES = ATTITUDES.names
"""Names of the inner-loop attitude errors, indexed by their code."""
