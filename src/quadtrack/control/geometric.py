"""Attitude errors of the inner loop: per-channel Euler-angle errors, or the geometric errors on SO(3)
of Lee, Leok and McClamroch, "Geometric tracking control of a quadrotor UAV on SE(3)", CDC 2010.

Every kind writes ``out`` (3 x 3): row j is the channel phi, theta, psi; the columns are (e, e', a_d),
the error the channel law acts on, its rate and the reference acceleration. The inner loop then runs
the same channel law as every other loop (``channel.control``) with the raw-error transform, which
gives lam = e, lam' = e', F = -a_d, that is u_j = I_j [a_d - K e' + s'_target - f_j - d_hat_j].

Euler (code 0): e = angle - angle_d, e' = rate - rate_d, a_d = angle_d'' (the paper's channels).

Geometric (code 1), the attitude errors and moment of Lee et al.:

    e_R = 1/2 vee(R_d^T R - R^T R_d),   e_Omega = Omega - R^T R_d Omega_d,
    a_d = R^T R_d Omega_d' - Omega x (R^T R_d Omega_d)

The paper's rotational drift is f = -J^-1 (Omega x J Omega), so with the linear surface (c = k_Omega)
and the ``pd`` law s' = -k_R e_R the channel law is Lee's moment

    M = -k_R e_R - k_Omega e_Omega + Omega x J Omega - J (hat(Omega) R^T R_d Omega_d - R^T R_d Omega_d')

with its gains normalised by J (Lee's k_R, k_Omega are J k_R, J k_Omega here, as in RotorPy's
SE3Control), plus - J d_hat when the observer runs. ``collective_thrust`` gives Lee's thrust
f = F_des . R e3.

Rates. The paper's plant integrates the Euler angles with (phi', theta', psi') and uses the same three
numbers as the body rates in Euler's equations, J Omega' = M - Omega x J Omega. Here, as in the paper,
Omega := (phi', theta', psi') and Omega_d := (phi_d', theta_d', psi_d'), Omega_d' likewise, and
R = R(phi, theta, psi) with the ZYX convention of the paper's translational equations. The approximation:
on this plant R' = R hat(Omega) does not hold (true body rates are W(phi, theta) times the Euler rates,
W = I + O(angle)), so e_R evolves with an error of order |angle| |rate| against Lee's kinematics; his
almost-global exponential stability is not claimed here, only its first-order behaviour about hover.

Desired attitude: R_d = R(phi_d, theta_d, psi_d) from the cascade's filtered commands. Its third column
is b3_d = F_des / |F_des| as in Lee; its heading is the ZYX yaw psi_d, where Lee projects
b1_d = (cos psi_d, sin psi_d, 0) onto the plane normal to b3_d; the two differ at second order in tilt.
"""

import math

from ..core.jit import jit
from ..core.layout import MS_EULER, MS_EULER_RATE, MS_OMEGA, MS_R
from ..core.piece import Piece, Table
from ..model.dynamics import attitude_trig, rotation_terms
from ..model.paper_plant import rotation_from_trig

ATT_EULER, ATT_GEOMETRIC = 0, 1


@jit
def euler_errors(x, att, work, out):
    """Per-channel Euler-angle errors of the measurement ``x`` (layout MS_*); ``att`` rows phi, theta, psi:
    desired (value, rate, acceleration)."""
    for j in range(3):
        out[j, 0] = x[MS_EULER + j] - att[j, 0]
        out[j, 1] = x[MS_EULER_RATE + j] - att[j, 1]
        out[j, 2] = att[j, 2]


@jit
def geometric_errors(x, att, work, out):
    """e_R, e_Omega and a_d of Lee et al. (module docstring) from the measurement ``x`` (its R and body
    rates); ``work`` (18,) holds R_d (row-major) and Q = R^T R_d."""
    rotation_from_trig(attitude_trig(att[0, 0], att[1, 0], att[2, 0]), work, 0)
    for i in range(3):
        for k in range(3):
            work[9 + 3 * i + k] = x[MS_R + i] * work[k] + x[MS_R + 3 + i] * work[3 + k] + x[MS_R + 6 + i] * work[6 + k]
    # w = Q Omega_d into column 1 and Q Omega_d' into column 2, then finish both in place
    for i in range(3):
        q0, q1, q2 = work[9 + 3 * i], work[10 + 3 * i], work[11 + 3 * i]
        out[i, 1] = q0 * att[0, 1] + q1 * att[1, 1] + q2 * att[2, 1]
        out[i, 2] = q0 * att[0, 2] + q1 * att[1, 2] + q2 * att[2, 2]
    w0, w1, w2 = out[0, 1], out[1, 1], out[2, 1]
    o0, o1, o2 = x[MS_OMEGA], x[MS_OMEGA + 1], x[MS_OMEGA + 2]
    out[0, 0] = 0.5 * (work[14] - work[16])  # 1/2 vee(Q^T - Q): Q[1, 2] - Q[2, 1]
    out[1, 0] = 0.5 * (work[15] - work[11])  # Q[2, 0] - Q[0, 2]
    out[2, 0] = 0.5 * (work[10] - work[12])  # Q[0, 1] - Q[1, 0]
    out[0, 1], out[1, 1], out[2, 1] = o0 - w0, o1 - w1, o2 - w2
    out[0, 2] -= o1 * w2 - o2 * w1
    out[1, 2] -= o2 * w0 - o0 * w2
    out[2, 2] -= o0 * w1 - o1 * w0


@jit
def _unknown(x, att, work, out):
    """Attitude errors no record has: NaN (the run ends as non-finite)."""
    out[:, :] = math.nan


@jit
def collective_thrust(code, u1, phi_c, theta_c, psi_c, x):
    """Total thrust: the cascade's U1 = |F_des| (Euler), or Lee's f = F_des . R e3 (geometric), with
    F_des = U1 b3_c along the commanded attitude and R e3 the current thrust axis; NaN for an unknown code."""
    if code == ATT_EULER:
        return u1
    if code == ATT_GEOMETRIC:
        bx, by, bz = rotation_terms(phi_c, theta_c, psi_c)
        return u1 * (bx * x[MS_R + 2] + by * x[MS_R + 5] + bz * x[MS_R + 8])
    return math.nan


ATTITUDE = "attitude error"
ATTITUDES = Table(
    ATTITUDE,
    (
        Piece(ATTITUDE, "euler", ATT_EULER, euler_errors, "per-channel Euler-angle errors, the paper's"),
        Piece(
            ATTITUDE,
            "geometric",
            ATT_GEOMETRIC,
            geometric_errors,
            "the SO(3) attitude errors of Lee, Leok and McClamroch (2010)",
        ),
    ),
    _unknown,
)
"""The registry records of the inner-loop attitude errors."""

attitude_errors = ATTITUDES.dispatch
"""``attitude_errors(code, x, att, work, out)``: the attitude errors of kind ``code`` into ``out`` (rows phi,
theta, psi; columns e, e', a_d; NaN for an unknown code)."""

ATTITUDE_NAMES = ATTITUDES.names
"""Names of the inner-loop attitude errors, indexed by their code."""
