"""The rigid-body plant (model/rigid_body.py) and its parts: rotors, aerodynamics, Dryden wind, the
sensors' delay, the vehicle presets."""

import math

import numpy as np
import pytest

import quadtrack
from quadtrack.config import Config, build_spec
from quadtrack.core.layout import (
    MS_EULER,
    MS_OMEGA,
    MS_R,
    N_DIST,
    N_MEAS,
    N_OBSERVABLE,
    N_TRUTH,
    P_AIRSPEED,
    P_ARM,
    P_CD,
    P_EFF,
    P_GUST_LENGTH,
    P_GUST_SIGMA,
    P_KD,
    P_KETA,
    P_KFLAP,
    P_KH,
    P_KYAW,
    P_KZ,
)
from quadtrack.model import rotors, wind
from quadtrack.model.plants import N_PLANT_STATE, PL_PAPER, PL_RIGID_BODY
from quadtrack.model.rigid_body_slots import PS_OMEGA, PS_QUAT, PS_ROTOR, PS_ROTOR_TARGET, PS_WIND
from quadtrack.model.rotation import rotation_from_quaternion
from quadtrack.model.vehicles import VEHICLES
from quadtrack.model.wrench import ROTOR_DIR, ROTOR_X, ROTOR_Y, body_wrench
from quadtrack.simulation import entry
from quadtrack.simulation.run import simulate_batch
from quadtrack.simulation.stepped import fly
from quadtrack.studies.paper import scenario_config

AERO_OFF = {"c_d": [0.0, 0.0, 0.0], "k_d": 0.0, "k_z": 0.0, "k_flap": 0.0, "k_h": 0.0}
IDEAL = {"kind": "rigid_body", "rotors": {"tau_m": 0.0}, "aero": AERO_OFF}
"""The rigid body with instant rotors and no aerodynamics: the paper's model's vehicle as a rigid body."""


def _truth(plant) -> np.ndarray:
    return build_spec(Config.model_validate({"plant": plant})).plant


def _fly_held(code, p, x0, u, steps, dt=1e-3, nsub=1):
    """The measurements of plant ``code`` with the inputs ``u`` held, no disturbance."""
    ps, meas, d, dist = np.zeros(N_PLANT_STATE), np.zeros(N_MEAS), np.zeros(6), np.zeros((6, N_DIST))
    entry.plant_reset(code, x0, ps, meas)
    out = [meas.copy()]
    for k in range(steps):
        entry.plant_advance(code, ps, u, k * dt, dt, nsub, p, 0, 0, dist, d, meas)
        out.append(meas.copy())
    return np.array(out), ps


def test_torque_free_rotation_keeps_its_energy_and_angular_momentum():
    """No rotor turns (U = 0), inertia all different, tumbling at up to 3 rad/s: after 2 s the rotational
    energy omega^T J omega / 2 and the world-frame angular momentum R J omega are those at the start."""
    p = _truth({**IDEAL, "ix": 0.0021, "iy": 0.003, "iz": 0.0036})
    inertia = np.diag(p[2:5])
    x0 = np.zeros(12)
    x0[3:6], x0[9:12] = (0.3, -0.2, 0.5), (3.0, -1.5, 2.0)
    ps = np.zeros(N_PLANT_STATE)
    meas = np.zeros(N_MEAS)
    entry.plant_reset(PL_RIGID_BODY, x0, ps, meas)

    def invariants():
        omega = ps[PS_OMEGA : PS_OMEGA + 3]
        r = np.array(rotation_from_quaternion(*ps[PS_QUAT : PS_QUAT + 4])).reshape(3, 3)
        return 0.5 * omega @ inertia @ omega, r @ inertia @ omega

    e0, h0 = invariants()
    d, dist = np.zeros(6), np.zeros((6, N_DIST))
    for k in range(2000):
        entry.plant_advance(PL_RIGID_BODY, ps, np.zeros(4), k * 1e-3, 1e-3, 2, p, 0, 0, dist, d, meas)
    e1, h1 = invariants()
    assert abs(e1 - e0) < 1e-10 * e0
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-10 * np.linalg.norm(h0))
    assert abs(np.linalg.norm(ps[PS_QUAT : PS_QUAT + 4]) - 1.0) < 1e-15


