"""The pieces of the core, one by one: exact inverses and derivatives against finite differences."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from quadtrack.control import funnel, observer, reaching
from quadtrack.control.cascade_slots import (
    G_A,
    G_C1,
    G_C2,
    G_C3,
    G_C4,
    G_CLIP,
    G_DMINUS,
    G_DPLUS,
    G_KAPPA,
    G_R0,
    G_RHO0,
    G_RHOINF,
    N_GAIN,
)
from quadtrack.control.surfaces import cosh_terms, surface
from quadtrack.model.allocation import inputs_from_thrusts, mixer, thrusts_from_inputs
from quadtrack.model.attitude import extract, virtual_inputs

finite = st.floats(-50.0, 50.0, allow_nan=False)


@given(ux=finite, uy=finite, uz=st.floats(0.5, 100.0), psi=st.floats(-math.pi, math.pi))
def test_thrust_extraction_inverts_exactly(ux, uy, uz, psi):
    phi_d, theta_d, u1, limited = extract(ux, uy, uz, psi, 1e-3, math.tan(1.5))
    assert limited == (math.atan(math.hypot(ux, uy) / uz) > 1.5)
    if not limited:
        back = virtual_inputs(u1, phi_d, theta_d, psi)
        assert back == pytest.approx((ux, uy, uz), rel=1e-12, abs=1e-11)


@given(ux=finite, uy=finite, uz=st.floats(0.5, 100.0), psi=st.floats(-math.pi, math.pi))
def test_a_too_steep_command_keeps_its_direction_at_the_tilt_bound(ux, uy, uz, psi):
    tilt_max = 0.6
    phi_d, theta_d, u1, limited = extract(ux, uy, uz, psi, 1e-3, math.tan(tilt_max))
    bx, by, bz = virtual_inputs(u1, phi_d, theta_d, psi)
    tilt = math.acos(math.cos(phi_d) * math.cos(theta_d))
    assert bz == pytest.approx(uz, rel=1e-12)  # the vertical part is kept
    if limited:
        assert tilt == pytest.approx(tilt_max, rel=1e-12)
        assert bx * uy - by * ux == pytest.approx(0.0, abs=1e-9 * (1 + ux * ux + uy * uy))  # same direction
        assert bx * ux + by * uy > 0
    else:
        assert tilt <= tilt_max + 1e-12


def test_thrust_extraction_clamps_downward_thrust():
    phi_d, theta_d, u1, limited = extract(1.0, 0.0, -5.0, 0.0, 0.1, math.tan(1.2))
    assert limited and u1 > 0 and math.isfinite(phi_d) and math.isfinite(theta_d)


@given(u=st.lists(st.floats(-100, 100), min_size=4, max_size=4), arm=st.floats(0.05, 1.0), kyaw=st.floats(0.005, 1.0))
def test_rotor_allocation_inverts_exactly(u, arm, kyaw):
    u = np.array(u)
    f, back = np.zeros(4), np.zeros(4)
    thrusts_from_inputs(u, arm, kyaw, f)
    inputs_from_thrusts(f, arm, kyaw, back)
    np.testing.assert_allclose(back, u, rtol=1e-12, atol=1e-11)
    np.testing.assert_allclose(mixer(arm, kyaw) @ f, u, rtol=1e-12, atol=1e-11)


def test_seed_mixer_and_hover_thrust():
    a = mixer(0.2, 0.2)
    assert np.linalg.det(a) == pytest.approx(-0.064)
    f = np.zeros(4)
    thrusts_from_inputs(np.array([2.0 * 9.8, 0.0, 0.0, 0.0]), 0.2, 0.2, f)
    np.testing.assert_allclose(f, 4.9)


@given(alpha=st.floats(-0.999, 0.999), dp=st.floats(0.2, 3.0), dm=st.floats(0.2, 3.0))
def test_error_transform_round_trip(alpha, dp, dm):
    """The kernel's lambda, mapped back by the closed-form inverse S, gives alpha = e / rho again."""
    alpha = alpha * (dp if alpha < 0 else dm)  # inside (-delta+, delta-)
    rho = 0.7
    lam = funnel.funnel_error_at(alpha * rho, 0.0, 0.0, (rho, 0.0, 0.0), _row(dp=dp, dm=dm))[0]
    assert funnel.inverse_transform(lam, dp, dm) == pytest.approx(alpha, abs=1e-9)


