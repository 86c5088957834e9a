"""Tests that catch wrong physics: every member of a kind held alike to an oracle written here, never to
a figure of the code under test.

- every reference: its rates and accelerations (yaw's too) against finite differences of its position,
  and its position against the formula its record documents, at random times and parameters;
- every disturbance: its value against its documented formula, every parameter changing it, every
  channel's row reaching that channel (recorded, and in the plant's motion) and no other;
- every measurement-noise slot alone: it changes the measured state on its channels only, with the
  standard deviation asked for, in the units and in whole runs (compiled and stepped);
- the observers under saturation: step by step, z' = -L z - L (L x2 + f + G u) with the input the
  rotors realised, not the one commanded, and d_hat = z + L x2;
- derivatives: the funnels' rho', rho''; the command filter against its exact step response; the paper
  plant's RK4 step against an independent derivative of the paper's equations, and its fourth order;
- limits: every sanity limit of the monitor at and beyond its bound; an infinite lateral command.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

import quadtrack
from quadtrack.config import Config, build_spec
from quadtrack.control import cascade, command_filter
from quadtrack.control.cascade_slots import CS_ZOBS, G_KAPPA, G_LOBS, G_RHO0, G_RHOINF, N_GAIN
from quadtrack.core.angle_sum import add_angle
from quadtrack.core.layout import (
    DG_DHAT,
    DG_SATURATED,
    DG_U,
    MS_OMEGA,
    MS_R,
    MS_VEL,
    N_DIST,
    N_MEAS,
    N_NOISE,
    N_OBSERVABLE,
    N_REF,
    P_ARM,
    P_FMAX,
    P_GRAV,
    P_IX,
    P_IY,
    P_IZ,
    P_KYAW,
    P_MASS,
    RP_LOG_AMPLITUDE,
    RP_LOG_SPEED,
    ST_NONFINITE,
    ST_OK,
    ST_STATE_LIMIT,
    STATE_NAMES,
)
from quadtrack.model import attitude
from quadtrack.model.plants import N_PLANT_STATE
from quadtrack.scenario.disturbances import SERIES_D, SERIES_N, SERIES_T
from quadtrack.simulation import entry, registry
from quadtrack.simulation.monitor import POSITION_LIMIT, RATE_LIMIT, TILT_LIMIT, VELOCITY_LIMIT
from quadtrack.simulation.run import SimSettings, simulate_batch
from quadtrack.simulation.stepped import fly

REFERENCES = registry.table("reference").pieces
DISTURBANCES = registry.table("disturbance").pieces


def _draw(rng, parameter, spread=2.0):
    """A random value inside the parameter's range (within ``spread`` of its bound or of 0)."""
    lo = parameter.ge if parameter.ge is not None else parameter.gt
    hi = parameter.le if parameter.le is not None else parameter.lt
    if lo is None and hi is None:
        return rng.uniform(-spread, spread)
    if hi is None:
        return lo + rng.uniform(0.01, spread)
    if lo is None:
        return hi - rng.uniform(0.01, spread)
    return rng.uniform(lo, hi)


def _params(piece, rng, size):
    p = np.zeros(size)
    p[: len(piece.parameters)] = [_draw(rng, q) for q in piece.parameters]
    return p


# --- references ----------------------------------------------------------------------------------

# x, y, z, psi of each reference as its record documents it (the oracle; a new reference needs one)
POSITIONS = {
    "paper": lambda t, p: (math.sin(math.pi * t / 5), math.cos(math.pi * t / 10) - 1, t + 0.5, 0.0),
    "hover": lambda t, p: (p[0], p[1], p[2], p[3]),
    "circle": lambda t, p: (p[2] + p[0] * math.cos(p[1] * t), p[3] + p[0] * math.sin(p[1] * t), p[4] + p[5] * t, p[6]),
    "figure_eight": lambda t, p: (p[3] + p[0] * math.sin(p[2] * t), p[4] + p[1] * math.sin(2 * p[2] * t), p[5], p[6]),
}


def _reference(code, t, p):
    out = np.full((4, 3), np.nan)  # a reference writes every entry
    entry.reference_at(code, t, p, out)
    return out