@pytest.mark.parametrize("axis", [1, 2, 3])
def test_one_axis_alone_follows_the_seed_model(axis):
    """Hover thrust and a torque about one body axis only, held for 1 s from a level start with yaw 0.2
    rad: the rigid body's measurement equals the paper's model's to 1e-10 (the kinematics differ only when
    the axes move together)."""
    p = _truth(IDEAL)
    u = np.array([19.6, 0.0, 0.0, 0.0])
    u[axis] = 2e-4
    x0 = np.zeros(12)
    x0[5] = 0.2
    seed, _ = _fly_held(PL_PAPER, p, x0, u, 1000)
    rigid, _ = _fly_held(PL_RIGID_BODY, p, x0, u, 1000)
    assert np.max(np.abs(seed[-1, 3:6] - x0[3:6])) > 0.01  # it did turn
    np.testing.assert_allclose(rigid, seed, rtol=0, atol=1e-10)


def test_the_rotor_speed_follows_its_lag():
    """A step of the thrust command from hover to 1.5 x hover: each rotor speed is w2 + (w1 - w2)
    exp(-t / tau_m) at every control period."""
    tau = 0.04
    plant = quadtrack.Plant({"plant": {"kind": "rigid_body", "rotors": {"tau_m": tau}, "aero": AERO_OFF}})
    k_eta = plant._spec.plant[P_KETA]
    plant.step(np.full(4, 4.9))
    w1 = math.sqrt(4.9 / k_eta)
    np.testing.assert_allclose(plant.state[PS_ROTOR : PS_ROTOR + 4], w1, rtol=1e-15)
    assert plant.thrusts.tolist() == [4.9] * 4  # rotors at rest start on their first command
    w2 = math.sqrt(7.35 / k_eta)
    for n in range(1, 101):
        plant.step(np.full(4, 7.35))
        # the thrusts given over the step: those of the speeds at its start, n - 1 periods after the command
        given = w2 + (w1 - w2) * math.exp(-(n - 1) * plant.dt / tau)
        np.testing.assert_allclose(plant.thrusts, k_eta * given**2, rtol=1e-13)
        np.testing.assert_allclose(plant.inputs[0], 4 * 7.35, rtol=1e-15)  # the command's U1
        expected = w2 + (w1 - w2) * math.exp(-n * plant.dt / tau)
        np.testing.assert_allclose(plant.state[PS_ROTOR : PS_ROTOR + 4], expected, rtol=1e-13)


@pytest.mark.parametrize("tau", [0.0, 0.015])
def test_the_recorded_rotor_thrusts_are_the_lagging_rotors(tau):
    """A recorded run (the realistic paper vehicle with a weak rotor, PID, the disturbed scenario): each
    rotor's recorded thrust F is eta k_eta w^2 of its speed at the sample, which follows the lag's exact
    solution w(k + 1) = w_s + (w(k) - w_s) exp(-dt / tau_m) towards the speed w_s of the steady thrust
    A^-1 U the recorded U asks (to 1e-12); instant rotors give that steady thrust."""
    from quadtrack.model.allocation import thrusts_from_inputs
    from quadtrack.studies.paper import REALISTIC_PLANT

    plant = {**REALISTIC_PLANT, "rotors": {"tau_m": tau, "efficiency": [0.8, 1.0, 1.0, 1.0]}}
    config = scenario_config("disturbed", "pid", Config.model_validate({"plant": plant}))
    config = config.model_copy(update={"simulation": config.simulation.model_copy(update={"duration": 1.0})})
    spec = build_spec(config)
    s = simulate_batch([spec], config.simulation.settings(), record=(0,)).series(0)
    thrust = np.array([s[f"F{i}"] for i in range(1, 5)]).T  # (n, 4)
    u = np.array([s[f"U{i}"] for i in range(1, 5)]).T
    steady = np.zeros_like(u)
    for k in range(len(u)):
        thrusts_from_inputs(u[k], spec.plant[P_ARM], spec.plant[P_KYAW], steady[k])
    gain = spec.plant[P_EFF : P_EFF + 4] * spec.plant[P_KETA]
    w, w_s = np.sqrt(thrust / gain), np.sqrt(np.maximum(steady, 0.0) / gain)
    kept = math.exp(-config.simulation.dt / tau) if tau > 0 else 0.0
    np.testing.assert_allclose(thrust[0], steady[0], rtol=1e-13)
    np.testing.assert_allclose(w[1:], w_s[:-1] + (w[:-1] - w_s[:-1]) * kept, rtol=1e-12)
    if tau > 0:
        assert np.max(np.abs(thrust - steady)) > 0.1  # the lag shows