def _row(**values):
    g = np.zeros(N_GAIN)
    defaults = dict(rho0=1.0, rhoinf=0.05, kappa=1.5, dp=0.8, dm=1.3, c1=0.5, c2=1.2, c3=2.0, c4=0.7, a=1.4)
    defaults.update(values)
    idx = dict(
        rho0=G_RHO0, rhoinf=G_RHOINF, kappa=G_KAPPA, dp=G_DPLUS, dm=G_DMINUS, c1=G_C1, c2=G_C2, c3=G_C3, c4=G_C4, a=G_A
    )
    for k, v in defaults.items():
        g[idx[k]] = v
    return g


def test_performance_function_derivatives():
    h = 1e-5
    for t in (0.0, 0.3, 2.0):
        rho, rhod, rhodd = funnel.performance(t, 1.0, 0.05, 1.5)
        fd1 = (funnel.performance(t + h, 1.0, 0.05, 1.5)[0] - funnel.performance(t - h, 1.0, 0.05, 1.5)[0]) / (2 * h)
        fd2 = (funnel.performance(t + h, 1.0, 0.05, 1.5)[1] - funnel.performance(t - h, 1.0, 0.05, 1.5)[1]) / (2 * h)
        assert rhod == pytest.approx(fd1, rel=1e-7) and rhodd == pytest.approx(fd2, rel=1e-7)


def test_transformed_error_derivatives_match_finite_differences():
    """lam' = r beta, and lam'' = r e'' + F along an analytic error trajectory e(t)."""
    g = _row()
    xdd = 0.37  # reference acceleration; e'' = a_x - xdd, so with e'' given, the plant term is e'' + xdd

    def derivs(t):
        e = 0.3 * math.cos(2.0 * t) * math.exp(-t)
        ed = 0.3 * math.exp(-t) * (-2.0 * math.sin(2.0 * t) - math.cos(2.0 * t))
        edd = 0.3 * math.exp(-t) * (-3.0 * math.cos(2.0 * t) + 4.0 * math.sin(2.0 * t))
        return e, ed, edd

    h = 1e-5
    for t in (0.05, 0.4, 1.3):
        e, ed, edd = derivs(t)
        lam, lam_dot, r, big_f, inside, _ = funnel.funnel_error(e, ed, xdd, t, g)
        assert inside
        lam_p = funnel.funnel_error(*derivs(t + h)[:2], xdd, t + h, g)
        lam_m = funnel.funnel_error(*derivs(t - h)[:2], xdd, t - h, g)
        assert lam_dot == pytest.approx((lam_p[0] - lam_m[0]) / (2 * h), rel=1e-6)
        # lam'' = r G u + r (f + d) + F with r (G u + f + d) = r (e'' + x1d'')
        lam_ddot = r * (edd + xdd) + big_f
        assert lam_ddot == pytest.approx((lam_p[1] - lam_m[1]) / (2 * h), rel=1e-5)
        assert r == pytest.approx(
            0.5
            * (
                1 / (0.8 + e / funnel.performance(t, 1, 0.05, 1.5)[0])
                + 1 / (1.3 - e / funnel.performance(t, 1, 0.05, 1.5)[0])
            )
            / funnel.performance(t, 1, 0.05, 1.5)[0]
        )


def test_funnel_error_refuses_outside():
    g = _row()
    rho = funnel.performance(0.0, 1.0, 0.05, 1.5)[0]
    assert not funnel.funnel_error(1.3 * rho + 1e-9, 0.0, 0.0, 0.0, g)[4]
    assert not funnel.funnel_error(-0.8 * rho - 1e-9, 0.0, 0.0, 0.0, g)[4]
    assert funnel.funnel_error(1.29 * rho, 0.0, 0.0, 0.0, g)[4]


def test_surface_coefficient_is_the_derivative_of_the_surface_term():
    """s = lam' + g(lam) q(lam) and s' = lam'' + K lam', so K = d(g q)/d lam."""
    g = _row()
    h = 1e-6
    for lam in (-1.7, -0.2, 0.05, 0.9):
        _, k = surface(lam, 0.0, g)
        gq = lambda v: surface(v, 0.0, g)[0]  # noqa: E731 - s with lam' = 0 is g q
        assert k == pytest.approx((gq(lam + h) - gq(lam - h)) / (2 * h), rel=1e-6, abs=1e-6)
    # at lam = 0, |lam|^(a-1) -> 0 (no singularity for 1 < a < 2): K = g(0) c3
    assert surface(0.0, 0.0, g)[1] == pytest.approx((1 + 0.5 * math.log(1.2)) * 2.0)


def test_linear_surface_is_the_special_case():
    g = _row(c1=0.0, c4=0.0, c3=3.0)
    s, k = surface(0.4, -0.1, g)
    assert s == pytest.approx(-0.1 + 3.0 * 0.4) and k == pytest.approx(3.0)


