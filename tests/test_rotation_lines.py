"""The attitude kinematics of ``model/rotation.py`` against their definitions, written out here: the
ZYX rotation Rz(psi) Ry(theta) Rx(phi) as a matrix product, the Hamilton product for the quaternion
rate, finite differences of R(t) for the body rates (R' = R [omega]x), and the exact inverses."""

import math

import numpy as np
import pytest

from quadtrack.model.dynamics import attitude_trig
from quadtrack.model.rotation import (
    body_rates,
    euler_from_rotation,
    euler_rates,
    quaternion_from_euler,
    quaternion_rate,
    rotation_from_quaternion,
    unwrap,
    yaw_from_rotation,
)

# roll, pitch, yaw: generic angles (no symmetry hides a swapped term), and one with yaw beyond pi/2
ATTITUDES = [(0.3, -0.2, 0.7), (-0.45, 0.35, 2.6), (0.1, 0.6, -1.9)]


def _zyx(phi, theta, psi):
    """Rz(psi) Ry(theta) Rx(phi), each elementary rotation written from its definition."""
    c, s = math.cos, math.sin
    rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _rotation(phi, theta, psi):
    return np.array(rotation_from_quaternion(*quaternion_from_euler(phi, theta, psi))).reshape(3, 3)


def _hamilton(a, b):
    """The quaternion product a b, (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


@pytest.mark.parametrize("angles", ATTITUDES)
def test_the_quaternion_of_the_angles_rotates_as_rz_ry_rx(angles):
    q = np.array(quaternion_from_euler(*angles))
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(_rotation(*angles), _zyx(*angles), atol=1e-15)


@pytest.mark.parametrize("angles", ATTITUDES)
def test_the_euler_angles_of_a_rotation_are_the_angles_it_was_built_from(angles):
    r = _zyx(*angles).ravel()
    np.testing.assert_allclose(euler_from_rotation(r), angles, atol=1e-14)
    assert yaw_from_rotation(r) == pytest.approx(angles[2], abs=1e-14)


def test_the_pitch_of_a_rotation_rounded_past_vertical_is_clipped_to_a_right_angle():
    """-r[6] = sin(theta) rounded just above 1 must give theta = pi/2, not a domain error."""
    r = np.zeros(9)
    r[6], r[8] = -(1.0 + 1e-15), 1.0
    assert euler_from_rotation(r)[1] == math.pi / 2
    r[6] = 1.0 + 1e-15
    assert euler_from_rotation(r)[1] == -math.pi / 2


@pytest.mark.parametrize("angles", ATTITUDES)
def test_the_quaternion_rate_is_half_the_product_with_the_body_rates(angles):
    q, omega = quaternion_from_euler(*angles), (0.7, -1.3, 0.4)
    np.testing.assert_allclose(quaternion_rate(*q, *omega), 0.5 * _hamilton(q, (0.0, *omega)), atol=1e-15)


@pytest.mark.parametrize(("previous", "angle"), [(0.1, 0.3), (3.0, -3.1), (-3.0, 3.1), (7.0, 0.5), (-20.0, 1.0)])
def test_unwrap_gives_the_same_angle_nearest_to_the_previous_one(previous, angle):
    got = unwrap(previous, angle)
    turns = (got - angle) / (2.0 * math.pi)
    assert turns == pytest.approx(round(turns), abs=1e-12)
    assert abs(got - previous) <= math.pi


@pytest.mark.parametrize("angles", ATTITUDES)
def test_the_body_rates_are_those_of_the_rotation_by_finite_differences(angles):
    """R' = R [omega]x: omega from a central difference of R along eta(t) = eta + t eta'."""
    eta, rate, h = np.array(angles), np.array([0.4, -0.9, 1.3]), 1e-6
    r0 = _zyx(*eta)
    dr = (_zyx(*(eta + h * rate)) - _zyx(*(eta - h * rate))) / (2.0 * h)
    w = r0.T @ dr  # the skew matrix [omega]x
    omega = (w[2, 1], w[0, 2], w[1, 0])
    trig = attitude_trig(*angles)
    np.testing.assert_allclose(body_rates(trig, *rate), omega, atol=1e-8)


@pytest.mark.parametrize("angles", ATTITUDES)
def test_the_euler_rates_invert_the_body_rates(angles):
    rate = (0.4, -0.9, 1.3)
    omega = body_rates(attitude_trig(*angles), *rate)
    np.testing.assert_allclose(euler_rates(angles[0], angles[1], *omega), rate, atol=1e-14)