def test_every_reference_has_its_documented_position():
    assert set(POSITIONS) == {piece.name for piece in REFERENCES}


@pytest.mark.parametrize("piece", REFERENCES, ids=lambda p: p.name)
def test_every_reference_position_is_its_documented_formula(piece):
    rng = np.random.default_rng(10 + piece.code)
    for _ in range(20):
        p, t = _params(piece, rng, N_REF), rng.uniform(0.0, 30.0)
        np.testing.assert_allclose(
            _reference(piece.code, t, p)[:, 0], POSITIONS[piece.name](t, p), rtol=1e-12, atol=1e-12
        )


@pytest.mark.parametrize("piece", REFERENCES, ids=lambda p: p.name)
def test_every_reference_rate_and_acceleration_match_finite_differences(piece):
    """Central differences, h = 1e-4 s: truncation below 1e-6 for the rates drawn (|omega| <= 2 rad/s)."""
    rng, h = np.random.default_rng(piece.code), 1e-4
    for _ in range(20):
        p, t = _params(piece, rng, N_REF), rng.uniform(0.0, 30.0)
        now, ahead, behind = (_reference(piece.code, s, p) for s in (t, t + h, t - h))
        np.testing.assert_allclose(now[:, 1], (ahead[:, 0] - behind[:, 0]) / (2 * h), rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(now[:, 2], (ahead[:, 1] - behind[:, 1]) / (2 * h), rtol=1e-6, atol=1e-6)


def _scaled(p, amplitude, speed):
    q = p.copy()
    q[RP_LOG_AMPLITUDE], q[RP_LOG_SPEED] = math.log(amplitude), math.log(speed)
    return q


@pytest.mark.parametrize("piece", REFERENCES, ids=lambda p: p.name)
def test_every_reference_scaled_is_its_start_plus_the_scaled_excursion_on_the_scaled_clock(piece):
    """r_A,k(t) = r(0) + A (r(k t) - r(0)) with the documented positions; the start does not move."""
    rng = np.random.default_rng(30 + piece.code)
    for _ in range(20):
        p, t = _params(piece, rng, N_REF), rng.uniform(0.0, 30.0)
        a, k = rng.uniform(0.3, 2.0), rng.uniform(0.3, 2.0)
        r0, rk = np.array(POSITIONS[piece.name](0.0, p)), np.array(POSITIONS[piece.name](k * t, p))
        q = _scaled(p, a, k)
        np.testing.assert_allclose(_reference(piece.code, t, q)[:, 0], r0 + a * (rk - r0), rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(_reference(piece.code, 0.0, q)[:, 0], r0)


@pytest.mark.parametrize("piece", REFERENCES, ids=lambda p: p.name)
def test_every_reference_scaled_has_its_rate_and_acceleration_by_finite_differences(piece):
    """Central differences, h = 1e-4 s, of the scaled reference (A, k up to 2: truncation below 1e-5)."""
    rng, h = np.random.default_rng(40 + piece.code), 1e-4
    for _ in range(20):
        p, t = _params(piece, rng, N_REF), rng.uniform(0.0, 30.0)
        q = _scaled(p, rng.uniform(0.3, 2.0), rng.uniform(0.3, 2.0))
        now, ahead, behind = (_reference(piece.code, s, q) for s in (t, t + h, t - h))
        np.testing.assert_allclose(now[:, 1], (ahead[:, 0] - behind[:, 0]) / (2 * h), rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(now[:, 2], (ahead[:, 1] - behind[:, 1]) / (2 * h), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("piece", REFERENCES, ids=lambda p: p.name)
def test_every_reference_at_unit_scales_is_the_kind_s_own_bit_for_bit(piece):
    rng = np.random.default_rng(50 + piece.code)
    for _ in range(5):
        p, t = _params(piece, rng, N_REF), rng.uniform(0.0, 30.0)
        own = np.full((4, 3), np.nan)
        piece.function(t, p, own)
        np.testing.assert_array_equal(_reference(piece.code, t, _scaled(p, 1.0, 1.0)), own)


# --- disturbances ----------------------------------------------------------------------------------


def _chirp(t, amplitude, f0, f1, duration, t_on):
    tau = t - t_on
    if not 0.0 <= tau <= duration:
        return 0.0
    return amplitude * math.sin(2 * math.pi * (f0 * tau + (f1 - f0) * tau**2 / (2 * duration)))


def _series(t, row):
    n = int(row[SERIES_N])
    return row[0] * np.interp(t - row[1], row[SERIES_T : SERIES_T + n], row[SERIES_D : SERIES_D + n])


# each kind's value of a channel's row as its record documents it (the oracle; a new kind needs one)
FORMULAS = {
    "harmonic": lambda t, r: (
        0.0
        if t < r[6]
        else (r[0] * math.sin(r[2] * t + r[3]) + r[1] * math.cos(r[2] * t + r[3]) * math.exp(-r[4] * t) + r[5])
    ),
    "step": lambda t, r: 0.0 if t < r[1] or (r[2] > 0.0 and t >= r[2]) else r[0],
    "chirp": lambda t, r: _chirp(t, *r[:5]),
    "series": _series,
}
SHIFTED = {"chirp", "series"}
"""The kinds whose t_on shifts their own clock (a later onset changes every later value)."""
HELD = {"series"}
"""The kinds that hold a value before their onset instead of giving zero."""


def _samples(rng, row):
    """A time series' samples in the rest of its row: 2 to 20 of them, t strictly increasing."""
    n = int(rng.integers(2, 21))
    row[SERIES_N] = n
    row[SERIES_T : SERIES_T + n] = np.cumsum(rng.uniform(0.05, 0.8, n)) - 1.0
    row[SERIES_D : SERIES_D + n] = rng.normal(size=n)
    return row


ROW_TAILS = {"series": _samples}
"""The kinds whose row holds more than their parameters, and how a random row's rest is drawn."""


def _disturbance_row(piece, rng):
    row = _params(piece, rng, N_DIST)
    return ROW_TAILS[piece.name](rng, row) if piece.name in ROW_TAILS else row


BASE_ROWS = {
    "harmonic": [1.0, 0.5, 1.3, 0.4, 0.2, 0.3, 0.0],
    "step": [1.0, 0.0, 0.0],
    "chirp": [1.0, 0.5, 1.3, 10.0, 0.0],
    "series": [1.0, 0.0, 5, 0.0, 1.5, 3.0, 4.5, 7.0],
}
"""A channel's row of each kind, on from t = 0 to past t = 6 (the series' values follow at SERIES_D)."""


def _base_row(piece) -> np.ndarray:
    row = np.zeros(N_DIST)
    row[: len(BASE_ROWS[piece.name])] = BASE_ROWS[piece.name]
    if piece.name == "series":
        row[SERIES_D : SERIES_D + 5] = (0.2, 1.0, -0.5, 0.8, 0.1)
    return row


def _disturbances(code, t, rows):
    out = np.full(6, np.nan)
    entry.disturbance_at(code, t, rows, out)
    return out


def test_every_disturbance_has_its_documented_formula():
    assert set(FORMULAS) == set(BASE_ROWS) == {piece.name for piece in DISTURBANCES}


@pytest.mark.parametrize("piece", DISTURBANCES, ids=lambda p: p.name)
def test_every_channel_gets_its_own_row_by_the_formula(piece):
    """Six different rows, two of them repeated (the kernel evaluates a repeated row once), at random
    times, at the onset itself and before it."""
    rng = np.random.default_rng(20 + piece.code)
    for _ in range(20):
        rows = np.array([_disturbance_row(piece, rng) for _ in range(6)])
        rows[4], rows[5] = rows[1], rows[3]
        t_on = rows[:, piece.names.index("t_on")] if "t_on" in piece.names else np.zeros(6)
        for t in (rng.uniform(0.0, 5.0), t_on[0], max(t_on[2] - 1e-9, 0.0)):
            expected = [FORMULAS[piece.name](t, row) for row in rows]
            np.testing.assert_allclose(_disturbances(piece.code, t, rows), expected, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize(
    "parameter", [(p, q) for p in DISTURBANCES for q in p.parameters], ids=lambda pq: f"{pq[0].name}-{pq[1].name}"
)
def test_every_disturbance_parameter_has_its_effect(parameter):
    """Changed alone, the parameter changes the disturbance at almost every time after the onset (every
    time but isolated zero crossings): no parameter is read from a wrong slot or ignored."""
    piece, q = parameter
    rng = np.random.default_rng(30 + piece.parameters.index(q))
    slot = piece.names.index(q.name)
    base = np.array([_base_row(piece)] * 6)
    changed = base.copy()
    changed[:, slot] += 0.7
    times = rng.uniform(1.0, 6.0, 50)  # after both onsets (t_on 0 and 0.7)
    differ = [_disturbances(piece.code, t, base)[0] != _disturbances(piece.code, t, changed)[0] for t in times]
    assert all(differ) if q.name != "t_on" or piece.name in SHIFTED else not any(differ)
    if q.name == "t_on" and piece.name not in HELD:  # between the two onsets only the first row acts
        t = 0.5
        assert _disturbances(piece.code, t, base)[0] != 0.0 and _disturbances(piece.code, t, changed)[0] == 0.0


@pytest.mark.parametrize("channel", range(6))
def test_a_disturbed_channel_is_felt_on_that_channel_only(channel):
    """Rotors at a quarter of the weight each, level: a constant offset d on one channel alone gives that
    channel's rate d t (RK4 is exact for a constant acceleration) and leaves every other rate and
    velocity at 0 (those of x, y, z too when the channel is one of them)."""
    name = STATE_NAMES[channel]
    cfg = Config(
        disturbance={"kind": "harmonic", "channels": [name], "offset": 0.37},
        initial={"attitude": (0.0, 0.0, 0.0)},
        simulation={"duration": 0.1},
    )
    plant = quadtrack.Plant(cfg)
    plant.reset()
    hover = np.full(4, 0.25 * 2.0 * 9.8)
    for _ in range(100):
        meas = plant.step(hover)
    expected = np.zeros(6)
    expected[channel] = 0.37 * plant.t
    rates = meas[MS_VEL : MS_VEL + 6]
    mine = slice(0, 6) if channel < 3 else slice(3, 6)
    np.testing.assert_allclose(rates[mine], expected[mine], rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(plant.disturbance, np.where(np.arange(6) == channel, 0.37, 0.0))


def test_the_recorded_disturbances_are_every_channel_s_own():
    rng = np.random.default_rng(5)
    spec = build_spec(Config(simulation={"duration": 0.2}))
    piece = DISTURBANCES[0]
    rows = np.array([_params(piece, rng, N_DIST) for _ in range(6)]) * 0.1
    rows[:, piece.names.index("t_on")] = (0.0, 0.0305, 0.0605, 0.0905, 0.1205, 0.1505)  # off the time grid
    s = simulate_batch([replace(spec, dist=rows)], SimSettings(duration=0.2), record=(0,)).series(0)
    for c, name in enumerate(("x", "y", "z", "phi", "theta", "psi")):
        expected = [FORMULAS[piece.name](t, rows[c]) for t in s["t"]]
        np.testing.assert_allclose(s[f"d_{name}"], expected, rtol=1e-12, atol=1e-15)


# --- measurement noise -----------------------------------------------------------------------------

# the measurement slots derived from each observable beside itself (the paper's plant's measurement)
DERIVED = {
    3: range(MS_R, MS_R + 9),
    4: range(MS_R, MS_R + 9),
    5: range(MS_R, MS_R + 9),
    9: (MS_OMEGA,),
    10: (MS_OMEGA + 1,),
    11: (MS_OMEGA + 2,),
}
HISTORY = np.zeros((1, N_OBSERVABLE))  # the sensors' history without a delay
MOVING = quadtrack.measurement(
    position=(0.3, -0.4, 1.2), attitude=(0.1, -0.2, 0.6), velocity=(0.5, 0.2, -0.1), rates=(0.3, -0.1, 0.2)
)


@pytest.mark.parametrize("slot", range(N_NOISE), ids=lambda i: STATE_NAMES[i])
def test_every_noise_slot_alone_moves_its_channel_only(slot):
    sigma = np.zeros(N_NOISE)
    sigma[slot] = 0.01
    allowed = {slot, *DERIVED.get(slot, ())}
    out = np.full(N_MEAS, np.nan)  # every slot is written
    for k in range(50):
        entry.sensed_measurement(0, MOVING, sigma, 12345, k, 0, HISTORY, out)
        moved = set(np.flatnonzero(out != MOVING))
        assert slot in moved and moved <= allowed, (k, moved)
        np.testing.assert_allclose(out, quadtrack.measurement(out[0:3], out[3:6], out[6:9], out[9:12]), atol=1e-15)


def test_every_noise_slot_has_its_deviation_and_is_uncorrelated_with_the_others():
    """1500 steps of every slot at its own deviation: each slot's noise over its deviation has mean 0 and
    standard deviation 1 (within 4.5 and 5 standard errors), and no two slots, nor a slot and the step
    before, are correlated beyond 4.6 standard errors."""
    sigma, out, zero = 0.01 * np.arange(1, N_NOISE + 1), np.zeros(N_MEAS), np.zeros(N_MEAS)
    n = []
    for k in range(1500):
        entry.sensed_measurement(0, zero, sigma, 99, k, 0, HISTORY, out)
        n.append(out[:N_OBSERVABLE] / sigma)
    n = np.array(n)
    assert np.all(np.abs(n.mean(axis=0)) < 0.12) and np.all(np.abs(n.std(axis=0) - 1.0) < 0.1)
    c = np.corrcoef(np.column_stack([n, np.roll(n, 1, axis=0)]).T)
    assert np.max(np.abs(c - np.eye(2 * N_OBSERVABLE))[:N_OBSERVABLE]) < 0.12


def _noise_runs(duration):
    cfg = Config(disturbance={"kind": "paper"}, simulation={"duration": duration})
    spec = build_spec(cfg)
    noisy = []
    for slot in range(N_NOISE):
        sigma = np.zeros(N_NOISE)
        sigma[slot] = 1e-3
        noisy.append(replace(spec, noise=sigma, seed=11))
    return cfg, spec, noisy


def test_every_noise_slot_alone_reaches_the_compiled_controller():
    """A run with one noise slot alone flies differently from the noise-free run, and a zero deviation
    under any seed flies it bit for bit."""
    cfg, spec, noisy = _noise_runs(0.05)
    result = simulate_batch([spec, replace(spec, seed=11), *noisy], cfg.simulation.settings())
    assert np.array_equal(result.metrics[0], result.metrics[1], equal_nan=True)
    for i in range(N_NOISE):
        assert not np.array_equal(result.metrics[2 + i], result.metrics[0], equal_nan=True), STATE_NAMES[i]


class _Seeing:
    """The configured controller, keeping the measurements it is handed."""

    def __init__(self, cfg):
        self.inner, self.seen = quadtrack.Controller(cfg), []

    def reset(self, measurement, t):
        self.inner.reset(measurement, t)

    def step(self, t, measurement, reference):
        self.seen.append(np.array(measurement))
        return self.inner.step(t, measurement, reference)


def test_every_noise_slot_alone_reaches_a_stepped_controller_on_its_channel():
    cfg, _, noisy = _noise_runs(0.05)
    for i, spec in enumerate(noisy):
        own = _Seeing(cfg)
        run = fly(spec, cfg.simulation.settings(), own)
        true = np.column_stack([run.series(0)[n] for n in STATE_NAMES])
        error = np.array(own.seen)[:, :N_OBSERVABLE] - true
        assert np.count_nonzero(error[:, i]) == len(error) and np.count_nonzero(np.delete(error, i, axis=1)) == 0
        assert 0.5e-3 < np.std(error[:, i]) < 2e-3


# --- the observers see the realised input ------------------------------------------------------------


def _drift(rates, p):
    """The paper's model's drift f of the six channels (controller-math section 1) at the Euler ``rates``."""
    ix, iy, iz = p[P_IX], p[P_IY], p[P_IZ]
    dphi, dtheta, dpsi = rates
    return np.array(
        [
            0.0,
            0.0,
            -p[P_GRAV],
            (iy - iz) / ix * dtheta * dpsi,
            (iz - ix) / iy * dphi * dpsi,
            (ix - iy) / iz * dphi * dtheta,
        ]
    )


def _input_term(meas, u, p):
    """G u of the six channels: U1/m along the thrust axis (the third column of R), U2..U4 over the inertias."""
    axis = meas[MS_R : MS_R + 9].reshape(3, 3)[:, 2]
    return np.concatenate([u[0] / p[P_MASS] * axis, u[1:] / p[[P_IX, P_IY, P_IZ]]])


def _allocated(f, arm, kyaw):
    """U = A F of the paper's rotor equations."""
    return np.array([f.sum(), (f[3] - f[1]) * arm, (f[2] - f[0]) * arm, (f[3] + f[1] - f[0] - f[2]) * kyaw])


def test_the_observers_integrate_the_input_the_rotors_realised():
    """Rotors limited to 5.5 N (hover takes 4.9 N each) on the disturbed paper run: the controller clips its
    commands on hundreds of steps, and at every step each observer moves by its equation with the realised
    U, which differs from the commanded U enough to tell them apart."""
    cfg = Config(disturbance={"kind": "paper"}, plant={"rotor_max": 5.5}, simulation={"duration": 1.0})
    spec = build_spec(cfg)
    p, dt, lobs = spec.model, cfg.simulation.dt, cascade.gain_rows(spec.params)[:, G_LOBS]
    assert np.all(lobs > 0)
    plant, reference, controller = quadtrack.Plant(cfg), quadtrack.Reference(cfg), quadtrack.Controller(cfg)
    meas = plant.reset()
    controller.reset(meas)
    apart = saturated = 0
    for _ in range(round(cfg.simulation.duration / dt)):
        z = controller.state[CS_ZOBS : CS_ZOBS + 6].copy()
        f_cmd = controller.step(plant.t, meas, reference(plant.t))
        if controller.status != ST_OK:
            break
        x2 = meas[MS_VEL : MS_VEL + 6]
        np.testing.assert_allclose(controller.diagnostics[DG_DHAT : DG_DHAT + 6], z + lobs * x2, rtol=1e-12, atol=1e-12)
        after = plant.step(f_cmd)
        assert np.all(plant.thrusts <= spec.plant[P_FMAX])
        f = _drift(meas[MS_VEL + 3 : MS_VEL + 6], p)
        # the controller returns the thrusts within its belief's limits, the plant's here: A f_cmd is the
        # realised U, and the U it commanded is its diagnostic
        np.testing.assert_allclose(_allocated(f_cmd, p[P_ARM], p[P_KYAW]), plant.inputs, rtol=1e-12, atol=1e-12)
        u_cmd = controller.diagnostics[DG_U : DG_U + 4]
        saturated += controller.diagnostics[DG_SATURATED] == 1.0
        realised = z + dt * (-lobs * z - lobs * (lobs * x2 + f + _input_term(meas, plant.inputs, p)))
        commanded = z + dt * (-lobs * z - lobs * (lobs * x2 + f + _input_term(meas, u_cmd, p)))
        np.testing.assert_allclose(controller.state[CS_ZOBS : CS_ZOBS + 6], realised, rtol=1e-11, atol=1e-9)
        apart += np.max(np.abs(commanded - realised)) > 1e-6
        meas = after
    assert apart > 200 and saturated >= apart


# --- derivatives of the core ------------------------------------------------------------------------


def test_every_channel_s_funnel_and_its_derivatives():
    """Channels of different and of repeated rates kappa (the controller evaluates a shared decay once):
    rho against the funnel's formula, rho' and rho'' against finite differences."""
    rng = np.random.default_rng(3)
    gains = np.zeros((6, N_GAIN))
    gains[:, G_RHO0] = rng.uniform(0.5, 2.0, 6)
    gains[:, G_RHOINF] = rng.uniform(0.01, 0.2, 6)
    gains[:, G_KAPPA] = (1.5, 1.5, 0.7, 2.2, 2.2, 1.5)
    out, ahead, behind = (np.full((6, 3), np.nan) for _ in range(3))
    h = 1e-5
    for t in rng.uniform(0.0, 4.0, 10):
        for at, arr in ((t, out), (t + h, ahead), (t - h, behind)):
            entry.funnel_bounds(at, gains, arr)
        rho0, rhoinf, kappa = gains[:, G_RHO0], gains[:, G_RHOINF], gains[:, G_KAPPA]
        np.testing.assert_allclose(out[:, 0], (rho0 - rhoinf) * np.exp(-kappa * t) + rhoinf, rtol=1e-14)
        np.testing.assert_allclose(out[:, 1], (ahead[:, 0] - behind[:, 0]) / (2 * h), rtol=1e-6)
        np.testing.assert_allclose(out[:, 2], (ahead[:, 1] - behind[:, 1]) / (2 * h), rtol=1e-6)


def test_the_command_filter_follows_its_critically_damped_step_response():
    """x'' = wn^2 (cmd - x) - 2 wn x' from rest: x = cmd (1 - (1 + wn t) e^(-wn t)), x' = cmd wn^2 t
    e^(-wn t); semi-implicit Euler is first order, so within a few wn dt of it."""
    wn, dt, cmd = 20.0, 1e-4, 0.3
    x, v = 0.0, 0.0
    for k in range(1, 3001):
        x, v = command_filter.step(x, v, cmd, wn, dt)
        t = k * dt
        assert x == pytest.approx(cmd * (1 - (1 + wn * t) * math.exp(-wn * t)), abs=3 * wn * dt * cmd)
        assert v == pytest.approx(cmd * wn * wn * t * math.exp(-wn * t), abs=3 * wn * dt * cmd * wn)


def _seed_derivative(x, u, d, p):
    """The paper's equations of motion, written independently: ZYX rotation, thrust along the body z axis,
    Euler-rate rotational dynamics with their gyroscopic terms."""
    phi, theta, psi = x[3:6]
    rz = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]])
    ry = np.array([[math.cos(theta), 0, math.sin(theta)], [0, 1, 0], [-math.sin(theta), 0, math.cos(theta)]])
    rx = np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]])
    accel = u[0] / p[P_MASS] * (rz @ ry @ rx)[:, 2] - np.array([0.0, 0.0, p[P_GRAV]]) + d[:3]
    return np.concatenate([x[6:], accel, _drift(x[9:12], p)[3:] + u[1:] / p[[P_IX, P_IY, P_IZ]] + d[3:]])