def test_cosh_terms_are_stable():
    """ln(c cosh x) and tanh x from m = e^(-2|x|) - 1, also where cosh x itself overflows."""
    for x in (0.3, -1.7):
        lc, th = cosh_terms(x, 1.2, math.expm1(-2.0 * abs(x)))
        assert lc == pytest.approx(math.log(1.2 * math.cosh(x))) and th == pytest.approx(math.tanh(x))
    lc, th = cosh_terms(-800.0, 1.0, math.expm1(-1600.0))
    assert lc == pytest.approx(800.0 - math.log(2.0)) and th == -1.0


@pytest.mark.parametrize("lobs", [5.0, 20.0])
def test_observer_converges_at_its_gain_rate(lobs):
    """On a double integrator x2' = f + G u + d the estimate error decays as exp(-L t); stepped by
    Euler, exactly as (1 - L dt)^n."""
    dt, d, f, gu = 1e-4, 1.7, -0.4, 0.9
    x2, z = 0.0, 0.0
    t_check = 3.0 / lobs
    n = int(round(t_check / dt))
    for _ in range(n):
        z += dt * observer.state_rate(z, x2, f, gu, lobs)
        x2 += dt * (f + gu + d)
    err = d - observer.estimate(z, x2, lobs)
    assert err == pytest.approx(d * (1.0 - lobs * dt) ** n, rel=1e-9)
    assert err == pytest.approx(d * math.exp(-lobs * t_check), rel=5e-3)


def test_observer_tracks_a_sinusoid_with_the_predicted_lag():
    """For d = A sin(w t), d_tilde' = d' - L d_tilde: steady amplitude A w / sqrt(L^2 + w^2)."""
    dt, amp, w, lobs = 1e-4, 1.0, 2.0, 10.0
    x2, z, t, worst = 0.0, 0.0, 0.0, 0.0
    while t < 8.0:
        d = amp * math.sin(w * t)
        if t > 5.0:
            worst = max(worst, abs(d - observer.estimate(z, x2, lobs)))
        z += dt * observer.state_rate(z, x2, 0.0, 0.0, lobs)
        x2 += dt * d
        t += dt
    assert worst == pytest.approx(amp * w / math.hypot(lobs, w), rel=1e-2)


def test_an_infinite_lateral_command_is_brought_to_the_tilt_bound():
    phi_d, theta_d, u1, limited = extract(math.inf, 0.0, 10.0, 0.0, 0.1, math.tan(0.6))
    assert limited and math.isfinite(u1)
    assert math.acos(math.cos(phi_d) * math.cos(theta_d)) == pytest.approx(0.6) and theta_d > 0 and phi_d == 0.0


def _law_row(*values):
    g = np.zeros(N_GAIN)
    g[G_R0 : G_R0 + len(values)] = values
    return g


def test_capped_exponential_super_twisting_by_hand():
    """k = 2, kp1 = 3, kp2 = 0.5, beta = 1, kappa_max = 2: below the cap (|s| = 0.09, e^0.3 < 2) the paper's
    law; above it (|s| = 4, e^2 > 2) the classic one with k1 = kp1 k kappa_max, k2 = kp2 k^2 kappa_max^2."""
    g = _law_row(2.0, 3.0, 0.5, 1.0, 2.0)
    s_dot, z_dot, ok = reaching.capped_exponential_super_twisting(0.09, 0.0, g, 0.1)
    assert ok and s_dot == pytest.approx(-3 * 2 * math.exp(0.3) * 0.3 + 0.1, rel=1e-14)
    assert z_dot == pytest.approx(-0.5 * 4 * math.exp(0.6) * 1.3, rel=1e-14)
    s_dot, z_dot, ok = reaching.capped_exponential_super_twisting(-4.0, 0.0, g, 0.1)
    assert ok and s_dot == pytest.approx(24.0 + 0.1, rel=1e-14) and z_dot == pytest.approx(8.0, rel=1e-14)
    # far beyond where the uncapped law gives up (its exponential about to overflow) it goes on
    assert reaching.exponential_super_twisting(1e6, 0.0, g, 0.0)[2] is False
    s_dot, z_dot, ok = reaching.capped_exponential_super_twisting(1e6, 0.0, g, 0.0)
    assert ok and s_dot == pytest.approx(-12.0 * 1e3) and z_dot == pytest.approx(-8.0)


@given(s=st.floats(-0.99, 0.99), z=st.floats(-5.0, 5.0))
def test_the_capped_law_below_its_cap_is_the_seed_law_bit_for_bit(s, z):
    g = _law_row(1.3, 2.1, 0.7, 1.0, math.e)  # the cap is reached at |s| = 1
    assert reaching.capped_exponential_super_twisting(s, 0.0, g, z) == reaching.exponential_super_twisting(s, 0.0, g, z)


