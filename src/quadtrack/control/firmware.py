"""A vehicle's own inner loops, the model of its flight firmware: what turns the commands an offboard
computer sends into torques (PX4's multicopter attitude and rate controllers and the Crazyflie's PID
controller have this shape).

The two command interfaces (``INTERFACES``) a flight stack takes from an offboard computer:

- ``attitude``: collective thrust T and an attitude (phi, theta, psi); the firmware's attitude loop
  turns it into body-rate setpoints, its rate loop into torques;
- ``ctbr``: collective thrust T and body rates (p, q, r); the rate loop alone runs on the vehicle.

The loops, with gains in angular accelerations per unit error so that they carry across vehicles:

    attitude:  omega_sp = Q Omega_d - k_att e_R        (e_R, Q: the SO(3) errors of geometric.py)
    rates:     alpha = k_rate (omega_sp - Omega) + z,   z' = k_int (omega_sp - Omega), held while a rotor
               is at a limit
    torques:   tau = J alpha + Omega x J Omega

``default_gains`` derives them from the vehicle's rotor lag tau_m: a rate loop crossing over at half the
rotor's bandwidth, k_rate = 1 / (2 tau_m) (the loop k_rate / (s (tau_m s + 1)) then crosses over at
0.91 k_rate with 66 degrees of phase margin, 59 with the integral), the attitude loop a quarter of it,
the integral's zero at a tenth of k_rate.
"""

from ..core.jit import alive, jit
from ..core.layout import MS_OMEGA
from .geometric import geometric_errors

INTERFACES = ("rotors", "attitude", "ctbr")
"""What a controller hands the vehicle, by code: rotor thrusts (its own inner loop), collective thrust
and attitude, or collective thrust and body rates (the firmware's loops below do the rest)."""
IF_ROTORS, IF_ATTITUDE, IF_CTBR = 0, 1, 2

# --- the firmware's parameters (layout FW_*) ---------------------------------------------------
FW_KATT, FW_KRATE, FW_KINT = 0, 1, 2  # attitude gain (1/s), rate gain (1/s), rate integral gain (1/s^2)
FW_J = 3  # the inertia it believes ix, iy, iz (kg m^2)
FW_DT = 6  # its period (s): the integrals are stepped by Euler over it
N_FW = 7
N_FW_STATE = 3  # the rate loop's integrals z of p, q, r


def default_gains(tau_m: float) -> tuple[float, float, float]:
    """(k_att, k_rate, k_int) of a vehicle whose rotors lag by ``tau_m`` s (module docstring); a vehicle
    with instant rotors is given those of a 5 ms lag."""
    k_rate = 1.0 / (2.0 * max(tau_m, 0.005))
    return k_rate / 4.0, k_rate, k_rate * k_rate / 10.0


@jit
def rate_setpoint(meas, att, k_att, work, err, omega_sp):
    """The attitude loop: body-rate setpoints ``omega_sp`` (3) for the attitude reference ``att`` (rows phi,
    theta, psi; columns value, rate, acceleration) from the measurement ``meas``; ``work`` (18) and ``err``
    (3, 3) are the SO(3) errors' scratch."""
    geometric_errors(meas, att, work, err)
    for j in range(3):
        # err[j, 1] = Omega_j - (Q Omega_d)_j: the reference's rate carried into the body frame
        omega_sp[j] = meas[MS_OMEGA + j] - err[j, 1] - k_att * err[j, 0]
    return alive(None, meas, att, work, err, omega_sp)


@jit
def torques(fw, k, z, i, meas, omega_sp, u):
    """The rate loop: the torques U2..U4 into ``u[1:4]`` that drive the body rates to ``omega_sp``, with the
    parameters ``fw[k:k + N_FW]`` (layout FW_*) and the integrals ``z[i:i + 3]``."""
    o0, o1, o2 = meas[MS_OMEGA], meas[MS_OMEGA + 1], meas[MS_OMEGA + 2]
    j0, j1, j2 = fw[k + FW_J], fw[k + FW_J + 1], fw[k + FW_J + 2]
    gyro = (o1 * o2 * (j2 - j1), o2 * o0 * (j0 - j2), o0 * o1 * (j1 - j0))  # Omega x J Omega
    for j in range(3):
        u[1 + j] = fw[k + FW_J + j] * (fw[k + FW_KRATE] * (omega_sp[j] - meas[MS_OMEGA + j]) + z[i + j]) + gyro[j]
    return alive(None, fw, z, meas, omega_sp, u)


@jit
def integrate(fw, k, z, i, meas, omega_sp, held):
    """The rate loop's integrals ``z[i:i + 3]`` stepped over the period, unless ``held``: while a rotor is at a
    limit they hold (conditional integration), or a torque the rotors cannot give (a yaw beyond what the
    mixing leaves it) would wind them up."""
    rate = 0.0 if held else fw[k + FW_DT] * fw[k + FW_KINT]
    for j in range(3):
        z[i + j] += rate * (omega_sp[j] - meas[MS_OMEGA + j])
    return alive(None, fw, z, meas, omega_sp)