def test_the_allocation_round_trips_through_the_rotor_speeds():
    """Commands -> the rotors' thrusts (limits, efficiencies) -> U = A F -> target speeds -> the wrench of
    those speeds without aerodynamics: U1 along body z and (U2, U3, U4) as the moment, to round-off; a
    commanded thrust beyond the speed limit is clipped to k_eta w_max^2."""
    p = _truth({**IDEAL, "rotors": {"efficiency": [1.0, 0.8, 0.5, 1.0]}})
    f_cmd = np.array([3.0, 6.5, 2.0, 20.0])
    f, u, ps, scratch = np.zeros(4), np.zeros(4), np.zeros(N_PLANT_STATE), np.zeros(4)
    ps[PS_ROTOR : PS_ROTOR + 4] = rotors.NOT_SPINNING
    assert rotors.actuate(ps, p, f_cmd, f, u)
    np.testing.assert_allclose(f, [3.0, 0.8 * 6.5, 0.5 * 2.0, 1e-5 * 1224.7**2], rtol=1e-15)
    rotors.command(ps, p, u, scratch)
    w = tuple(ps[PS_ROTOR_TARGET : PS_ROTOR_TARGET + 4])
    force, moment = body_wrench(p, w, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(force, (0.0, 0.0, u[0]), rtol=0, atol=1e-13)
    np.testing.assert_allclose(moment, u[1:], rtol=0, atol=1e-14)
    np.testing.assert_allclose(ps[PS_ROTOR : PS_ROTOR + 4], w)  # rotors at rest start on their target


def _rotorpy_wrench(p, w, omega, va):
    """RotorPy 3.0.0's ``Multirotor.compute_body_wrench`` (aero on), transcribed with numpy, for the
    rotors of the paper's layout."""
    arm = p[5]
    geometry = arm * np.array([ROTOR_X, ROTOR_Y, [0.0] * 4]).T  # (4, 3)
    w, omega, va = np.asarray(w), np.asarray(omega), np.asarray(va)
    local = va[:, None] + np.cross(omega, geometry).T  # (3, 4)
    thrust = np.zeros((3, 4))
    thrust[2] = p[P_EFF : P_EFF + 4] * p[P_KETA] * w**2
    drag = -np.linalg.norm(va) * p[P_CD : P_CD + 3] * va
    rotor_drag = -w * (np.array([p[P_KD], p[P_KD], p[P_KZ]])[:, None] * local)
    flap = -p[P_KFLAP] * w * np.cross(local.T, [0.0, 0.0, 1.0]).T
    thrust[2] += p[P_KH] * (local[0] ** 2 + local[1] ** 2)
    m_force = np.cross(geometry, (thrust + rotor_drag).T).sum(axis=0)
    m_yaw = np.array(ROTOR_DIR) * p[P_EFF : P_EFF + 4] * p[6] * p[P_KETA] * w**2
    return (thrust + rotor_drag).sum(axis=1) + drag, m_force + np.array([0.0, 0.0, m_yaw.sum()]) + flap.sum(axis=1)


@pytest.mark.parametrize("term", ["thrust", "c_d", "k_d", "k_z", "k_flap", "k_h"])
def test_each_aerodynamic_term_alone_is_rotorpys(term):
    """Each term alone (the others zero; ``thrust`` with every coefficient zero), in a tumbling, moving,
    windy state with uneven rotors: the wrench equals RotorPy's, and a term switched on changes it."""
    plant = {**IDEAL, "aero": {**AERO_OFF}, "rotors": {"efficiency": [1.0, 0.9, 0.7, 1.0]}}
    value = {"c_d": [0.02, 0.03, 0.05], "k_d": 3e-4, "k_z": 6e-4, "k_flap": 2e-5, "k_h": 1e-2}
    if term != "thrust":
        plant["aero"][term] = value[term]
    p = _truth(plant)
    w, omega, va = (650.0, 700.0, 720.0, 690.0), (0.4, -0.7, 1.1), (2.0, -1.5, 0.8)
    force, moment = body_wrench(p, w, omega, va)
    expected_force, expected_moment = _rotorpy_wrench(p, w, omega, va)
    np.testing.assert_allclose(force, expected_force, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(moment, expected_moment, rtol=1e-13, atol=1e-15)
    if term != "thrust":
        bare = body_wrench(_truth(IDEAL | {"rotors": plant["rotors"]}), w, omega, va)
        assert not np.allclose(np.concatenate([force, moment]), np.concatenate(bare), rtol=1e-9, atol=0)


def _gusts(p, seed, steps, dt):
    ps = np.zeros(N_PLANT_STATE)
    out = np.zeros((steps, 3))
    for k in range(steps):
        wind.hold(ps, p, seed, k, dt)
        out[k] = ps[PS_WIND : PS_WIND + 3]
    return out


def test_dryden_turbulence_has_its_intensity_and_correlation():
    """Dryden at 10 m altitude, 20 m/s airspeed, w20 = 15 m/s, 2000 s at 20 ms (several seeds): each axis
    has its standard deviation sigma (within 10 %); the longitudinal one has the first-order filter's
    correlation exp(-V tau / L_u) (within 0.06); a seed draws the same wind twice and another seed another."""
    p = _truth({**IDEAL, "wind": {"w20": 15.0, "altitude": 10.0, "airspeed": 20.0}})
    sigma, length, v = p[P_GUST_SIGMA : P_GUST_SIGMA + 3], p[P_GUST_LENGTH : P_GUST_LENGTH + 3], p[P_AIRSPEED]
    np.testing.assert_allclose(sigma[2], 1.5)
    dt, steps = 0.02, 100_000
    runs = [_gusts(p, seed, steps, dt)[1000:] for seed in (1, 2, 3)]
    std = np.sqrt(np.mean([np.mean(r**2, axis=0) for r in runs], axis=0))
    np.testing.assert_allclose(std, sigma, rtol=0.1)
    for lag in (1.0, 3.0):
        n = int(lag / dt)
        corr = np.mean([np.mean(r[:-n, 0] * r[n:, 0]) for r in runs]) / sigma[0] ** 2
        assert abs(corr - math.exp(-v * lag / length[0])) < 0.06
    np.testing.assert_array_equal(_gusts(p, 7, 500, dt), _gusts(p, 7, 500, dt))
    assert not np.allclose(_gusts(p, 7, 500, dt), _gusts(p, 8, 500, dt))


class _Seeing:
    """A compiled controller that keeps the measurements it was handed."""

    def __init__(self, config):
        self.inner, self.seen = quadtrack.Controller(config), []
        self.diagnostics = self.inner.diagnostics

    def reset(self, measurement, t):
        self.inner.reset(measurement, t)

    def step(self, t, measurement, reference):
        self.seen.append(np.array(measurement))
        return self.inner.step(t, measurement, reference)


@pytest.mark.parametrize("kind", ["paper", "rigid_body"])
def test_a_delay_of_k_periods_shifts_the_measurement_exactly(kind):
    """With ``sensors.delay = 3`` the controller sees at step k the true observables of step k - 3 (of
    step 0 before then), bit for bit, and the rest of the measurement derived from them as the plant does."""
    plant = IDEAL if kind == "rigid_body" else {}
    config = scenario_config("disturbed", "pid", Config.model_validate({"plant": {**plant, "sensors": {"delay": 3}}}))
    spec, settings = build_spec(config), config.simulation.settings()
    settings = type(settings)(dt=settings.dt, duration=0.2)
    controller = _Seeing(config)
    result = fly(spec, settings, controller)
    true = np.column_stack([result.series(0)[n] for n in quadtrack.core.layout.STATE_NAMES])
    seen = np.array(controller.seen)
    np.testing.assert_array_equal(seen[3:, :N_OBSERVABLE], true[:-3])
    np.testing.assert_array_equal(seen[:3, :N_OBSERVABLE], np.repeat(true[:1], 3, axis=0))
    derived = quadtrack.measurement(*(seen[-1, i : i + 3] for i in (0, 3, 6, 9)))
    if kind == "rigid_body":
        assert not np.allclose(seen[-1, MS_OMEGA : MS_OMEGA + 3], seen[-1, 9:12], rtol=0, atol=1e-12)
    else:
        np.testing.assert_array_equal(seen[-1], derived)
    np.testing.assert_allclose(seen[-1, MS_R:], derived[MS_R:], rtol=0, atol=1e-15)


@pytest.mark.parametrize("vehicle", list(VEHICLES))
def test_every_vehicle_preset_hovers_on_its_trim(vehicle):
    """Each rotor commanded m g / 4 from rest, level, aerodynamics and rotor lag on: after 2 s the vehicle
    has not moved (1e-9 m) nor turned (1e-9 rad), its rotors at the hover speed."""
    p = _truth({"kind": "rigid_body", "vehicle": vehicle})
    plant = quadtrack.Plant({"plant": {"kind": "rigid_body", "vehicle": vehicle}, "initial": {"position": [0, 0, 0]}})
    hover = p[0] * p[1] / 4
    for _ in range(2000):
        meas = plant.step(np.full(4, hover))
    assert np.max(np.abs(meas[:3])) < 1e-9 and np.max(np.abs(meas[MS_EULER : MS_EULER + 2])) < 1e-9
    np.testing.assert_allclose(plant.state[PS_ROTOR : PS_ROTOR + 4], math.sqrt(hover / p[P_KETA]), rtol=1e-12)


def test_every_controller_finishes_the_seed_normal_scenario_on_the_rigid_body():
    """The rigid body with instant rotors and no aerodynamics (the paper's vehicle, its true kinematics):
    every controller of ``reproduce`` completes the paper's normal scenario."""
    from quadtrack.cli.reproduce import CONTROLLERS

    base = Config.model_validate({"plant": IDEAL})
    configs = [scenario_config("normal", c, base) for c in CONTROLLERS]
    result = simulate_batch([build_spec(c) for c in configs], configs[0].simulation.settings())
    assert {c: result.status_name(i) for i, c in enumerate(CONTROLLERS)} == dict.fromkeys(CONTROLLERS, "ok")


def test_the_truth_row_keeps_the_seed_plants_slots():
    """The default configuration's truth row is the paper's parameters in its first slots (N_TRUTH long)."""
    p = _truth({})
    assert p.shape == (N_TRUTH,)
    assert p[:9].tolist() == [2.0, 9.8, 0.0021, 0.0021, 0.0036, 0.2, 0.2, -math.inf, math.inf]
