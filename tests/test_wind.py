"""The wind (model/wind.py) and the air-relative velocity the aerodynamics see (model/rigid_body.py,
model/wrench.py), held to the Dryden model of MIL-F-8785C with numbers worked out by hand here:

- the low-altitude intensities and scale lengths of ``WindConfig`` at 10 m and 100 m;
- the shaping filters' gain and time constants, and Tustin's coefficients against scipy's ``bilinear``;
- the filter's impulse response: its output variance for white noise of intensity pi is sigma^2, its
  autocorrelation at one and two scale lengths that of the continuous spectra (longitudinal
  exp(-V tau / L), lateral (1 - V tau / (2 L)) exp(-V tau / L), zero at tau = 2 L / V);
- the wind of a run: the mean passed through exactly, with or without turbulence, each axis filtered
  from its own draw of its own stream (a reference implementation with scipy's ``lfilter``), axes
  uncorrelated, the sample variance sigma^2;
- the drag of a vehicle in the wind: air-relative velocity v - w, rotated into the body frame, with the
  sign and size -|v_a| c_D v_a, also through the whole plant.
"""

import math

import numpy as np
import pytest
from scipy import signal

import quadtrack
from quadtrack.config import Config, build_spec
from quadtrack.core.counter_rng import normal_quad
from quadtrack.core.layout import MS_VEL, P_AIRSPEED, P_GRAV, P_GUST_LENGTH, P_GUST_SIGMA, P_MASS, P_WIND
from quadtrack.model import dynamics, rigid_body, wind
from quadtrack.model.plants import N_PLANT_STATE
from quadtrack.model.rigid_body_slots import PS_GUST, PS_QUAT, PS_VEL, PS_WIND

AERO_OFF = {"c_d": [0.0, 0.0, 0.0], "k_d": 0.0, "k_z": 0.0, "k_flap": 0.0, "k_h": 0.0}
DRAG = {**AERO_OFF, "c_d": [0.02, 0.05, 0.1]}
"""Parasitic drag alone, different on each body axis, so that a rotation or an axis mixed up shows."""


def _row(plant: dict) -> np.ndarray:
    return build_spec(Config.model_validate({"plant": {"kind": "rigid_body", **plant}})).plant.copy()


def _turbulent(sigma=(2.0, 1.5, 1.0), length=(50.0, 40.0, 30.0), airspeed=10.0, mean=(0.0, 0.0, 0.0)):
    """A parameter row with the Dryden parameters set directly."""
    p = _row({"aero": AERO_OFF})
    p[P_GUST_SIGMA : P_GUST_SIGMA + 3] = sigma
    p[P_GUST_LENGTH : P_GUST_LENGTH + 3] = length
    p[P_AIRSPEED] = airspeed
    p[P_WIND : P_WIND + 3] = mean
    return p


def _winds(p, seed, steps, dt):
    """The wind held over each of ``steps`` control periods (``wind.hold``), (steps, 3), and the state."""
    ps = np.zeros(N_PLANT_STATE)
    out = np.zeros((steps, 3))
    for k in range(steps):
        wind.hold(ps, p, seed, k, dt)
        out[k] = ps[PS_WIND : PS_WIND + 3]
    return out, ps


@pytest.mark.parametrize(
    ("altitude", "w20", "sigma_u", "l_u"),
    [(10.0, 15.0, 2.832944553393723, 67.365951224315), (100.0, 30.0, 4.139931405952336, 262.7941371659983)],
)
def test_the_low_altitude_intensities_and_lengths_are_mil_f_8785c(altitude, w20, sigma_u, l_u):
    """h in feet (10 m = 32.808 ft): sigma_w = 0.1 w20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823
    h)^0.4, L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2; at 10 m, 0.177 + 0.000823 x 32.808 = 0.2040,
    so sigma_u = 1.5 / 0.2040^0.4 = 2.833 m/s and L_u = 32.808 / 0.2040^1.2 ft = 67.37 m."""
    p = _row({"wind": {"w20": w20, "altitude": altitude, "airspeed": 7.0, "mean": [1.0, -2.0, 0.5]}})
    np.testing.assert_allclose(p[P_GUST_SIGMA : P_GUST_SIGMA + 3], [sigma_u, sigma_u, 0.1 * w20], rtol=1e-12)
    np.testing.assert_allclose(p[P_GUST_LENGTH : P_GUST_LENGTH + 3], [l_u, l_u, altitude], rtol=1e-12)
    assert p[P_AIRSPEED] == 7.0
    np.testing.assert_array_equal(p[P_WIND : P_WIND + 3], [1.0, -2.0, 0.5])


