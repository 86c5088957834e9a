"""Attitude kinematics of a rigid body: unit quaternions, rotation matrices, ZYX Euler angles and the
map W(eta) between Euler-angle rates and body rates (omega = W(eta) eta')."""

import math

from ..core.jit import jit


@jit
def quaternion_from_euler(phi, theta, psi):
    """The unit quaternion (w, x, y, z) of R = Rz(psi) Ry(theta) Rx(phi) (body to world, ZYX)."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    )


@jit
def rotation_from_quaternion(w, x, y, z):
    """The rotation matrix (body to world) of the unit quaternion (w, x, y, z), row-major as a 9-tuple."""
    return (
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )


@jit
def quaternion_rate(w, x, y, z, p, q, r):
    """q' = q (0, omega) / 2 for the body rates omega = (p, q, r)."""
    return (
        -0.5 * (x * p + y * q + z * r),
        0.5 * (w * p + y * r - z * q),
        0.5 * (w * q + z * p - x * r),
        0.5 * (w * r + x * q - y * p),
    )


@jit
def euler_from_rotation(r):
    """ZYX Euler angles (phi, theta, psi) of the row-major rotation matrix ``r``; psi in (-pi, pi]."""
    return math.atan2(r[7], r[8]), math.asin(max(-1.0, min(1.0, -r[6]))), yaw_from_rotation(r)


@jit
def yaw_from_rotation(r):
    """The ZYX yaw psi in (-pi, pi] of the row-major rotation matrix ``r``."""
    return math.atan2(r[3], r[0])


@jit
def unwrap(previous, angle):
    """The angle equal to ``angle`` modulo 2 pi nearest to ``previous``."""
    d = angle - previous
    return previous + d - 2.0 * math.pi * math.floor(d / (2.0 * math.pi) + 0.5)


@jit
def body_rates(trig, dphi, dtheta, dpsi):
    """omega = W(eta) eta' for the Euler-angle rates (phi', theta', psi') of the attitude whose
    ``dynamics.attitude_trig`` is ``trig``."""
    cf, sf, ct, st = trig[0], trig[1], trig[2], trig[3]
    return dphi - st * dpsi, cf * dtheta + sf * ct * dpsi, -sf * dtheta + cf * ct * dpsi


@jit
def euler_rates(phi, theta, p, q, r):
    """eta' = W(eta)^-1 omega for the body rates (p, q, r)."""
    cf, sf, ct = math.cos(phi), math.sin(phi), math.cos(theta)
    a = sf * q + cf * r
    return p + a * math.tan(theta), cf * q - sf * r, a / ct
