"""The force and moment on the body (body frame) from the rotors and the airframe, in RotorPy's form
(RotorPy 3.0.0, ``vehicles/multirotor.py``, ``compute_body_wrench``), with v_a the airspeed in the body
frame and v_i = v_a + omega x r_i the airspeed at hub i:

- rotor thrust T_i = eta_i k_eta w_i^2 along body z, reaction torque dir_i eta_i k_m w_i^2 about it;
- parasitic drag D = -|v_a| diag(c_Dx, c_Dy, c_Dz) v_a at the centre of mass;
- rotor drag H_i = -w_i diag(k_d, k_d, k_z) v_i at hub i;
- flapping moment M_i = -k_flap w_i (v_i x e3);
- translational lift: k_h (v_ix^2 + v_iy^2) added to T_i.

The rotors sit in the paper's layout (F1 at +x, F2 at -y, F3 at -x, F4 at +y, arm L; reaction torques
-, +, -, + about body z), so with the aerodynamic coefficients at zero the wrench is the paper's
U = A F: (U2, U3, U4) as the moment and U1 along body z. Every coefficient may be zero.
"""

import math

from ..core.jit import jit
from ..core.layout import P_ARM, P_CD, P_EFF, P_KD, P_KETA, P_KFLAP, P_KH, P_KYAW, P_KZ

ROTOR_X = (1.0, 0.0, -1.0, 0.0)
ROTOR_Y = (0.0, -1.0, 0.0, 1.0)
"""Hub positions in units of the arm L (body frame)."""
ROTOR_DIR = (-1.0, 1.0, -1.0, 1.0)
"""Sign of each rotor's reaction torque about body z (the paper's yaw row)."""


@jit
def body_wrench(p, w, omega, va):
    """(force, moment) on the body (body frame, two 3-tuples) for rotor speeds ``w`` (4-tuple, rad/s),
    body rates ``omega`` and body-frame airspeed ``va`` (3-tuples)."""
    arm, k_eta, k_m = p[P_ARM], p[P_KETA], p[P_KYAW] * p[P_KETA]
    k_d, k_z, k_flap, k_h = p[P_KD], p[P_KZ], p[P_KFLAP], p[P_KH]
    wx, wy, wz = omega
    ax, ay, az = va
    speed = math.sqrt(ax * ax + ay * ay + az * az)
    fx, fy, fz = -speed * p[P_CD] * ax, -speed * p[P_CD + 1] * ay, -speed * p[P_CD + 2] * az
    mx, my, mz = 0.0, 0.0, 0.0
    for i in range(4):
        rx, ry = arm * ROTOR_X[i], arm * ROTOR_Y[i]
        vx, vy, vz = ax - wz * ry, ay + wz * rx, az + wx * ry - wy * rx  # v_a + omega x r_i (r_i has no z)
        square = w[i] * w[i]
        hx, hy = -w[i] * k_d * vx, -w[i] * k_d * vy
        hz = p[P_EFF + i] * k_eta * square + k_h * (vx * vx + vy * vy) - w[i] * k_z * vz
        fx, fy, fz = fx + hx, fy + hy, fz + hz
        mx += ry * hz - k_flap * w[i] * vy
        my += -rx * hz + k_flap * w[i] * vx
        mz += rx * hy - ry * hx + ROTOR_DIR[i] * p[P_EFF + i] * k_m * square
    return (fx, fy, fz), (mx, my, mz)