def test_the_shaping_filters_are_drydens():
    """sigma = 2 m/s, L = 50 m, V = 10 m/s: K = 2 sqrt(2 x 50 / (pi x 10)) = 3.5682; longitudinal
    c = T = L / V = 5 s; lateral and vertical c = 2 sqrt(3) L / V = 17.3205 s, T = 2 L / V = 10 s."""
    np.testing.assert_allclose(wind.shaping(0, 2.0, 50.0, 10.0), (3.5682482323055424, 5.0, 5.0), rtol=1e-14)
    for axis in (1, 2):
        np.testing.assert_allclose(wind.shaping(axis, 2.0, 50.0, 10.0), (3.5682482323055424, 17.32050807568877, 10.0))


@pytest.mark.parametrize(
    ("k", "c", "tc", "dt"), [(3.0, 5.0, 5.0, 0.02), (1.2, 17.3, 10.0, 0.001), (0.5, 0.1, 0.3, 0.05)]
)
def test_tustins_coefficients_are_scipys_bilinear(k, c, tc, dt):
    """K (1 + c s) / (1 + T s)^2 = K (c s + 1) / (T^2 s^2 + 2 T s + 1) through scipy.signal.bilinear."""
    b, a = signal.bilinear([k * c, k], [tc * tc, 2.0 * tc, 1.0], fs=1.0 / dt)
    b0, b1, b2, a1, a2 = wind.tustin(k, c, tc, dt)
    np.testing.assert_allclose([b0, b1, b2], b / a[0], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose([1.0, a1, a2], a / a[0], rtol=1e-12, atol=1e-15)


def _impulse(axis, sigma, length, airspeed, dt, n):
    """The first n samples of the response of the filter of ``axis`` to a unit sample at step 0."""
    coefficients = wind.tustin(*wind.shaping(axis, sigma, length, airspeed), dt)
    ps, h = np.zeros(N_PLANT_STATE), np.zeros(n)
    for i in range(n):
        h[i] = wind.filter_step(ps, PS_GUST + 2 * axis, coefficients, 1.0 if i == 0 else 0.0)
    return h


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_the_filters_variance_and_correlation_are_the_spectras(axis):
    """White noise of variance pi / dt through the filter (sigma = 2 m/s, L = 50 m, V = 10 m/s, dt =
    20 ms): the output's variance, (pi / dt) sum h_k^2, is sigma^2 = 4 (within 0.5 %); its
    autocorrelation (pi / dt) sum h_k h_(k+n) is the continuous spectra's, sigma^2 exp(-V tau / L)
    longitudinally and sigma^2 (1 - V tau / (4 L)) exp(-V tau / (2 L)) laterally and vertically (the
    2 L form of the module's H): at tau = L / V, 2 L / V and 4 L / V (5, 10, 20 s) 1.4715, 0.5413 and
    0.0733 longitudinally, 1.8196, 0.7358 and 0 across (within 0.01 sigma^2)."""
    sigma, length, airspeed, dt = 2.0, 50.0, 10.0, 0.02
    h = _impulse(axis, sigma, length, airspeed, dt, 20_000)  # 400 s = 40 time constants
    assert abs(h[-1]) < 1e-12 * abs(h).max()  # decayed: the sums below are whole
    variance = math.pi / dt * np.sum(h * h)
    np.testing.assert_allclose(variance, sigma**2, rtol=5e-3)
    lags = np.array([1.0, 2.0, 4.0]) * length / airspeed
    got = [math.pi / dt * np.sum(h[: -round(tau / dt)] * h[round(tau / dt) :]) for tau in lags]
    x = airspeed * lags / length
    expected = sigma**2 * (np.exp(-x) if axis == 0 else (1.0 - x / 4.0) * np.exp(-x / 2.0))
    np.testing.assert_allclose(expected, [1.4715, 0.5413, 0.0733] if axis == 0 else [1.8196, 0.7358, 0.0], atol=1e-4)
    np.testing.assert_allclose(got, expected, atol=0.01 * sigma**2)


def test_the_wind_is_the_mean_plus_each_axis_filtered_from_its_own_draws():
    """A reference implementation: wind_i(k) = mean_i + lfilter(b_i, a_i, sqrt(pi / dt) n_i(k)), n_i(k)
    the draw i of ``normal_quad(seed, k, 0, WIND_STREAM)`` and (b_i, a_i) scipy's bilinear transform of
    Dryden's H_i; equal to 1e-9 m/s (the two recurrences round differently) over 3000 periods, for two
    seeds."""
    sigma, length, airspeed, mean, dt = (2.0, 1.5, 1.0), (50.0, 40.0, 30.0), 10.0, (1.0, -2.0, 0.5), 0.02
    p = _turbulent(sigma, length, airspeed, mean)
    steps = 3000
    for seed in (3, 2**40 + 5):
        got, _ = _winds(p, seed, steps, dt)
        draws = np.array([normal_quad(seed, k, 0, wind.WIND_STREAM)[:3] for k in range(steps)])
        for i in range(3):
            tc = length[i] / airspeed * (1.0 if i == 0 else 2.0)
            c = length[i] / airspeed * (1.0 if i == 0 else 2.0 * math.sqrt(3.0))
            k = sigma[i] * math.sqrt(2.0 * length[i] / (math.pi * airspeed))
            b, a = signal.bilinear([k * c, k], [tc * tc, 2.0 * tc, 1.0], fs=1.0 / dt)
            expected = mean[i] + signal.lfilter(b, a, math.sqrt(math.pi / dt) * draws[:, i])
            np.testing.assert_allclose(got[:, i], expected, rtol=0, atol=1e-9)
    assert wind.WIND_STREAM != 0  # the measurement noise's stream (simulation/noise.py) is 0


def test_the_mean_passes_through_exactly_with_and_without_turbulence():
    """The same draws with a mean of (1, -2, 0.5) m/s and without: the winds differ by the mean exactly;
    without turbulence the wind is the mean at every period and the filters' states stay at zero."""
    dt, steps = 0.01, 500
    calm, _ = _winds(_turbulent(), 11, steps, dt)
    windy, _ = _winds(_turbulent(mean=(1.0, -2.0, 0.5)), 11, steps, dt)
    np.testing.assert_allclose(windy - calm, np.tile([1.0, -2.0, 0.5], (steps, 1)), rtol=0, atol=1e-13)
    steady, ps = _winds(_turbulent(sigma=(0.0, 0.0, 0.0), mean=(3.0, 0.0, -1.0)), 11, steps, dt)
    np.testing.assert_array_equal(steady, np.tile([3.0, 0.0, -1.0], (steps, 1)))
    np.testing.assert_array_equal(ps[PS_GUST : PS_GUST + 6], 0.0)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_turbulence_on_one_axis_moves_that_axis_alone(axis):
    sigma = [0.0, 0.0, 0.0]
    sigma[axis] = 1.0
    winds, _ = _winds(_turbulent(sigma=tuple(sigma), mean=(0.5, 0.5, 0.5)), 5, 2000, 0.02)
    others = [i for i in range(3) if i != axis]
    np.testing.assert_array_equal(winds[:, others], 0.5)
    assert np.std(winds[:, axis]) > 0.1


def test_the_sampled_wind_has_sigma_and_independent_axes():
    """sigma = (2, 1.5, 1) m/s, short scale lengths (L = 5, 4, 3 m at V = 10 m/s: correlation times
    under 1 s), 400 s at 10 ms, two seeds: each axis's sample standard deviation is sigma within 5 %,
    the mean within 0.1 m/s of the mean wind, and the axes' correlation coefficients under 0.05
    (one noise shared by two axes would make it about 0.8)."""
    p = _turbulent(sigma=(2.0, 1.5, 1.0), length=(5.0, 4.0, 3.0), airspeed=10.0, mean=(1.0, 0.0, -1.0))
    runs = np.concatenate([_winds(p, seed, 40_000, 0.01)[0][1000:] for seed in (21, 22)])
    np.testing.assert_allclose(runs.std(axis=0), [2.0, 1.5, 1.0], rtol=0.05)
    np.testing.assert_allclose(runs.mean(axis=0), [1.0, 0.0, -1.0], atol=0.1)
    r = np.corrcoef(runs.T)
    assert np.abs(r[np.triu_indices(3, 1)]).max() < 0.05


# --- the air-relative velocity the aerodynamics see --------------------------------------------------


def _acceleration(psi: float, velocity, wind_velocity, aero=DRAG):
    """The world acceleration of the rigid body (rotors stopped, level, yawed by psi) moving at
    ``velocity`` in the wind ``wind_velocity`` (world, m/s), from ``rigid_body.derivative``."""
    p = _row({"aero": aero})
    ps = np.zeros(N_PLANT_STATE)
    ps[PS_QUAT : PS_QUAT + 4] = (math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2))
    ps[PS_VEL : PS_VEL + 3] = velocity
    ps[PS_WIND : PS_WIND + 3] = wind_velocity
    out = np.zeros(N_PLANT_STATE)
    rigid_body.derivative(ps.copy(), (0.0, 0.0, 0.0, 0.0), p, dynamics.rigid_body(p), ps, np.zeros(6), out)
    return out[PS_VEL : PS_VEL + 3] + [0.0, 0.0, p[P_GRAV]], p


