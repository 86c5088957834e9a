"""The rigid-body plant: a quadrotor as a rigid body with rotor speed dynamics, aerodynamics and wind.

State (layout PS_*): world position and velocity, the attitude as a unit quaternion (renormalised after
every step), the body rates omega, the rotor speeds and their targets, the Dryden filters' states, the wind
held over the period and the unwrapped yaw. Equations of motion, v_a = R^T (v - v_wind):

    p' = v,   m v' = R F(w, omega, v_a) - m g e3 + m d_xyz,   q' = q (0, omega) / 2,
    J omega' = M(w, omega, v_a) - omega x J omega + J d_phi,theta,psi

with (F, M) the body wrench of ``wrench.body_wrench`` (thrust along body z; mass, inertia, arm and
allocation those of the paper's model) and d the channel disturbances (the rotational ones as body angular
accelerations). Each control period the rotors are given targets from the inputs (``rotors.command``), the
wind is drawn for the period (``wind.hold``), and ``nsub`` RK4 steps integrate the body with the rotor
speeds on the lag's exact solution at the stage times.

The measurement: position, ZYX Euler angles of R (psi unwrapped), velocity, Euler-angle rates
W(eta)^-1 omega, the body rates and R itself. With instant rotors, no aerodynamics and no wind, one axis
moved alone follows the paper's model exactly (tests/test_rigid_body.py).
"""

import math

from ..core.jit import jit
from ..core.layout import MS_EULER, MS_EULER_RATE, MS_OMEGA, MS_POS, MS_R, MS_VEL, N_OBSERVABLE, P_IX, P_IY, P_IZ
from ..scenario.disturbances import disturbance
from . import rotors, wind
from .dynamics import attitude_trig
from .paper_plant import rotation_from_trig
from .rigid_body_slots import N_PS, N_RIGID, PS_OMEGA, PS_POS, PS_PSI, PS_QUAT, PS_ROTOR, PS_VEL, PS_WIND
from .rotation import (
    body_rates,
    euler_from_rotation,
    euler_rates,
    quaternion_from_euler,
    quaternion_rate,
    rotation_from_quaternion,
    unwrap,
    yaw_from_rotation,
)
from .wrench import body_wrench

N_INTEGRATED = N_RIGID
"""The slots its RK4 steps."""

actuate = rotors.actuate


@jit
def reset(x0, ps):
    """The state at t = 0 from the 12 states ``x0`` of the paper's model (Euler angles and their rates: the
    body rates are W(eta) eta'); the rotors start at their first command (``rotors.NOT_SPINNING``)."""
    for i in range(N_PS):
        ps[i] = 0.0
    for i in range(3):
        ps[PS_POS + i] = x0[i]
        ps[PS_VEL + i] = x0[6 + i]
    qw, qx, qy, qz = quaternion_from_euler(x0[3], x0[4], x0[5])
    ps[PS_QUAT], ps[PS_QUAT + 1], ps[PS_QUAT + 2], ps[PS_QUAT + 3] = qw, qx, qy, qz
    p, q, r = body_rates(attitude_trig(x0[3], x0[4], x0[5]), x0[9], x0[10], x0[11])
    ps[PS_OMEGA], ps[PS_OMEGA + 1], ps[PS_OMEGA + 2] = p, q, r
    for i in range(4):
        ps[PS_ROTOR + i] = rotors.NOT_SPINNING
    ps[PS_PSI] = x0[5]


@jit
def derivative(y, w, p, body, ps, d, out):
    """Time derivative of the integrated slots ``y[:N_RIGID]`` for rotor speeds ``w`` (4-tuple), the wind
    held in ``ps`` and the channel disturbances ``d``; ``body`` is ``dynamics.rigid_body(p)``."""
    inv_m, grav, inv_ix, inv_iy, inv_iz = body[0], body[1], body[2], body[3], body[4]
    qw, qx, qy, qz = y[PS_QUAT], y[PS_QUAT + 1], y[PS_QUAT + 2], y[PS_QUAT + 3]
    r = rotation_from_quaternion(qw, qx, qy, qz)
    rel_x, rel_y, rel_z = y[PS_VEL] - ps[PS_WIND], y[PS_VEL + 1] - ps[PS_WIND + 1], y[PS_VEL + 2] - ps[PS_WIND + 2]
    va = (
        r[0] * rel_x + r[3] * rel_y + r[6] * rel_z,
        r[1] * rel_x + r[4] * rel_y + r[7] * rel_z,
        r[2] * rel_x + r[5] * rel_y + r[8] * rel_z,
    )
    om_x, om_y, om_z = y[PS_OMEGA], y[PS_OMEGA + 1], y[PS_OMEGA + 2]
    force, moment = body_wrench(p, w, (om_x, om_y, om_z), va)
    for i in range(3):
        out[PS_POS + i] = y[PS_VEL + i]
    fx, fy, fz = force
    out[PS_VEL] = inv_m * (r[0] * fx + r[1] * fy + r[2] * fz) + d[0]
    out[PS_VEL + 1] = inv_m * (r[3] * fx + r[4] * fy + r[5] * fz) + d[1]
    out[PS_VEL + 2] = inv_m * (r[6] * fx + r[7] * fy + r[8] * fz) - grav + d[2]
    dw, dx, dy, dz = quaternion_rate(qw, qx, qy, qz, om_x, om_y, om_z)
    out[PS_QUAT], out[PS_QUAT + 1], out[PS_QUAT + 2], out[PS_QUAT + 3] = dw, dx, dy, dz
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    mx, my, mz = moment
    out[PS_OMEGA] = inv_ix * (mx - (iz - iy) * om_y * om_z) + d[3]
    out[PS_OMEGA + 1] = inv_iy * (my - (ix - iz) * om_z * om_x) + d[4]
    out[PS_OMEGA + 2] = inv_iz * (mz - (iy - ix) * om_x * om_y) + d[5]