def test_generalized_super_twisting_by_hand():
    """k1 = 2, k2 = 3, beta = 0.5, s = 0.25: phi1 = 0.5 + 0.125, phi2 = 0.5 + 1.5 0.5 0.5 + 0.25 0.25."""
    g = _law_row(2.0, 3.0, 0.5)
    s_dot, z_dot, ok = reaching.generalized_super_twisting(0.25, 0.0, g, 0.4)
    assert ok and s_dot == pytest.approx(-2.0 * 0.625 + 0.4, rel=1e-15) and z_dot == pytest.approx(-3.0 * 0.9375)
    assert reaching.generalized_super_twisting(-0.25, 0.0, g, 0.0)[:2] == pytest.approx((1.25, 2.8125))


@given(s=st.floats(1e-3, 50.0), beta=st.floats(0.0, 5.0))
def test_gsta_phi2_is_phi1_prime_times_phi1(s, beta):
    """Moreno's pair: phi2 = phi1'(s) phi1(s), checked against a central difference of phi1."""
    g = _law_row(1.0, 1.0, beta)
    phi1 = lambda v: -reaching.generalized_super_twisting(v, 0.0, g, 0.0)[0]  # noqa: E731 - k1 = 1, z = 0
    h = 1e-6 * s
    phi2 = -reaching.generalized_super_twisting(s, 0.0, g, 0.0)[1]
    assert phi2 == pytest.approx((phi1(s + h) - phi1(s - h)) / (2 * h) * phi1(s), rel=1e-6)


def test_the_clipped_transform_holds_the_gain_and_is_smooth_at_the_clip():
    """Beyond clip delta (here 0.8 of delta- = 1.3 and of delta+ = 0.8) lambda continues linearly in alpha:
    r stays the one at the clip, lambda, lam' and r are continuous there, and lam' and lam'' match finite
    differences along a trajectory that crosses it; without the clip nothing changes."""
    clip, rho = 0.8, (0.5, -0.2, 0.1)
    g0, g = _row(), _row()
    g[G_CLIP] = clip
    edge = clip * 1.3 * rho[0]
    below = funnel.funnel_error_at(edge * (1 - 1e-9), 0.3, 0.1, rho, g)
    above = funnel.funnel_error_at(edge * (1 + 1e-9), 0.3, 0.1, rho, g)
    assert below[:3] == pytest.approx(above[:3], rel=1e-7)  # lambda is C1 in alpha; F holds lambda's
    # curvature h'(alpha) alpha'^2 / 2, which the linear continuation does not have: F jumps at the clip
    r_clip = above[2]
    for share in (0.85, 0.95, 0.999):
        e = share * 1.3 * rho[0]
        out = funnel.funnel_error_at(e, 0.3, 0.1, rho, g)
        assert out[4] and out[2] == r_clip and out[2] < funnel.funnel_error_at(e, 0.3, 0.1, rho, g0)[2]
        assert out[5] == pytest.approx(math.expm1(-2 * abs(out[0])))
    assert not funnel.funnel_error_at(1.3 * rho[0] * (1 + 1e-9), 0.0, 0.0, rho, g)[4]  # out of the funnel: out
    for e in (-0.3 * rho[0], 0.2 * rho[0], 0.7 * rho[0]):  # inside the clip: the unclipped transform itself
        assert funnel.funnel_error_at(e, 0.3, 0.1, rho, g) == funnel.funnel_error_at(e, 0.3, 0.1, rho, g0)

    def derivs(t):  # alpha = e / rho: -0.51 at t = 0.35, past the clip -0.8 delta+ = -0.64 at 0.45 and 0.48
        return -0.1 - 0.6 * t, -0.6, 0.0

    h = 1e-6
    for t in (0.35, 0.45, 0.48):
        e, ed, edd = derivs(t)
        lam, lam_dot, r, big_f, inside, _ = funnel.funnel_error(e, ed, 0.2, t, g)
        assert inside
        lam_p = funnel.funnel_error(*derivs(t + h)[:2], 0.2, t + h, g)
        lam_m = funnel.funnel_error(*derivs(t - h)[:2], 0.2, t - h, g)
        assert lam_dot == pytest.approx((lam_p[0] - lam_m[0]) / (2 * h), rel=1e-6)
        assert r * (edd + 0.2) + big_f == pytest.approx((lam_p[1] - lam_m[1]) / (2 * h), rel=1e-5)