def test_a_vehicle_at_rest_is_pushed_downwind_by_its_drag():
    """At rest, not yawed, in a wind of (3, 4, 0) m/s: the air-relative velocity is -(3, 4, 0), |v_a| =
    5 m/s, so the drag is -|v_a| c_D v_a = (5 x 0.02 x 3, 5 x 0.05 x 4, 0) = (0.3, 1.0, 0) N: downwind."""
    a, p = _acceleration(0.0, (0.0, 0.0, 0.0), (3.0, 4.0, 0.0))
    np.testing.assert_allclose(a * p[P_MASS], [0.3, 1.0, 0.0], rtol=1e-12, atol=1e-15)


def test_a_vehicle_moving_with_the_wind_feels_no_drag():
    a, _ = _acceleration(0.7, (2.0, -1.0, 0.5), (2.0, -1.0, 0.5))
    np.testing.assert_array_equal(a, 0.0)
    a, p = _acceleration(0.0, (0.0, 0.0, 2.0), (0.0, 0.0, 0.0))  # climbing at 2 m/s in still air
    np.testing.assert_allclose(a * p[P_MASS], [0.0, 0.0, -2.0 * 0.1 * 2.0], rtol=1e-12, atol=1e-15)


def test_the_air_relative_velocity_is_rotated_into_the_body():
    """Yawed by 90 degrees (body x along world y, body y along world -x), at rest in a wind of 3 m/s
    along world x: the air comes along body +y, so the body-y coefficient 0.05 acts, 9 x 0.05 = 0.45 N
    along world +x (the body-x coefficient would give 0.18 N, a transposed rotation -0.45 N)."""
    a, p = _acceleration(math.pi / 2, (0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    np.testing.assert_allclose(a * p[P_MASS], [0.45, 0.0, 0.0], rtol=1e-12, atol=1e-15)
    a, p = _acceleration(math.pi / 2, (0.0, 2.0, 0.0), (0.0, 0.0, 0.0))  # flying along body x
    np.testing.assert_allclose(a * p[P_MASS], [0.0, -4.0 * 0.02, 0.0], rtol=1e-12, atol=1e-15)


def test_the_whole_plant_drifts_downwind_in_a_mean_wind():
    """The rigid body hovering (hover thrusts, instant rotors) with drag only, 10 ms in a mean wind of
    +4 or -4 m/s along world x against the same in still air: the wind adds dt x 4^2 x 0.02 / m to the
    velocity downwind (within 2 %: the vehicle's own speed takes a little off the air-relative one) and
    nothing across."""
    velocity = {}
    for w in (4.0, 0.0, -4.0):
        plant = quadtrack.Plant(
            {
                "plant": {"kind": "rigid_body", "rotors": {"tau_m": 0.0}, "aero": DRAG, "wind": {"mean": [w, 0, 0]}},
                "initial": {"position": (0.0, 0.0, 1.0), "attitude": (0.0, 0.0, 0.0), "velocity": (0.0, 0.0, 0.0)},
            }
        )
        p = plant._spec.plant
        for _ in range(10):
            meas = plant.step(np.full(4, p[P_MASS] * p[P_GRAV] / 4))
        velocity[w] = meas[MS_VEL : MS_VEL + 2]
    expected = 0.01 * 16.0 * 0.02 / p[P_MASS]
    for w in (4.0, -4.0):
        np.testing.assert_allclose(
            velocity[w] - velocity[0.0], [math.copysign(expected, w), 0.0], rtol=0.02, atol=1e-3 * expected
        )