@jit
def _stage(y, k, a, out):
    for i in range(N_RIGID):
        out[i] = y[i] + a * k[i]


@jit
def _normalise(ps):
    n = math.sqrt(ps[PS_QUAT] ** 2 + ps[PS_QUAT + 1] ** 2 + ps[PS_QUAT + 2] ** 2 + ps[PS_QUAT + 3] ** 2)
    for i in range(4):
        ps[PS_QUAT + i] /= n


@jit
def advance(ps, p, u, t, seed, dt, nsub, body, dist_code, dist, src, d, work):
    """The control period from t = k dt: the rotors' targets from ``u``, the period's wind, then ``nsub``
    RK4 steps; ``d`` carries the channel disturbances from step to step (as in ``integrator.rk4``)."""
    k1, k2, k3, k4, ys, d_mid = work
    rotors.command(ps, p, u, k4)
    wind.hold(ps, p, seed, round(t / dt), dt)
    h = dt / nsub
    kept0, kept_mid, kept_end = rotors.decay(p, 0.0), rotors.decay(p, 0.5 * h), rotors.decay(p, h)  # every sub-step's
    for j in range(nsub):
        tj = t + j * h
        w0, w_mid, w_end = rotors.speeds(ps, kept0), rotors.speeds(ps, kept_mid), rotors.speeds(ps, kept_end)
        derivative(ps, w0, p, body, ps, d, k1)
        _stage(ps, k1, 0.5 * h, ys)
        disturbance(dist_code, tj + 0.5 * h, dist, src, d_mid)
        derivative(ys, w_mid, p, body, ps, d_mid, k2)
        _stage(ps, k2, 0.5 * h, ys)
        derivative(ys, w_mid, p, body, ps, d_mid, k3)
        _stage(ps, k3, h, ys)
        disturbance(dist_code, tj + h, dist, src, d)
        derivative(ys, w_end, p, body, ps, d, k4)
        for i in range(N_RIGID):
            ps[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        _normalise(ps)
        for i in range(4):
            ps[PS_ROTOR + i] = w_end[i]
    r = rotation_from_quaternion(ps[PS_QUAT], ps[PS_QUAT + 1], ps[PS_QUAT + 2], ps[PS_QUAT + 3])
    ps[PS_PSI] = unwrap(ps[PS_PSI], yaw_from_rotation(r))


@jit
def measure_state(ps, out):
    """The true measurement (layout MS_*) of the state ``ps``."""
    r = rotation_from_quaternion(ps[PS_QUAT], ps[PS_QUAT + 1], ps[PS_QUAT + 2], ps[PS_QUAT + 3])
    phi, theta, _ = euler_from_rotation(r)
    om_x, om_y, om_z = ps[PS_OMEGA], ps[PS_OMEGA + 1], ps[PS_OMEGA + 2]
    dphi, dtheta, dpsi = euler_rates(phi, theta, om_x, om_y, om_z)
    for i in range(3):
        out[MS_POS + i] = ps[PS_POS + i]
        out[MS_VEL + i] = ps[PS_VEL + i]
        out[MS_OMEGA + i] = ps[PS_OMEGA + i]
    out[MS_EULER], out[MS_EULER + 1], out[MS_EULER + 2] = phi, theta, ps[PS_PSI]
    out[MS_EULER_RATE], out[MS_EULER_RATE + 1], out[MS_EULER_RATE + 2] = dphi, dtheta, dpsi
    for i in range(9):
        out[MS_R + i] = r[i]


@jit
def measurement_of(obs, out):
    """The measurement of the 12 observables ``obs`` (a noisy or delayed copy of the true ones): the body
    rates W(eta) eta' and R of the Euler angles derived from them."""
    for i in range(N_OBSERVABLE):
        out[i] = obs[i]
    trig = attitude_trig(obs[MS_EULER], obs[MS_EULER + 1], obs[MS_EULER + 2])
    p, q, r = body_rates(trig, obs[MS_EULER_RATE], obs[MS_EULER_RATE + 1], obs[MS_EULER_RATE + 2])
    out[MS_OMEGA], out[MS_OMEGA + 1], out[MS_OMEGA + 2] = p, q, r
    rotation_from_trig(trig, out, MS_R)
