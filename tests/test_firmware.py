"""The vehicle firmware's model and the command interfaces (control/firmware.py, docs/interfaces.md): its loops
against hand computations, its default gains' phase margin, the interfaces in the configuration and the
``Controller``, and the figure-eight flown with the outer loop here and the attitude left to the firmware."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

import quadtrack
from quadtrack.api import simulate_many
from quadtrack.config import Config, build_spec
from quadtrack.config.feasibility import oscillation_feasibility
from quadtrack.control import firmware
from quadtrack.core.layout import DG_COMMAND, DG_U, MS_OMEGA
from quadtrack.model.allocation import inputs_from_thrusts
from quadtrack.model.vehicles import VEHICLES

FIGURE_EIGHT = {"reference": {"kind": "figure_eight"}, "simulation": {"duration": 20.0}}


def _fw(k_att=2.0, k_rate=30.0, k_int=90.0, inertia=(0.002, 0.003, 0.004), dt=0.001):
    fw = np.zeros(firmware.N_FW)
    fw[firmware.FW_KATT], fw[firmware.FW_KRATE], fw[firmware.FW_KINT] = k_att, k_rate, k_int
    fw[firmware.FW_J : firmware.FW_J + 3], fw[firmware.FW_DT] = inertia, dt
    return fw


def test_the_rate_loop_is_the_hand_computed_pi_with_the_gyroscopic_term():
    fw, z, u = _fw(), np.array([0.5, -0.2, 0.1]), np.zeros(4)
    meas = quadtrack.measurement()
    meas[MS_OMEGA : MS_OMEGA + 3] = omega = np.array([1.0, -2.0, 0.5])
    omega_sp = np.array([0.3, 0.4, -0.6])
    firmware.torques(fw, 0, z, 0, meas, omega_sp, u)
    j = np.array([0.002, 0.003, 0.004])
    expected = j * (30.0 * (omega_sp - omega) + z) + np.cross(omega, j * omega)
    np.testing.assert_allclose(u[1:], expected, rtol=1e-15, atol=1e-18)
    held = z.copy()
    firmware.integrate(fw, 0, held, 0, meas, omega_sp, True)
    np.testing.assert_array_equal(held, z)  # a rotor at its limit: the integrals hold
    firmware.integrate(fw, 0, z, 0, meas, omega_sp, False)
    np.testing.assert_allclose(z, held + 0.001 * 90.0 * (omega_sp - omega), rtol=1e-15)


@pytest.mark.parametrize("axis", range(3))
def test_the_attitude_loop_commands_minus_k_att_sin_of_a_single_axis_error(axis):
    """R = exp(a e_i) against R_d = I: e_R = sin(a) e_i, so omega_sp = -k_att sin(a) e_i (at rest)."""
    a, k_att = 0.3, 5.0
    meas = quadtrack.measurement(attitude=tuple(a if i == axis else 0.0 for i in range(3)))
    att, work, err, omega_sp = np.zeros((3, 3)), np.zeros(18), np.zeros((3, 3)), np.zeros(3)
    firmware.rate_setpoint(meas, att, k_att, work, err, omega_sp)
    np.testing.assert_allclose(omega_sp, [-k_att * math.sin(a) if i == axis else 0.0 for i in range(3)], atol=1e-15)


@pytest.mark.parametrize("vehicle", tuple(VEHICLES))
def test_the_default_gains_keep_the_rate_loop_s_phase_margin_on_every_vehicle(vehicle):
    """k_rate (1 + k_int / (k_rate s)) / (s (tau_m s + 1)): crossover near 0.91 k_rate, phase margin >= 59 deg."""
    tau = VEHICLES[vehicle]["rotors"]["tau_m"]
    k_att, k_rate, k_int = firmware.default_gains(tau)
    assert k_rate == pytest.approx(1.0 / (2.0 * tau)) and k_att == k_rate / 4.0 and k_int == k_rate**2 / 10.0
    w = np.logspace(-2, 4, 400_000) * k_rate
    loop = k_rate * (1.0 + k_int / (k_rate * 1j * w)) / (1j * w * (1j * tau * w + 1.0))
    crossing = np.argmin(np.abs(np.abs(loop) - 1.0))
    assert w[crossing] / k_rate == pytest.approx(0.915, abs=0.01)
    assert 180.0 + np.degrees(np.angle(loop[crossing])) == pytest.approx(59.2, abs=0.3)


def test_the_configuration_derives_the_firmware_from_the_vehicle_and_refuses_what_cannot_fly():
    ctrl = Config(plant={"kind": "rigid_body", "vehicle": "hummingbird"}, controller={"interface": "ctbr"}).controller
    assert ctrl.firmware.gains("hummingbird") == firmware.default_gains(0.005)
    given = Config(controller={"interface": "attitude", "firmware": {"rate_gain": 20.0}}).controller
    assert given.firmware.gains("paper") == (firmware.default_gains(0.015)[0], 20.0, firmware.default_gains(0.015)[2])
    with pytest.raises(ValidationError, match="interface: must be 'rotors' for controller lqr"):
        Config(controller={"name": "lqr", "interface": "ctbr"})
    with pytest.raises(ValidationError, match="controller.interface"):
        Config(controller={"interface": "rates"})
    with pytest.raises(ValidationError, match="controller.firmware.rate_gain"):
        Config(controller={"firmware": {"rate_gain": -1.0}})


@pytest.mark.parametrize("interface", ("attitude", "ctbr"))
def test_the_controller_hands_on_its_command_and_flies_the_firmware_s_thrusts(interface):
    cfg = {"controller": {"name": "se3", "interface": interface}, "plant": {"kind": "rigid_body"}, **FIGURE_EIGHT}
    c, plant, ref = quadtrack.Controller(cfg), quadtrack.Plant(cfg), quadtrack.Reference(cfg)
    assert np.isnan(c.command).all()
    m = plant.reset()
    c.reset(m)
    for k in range(50):
        f = c.step(k * c.dt, m, ref(k * c.dt))
        m = plant.step(f)
    command, u = c.command, np.zeros(4)
    assert command[0] == c.diagnostics[DG_U] and np.isfinite(command).all()
    inputs_from_thrusts(f, 0.2, 0.2, u)  # the firmware's torques, mixed into the thrusts flown
    np.testing.assert_allclose(u[1:], c.diagnostics[DG_U + 1 : DG_U + 4], rtol=1e-9, atol=1e-12)
    if interface == "attitude":  # roll and pitch as commanded by the outer loop, the reference's yaw
        assert command[3] == ref(49 * c.dt)[3, 0]
    rotors = quadtrack.Controller({**cfg, "controller": {"name": "se3"}})
    rotors.reset(m)
    np.testing.assert_array_equal(rotors.command, np.full(4, np.nan))
    assert np.array_equal(rotors.step(0.0, m, ref(0.0)), rotors.command)
    assert np.isnan(rotors.diagnostics[DG_COMMAND : DG_COMMAND + 4]).all()


FLOWN = [(v, i, c) for v in ("paper", "hummingbird") for i in ("attitude", "ctbr") for c in ("pid", "se3", "ppstsmc")]
SUCCEEDS = {(v, i, c) for v, i, c in FLOWN if i == "ctbr" or v == "hummingbird" or c == "se3"}


def test_the_figure_eight_flies_with_the_outer_loop_here_and_the_attitude_in_the_firmware():
    """Defaults, the vehicle's rigid body (its rotor lag and limits) and the firmware's default gains: every
    run completes; on ctbr every one succeeds, mean |e| of x, y, z below 6 mm. The attitude interface sends no
    rate, and on the seed vehicle (a 15 ms lag: k_att = 8.3 1/s) pid and ppstsmc leave their funnels."""
    configs = [
        {"controller": {"name": c, "interface": i}, "plant": {"kind": "rigid_body", "vehicle": v}, **FIGURE_EIGHT}
        for v, i, c in FLOWN
    ]
    for key, run in zip(FLOWN, simulate_many(configs)):
        assert run.status == "ok", key
        assert run.metrics["success"] == (key in SUCCEEDS), key
        if key[1] == "ctbr":
            assert max(run.metrics["mean_abs_error"][c] for c in "xyz") < 0.006, key


def test_the_feasibility_check_leaves_out_the_inner_law_the_firmware_replaces():
    """The harmonic balance predicts the hummingbird's yaw loop under the proposed controller's own inner law
    to diverge; with the firmware flying the attitude that law is not in the loop, and no warning is given."""
    base = {"plant": {"kind": "rigid_body", "vehicle": "hummingbird"}, "reference": {"kind": "figure_eight"}}
    own = oscillation_feasibility(build_spec(Config(**base, controller={"name": "ppstsmc"})), 0.001)
    assert "psi: rho_inf 0.02 < a loop predicted to diverge" in own
    for interface in ("attitude", "ctbr"):
        spec = build_spec(Config(**base, controller={"name": "ppstsmc", "interface": interface}))
        assert oscillation_feasibility(spec, 0.001) == ""