def _advance(x0, u, dist, p, t, dt, nsub):
    ps, meas, d = np.zeros(N_PLANT_STATE), np.zeros(N_MEAS), np.zeros(6)
    entry.plant_reset(0, x0, ps, meas)
    entry.disturbance_at(0, t, dist, d)
    entry.plant_advance(0, ps, u, t, dt, nsub, p, 0, 0, dist, d, meas)
    return ps[:12].copy()


def _random_plant_case(rng):
    p = build_spec(
        Config(
            plant={
                "mass": rng.uniform(1, 3),
                "ix": rng.uniform(0.002, 0.004),
                "iy": rng.uniform(0.002, 0.004),
                "iz": rng.uniform(0.004, 0.008),
            }
        )
    ).plant
    x0 = np.concatenate(
        [rng.uniform(-1, 1, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(-1, 1, 3), rng.uniform(-2, 2, 3)]
    )
    u = np.array([rng.uniform(10, 30), *rng.uniform(-0.05, 0.05, 3)])
    dist = np.array(
        [
            [
                rng.uniform(-1, 1),
                rng.uniform(-1, 1),
                rng.uniform(0.5, 3),
                rng.uniform(-1, 1),
                rng.uniform(0, 1),
                rng.uniform(-1, 1),
                0.0,
            ]
            for _ in range(6)
        ]
    )
    return p, x0, u, dist


def test_the_seed_plant_s_step_is_the_seed_equations_to_first_order():
    """(x(t + h) - x(t - h)) / 2h of the plant's RK4 step against the paper's equations at x(t)."""
    rng, h = np.random.default_rng(8), 1e-4
    for _ in range(10):
        p, x0, u, dist = _random_plant_case(rng)
        t = rng.uniform(0, 5)
        d = np.zeros(6)
        entry.disturbance_at(0, t, dist, d)
        central = (_advance(x0, u, dist, p, t, h, 1) - _advance(x0, u, dist, p, t, -h, 1)) / (2 * h)
        np.testing.assert_allclose(central, _seed_derivative(x0, u, d, p), rtol=1e-6, atol=1e-6)


def test_the_seed_plant_integrates_to_fourth_order():
    """Over 0.1 s with a time-varying disturbance, halving the step divides the error by about 16."""
    rng = np.random.default_rng(9)
    for _ in range(3):
        p, x0, u, dist = _random_plant_case(rng)
        exact = _advance(x0, u, dist, p, 0.3, 0.1, 256)
        errors = [np.max(np.abs(_advance(x0, u, dist, p, 0.3, 0.1, n) - exact)) for n in (4, 8)]
        assert 12 < errors[0] / errors[1] < 20


@pytest.mark.parametrize("delta", [-0.029, -1e-3, 0.0, 2e-6, 0.012, 0.0299, 0.031, 0.4, -1.7])
def test_the_angle_addition_is_the_sine_and_cosine(delta):
    for angle in (-2.5, -0.3, 0.0, 0.7, 3.0):
        c, s = add_angle(math.cos(angle), math.sin(angle), delta)
        assert c == pytest.approx(math.cos(angle + delta), abs=1e-15)
        assert s == pytest.approx(math.sin(angle + delta), abs=1e-15)


# --- limits -----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "quantity,limit", [("position", POSITION_LIMIT), ("velocity", VELOCITY_LIMIT), ("rates", RATE_LIMIT)]
)
def test_a_state_is_sane_up_to_every_limit_and_diverged_beyond_it(quantity, limit):
    for axis in range(3):
        for sign in (1.0, -1.0):
            value = np.zeros(3)
            value[axis] = sign * limit
            assert entry.monitor_status(quadtrack.measurement(**{quantity: value})) == ST_OK
            value[axis] = sign * limit * (1 + 1e-12)
            assert entry.monitor_status(quadtrack.measurement(**{quantity: value})) == ST_STATE_LIMIT


def test_roll_or_pitch_at_the_tilt_limit_has_diverged_and_every_non_finite_slot_is_caught():
    for axis in range(2):
        for sign in (1.0, -1.0):
            attitude = np.zeros(3)
            attitude[axis] = sign * np.nextafter(TILT_LIMIT, 0.0)
            assert entry.monitor_status(quadtrack.measurement(attitude=attitude)) == ST_OK
            attitude[axis] = sign * TILT_LIMIT
            assert entry.monitor_status(quadtrack.measurement(attitude=attitude)) == ST_STATE_LIMIT
    for slot in range(N_OBSERVABLE):
        meas = quadtrack.measurement()
        meas[slot] = math.nan
        assert entry.monitor_status(meas) == ST_NONFINITE, STATE_NAMES[slot]


def test_an_infinite_lateral_command_keeps_the_direction_of_its_infinite_parts_at_the_tilt_bound():
    for (ux, uy), (ex, ey) in (
        ((math.inf, -math.inf), (1, -1)),
        ((-math.inf, -math.inf), (-1, -1)),
        ((math.inf, 3.0), (1, 0)),
    ):
        phi_d, theta_d, u1, limited = attitude.extract(ux, uy, 10.0, 0.3, 0.1, math.tan(0.6))
        bx, by, bz = attitude.virtual_inputs(u1, phi_d, theta_d, 0.3)
        assert limited and bz == pytest.approx(10.0, rel=1e-12)
        assert math.atan2(by, bx) == pytest.approx(math.atan2(ey, ex), abs=1e-12)
        assert math.hypot(bx, by) == pytest.approx(10.0 * math.tan(0.6), rel=1e-12)
