"""quadtrack's controllers in RotorPy (``quadtrack.adapters.rotorpy``): the paper's vehicle as RotorPy's
parameters, the conversions of state and flat outputs, the rate at which the adapter steps, and flights
of the presets on RotorPy's own Multirotor and Environment. Skipped without rotorpy
(``pip install -e '.[test,crosscheck]'``)."""

import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quadtrack
from quadtrack.adapters import rotorpy as adapter
from quadtrack.core.layout import DG_ATT, MS_EULER, MS_EULER_RATE, MS_OMEGA, MS_POS, MS_R, MS_VEL
from quadtrack.model.allocation import mixer

rotorpy = pytest.importorskip("rotorpy")
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402

BENCHMARKS = str(Path(__file__).resolve().parents[1] / "benchmarks")
sys.path.insert(0, BENCHMARKS)
try:
    import rotorpy_comparison as comparison
finally:
    sys.path.remove(BENCHMARKS)

PARAMS = adapter.paper_vehicle_params()
RNG = np.random.default_rng(7)


def _state(q, w=(0.0, 0.0, 0.0), x=(0.1, -0.2, 0.3), v=(0.4, 0.5, -0.6)):
    return {"x": np.array(x), "v": np.array(v), "q": np.asarray(q, dtype=float), "w": np.array(w)}


def test_rotorpy_flies_the_seed_allocation_and_quadtracks_seed_vehicle():
    """RotorPy's allocation of the paper's vehicle is the paper's U = A F exactly (rotor r_i is F_i); RotorPy's
    vehicle read back as quadtrack's plant section is quadtrack's paper vehicle under RotorPy's g, and a
    controller believing it has the paper's allocation and thrust limits 0..15 N."""
    vehicle = Multirotor(PARAMS)
    assert np.allclose(vehicle.f_to_TM, mixer(0.2, 0.2), rtol=0, atol=1e-16)  # k_m / k_eta = 0.2 to rounding
    assert np.array_equal(adapter.allocation(PARAMS), vehicle.f_to_TM)
    ours = quadtrack.load_config({"plant": {"kind": "rigid_body", "vehicle": "paper", "gravity": 9.81}}).plant
    theirs = quadtrack.load_config({"plant": adapter.plant_section(PARAMS)}).plant
    assert theirs == ours and theirs.gravity == vehicle.g
    belief = quadtrack.load_config({"plant": adapter.plant_section(PARAMS)}).model.resolve(theirs)
    assert (belief.mass, belief.ix, belief.iy, belief.iz, belief.arm) == (2.0, 0.0021, 0.0021, 0.0036, 0.2)
    assert belief.yaw() == pytest.approx(0.2, rel=1e-15)
    assert belief.thrust_limits() == (0.0, pytest.approx(15.0, rel=1e-4))
    off = adapter.plant_section(PARAMS, aero=False)["aero"]
    assert off == {"c_d": (0.0, 0.0, 0.0), "k_d": 0.0, "k_z": 0.0, "k_flap": 0.0, "k_h": 0.0}


def test_the_measurement_of_a_rotorpy_state_is_its_rotation_euler_angles_and_rates():
    """R is scipy's rotation of the quaternion; the ZYX angles rebuild R through quadtrack's own
    ``measurement``; the Euler rates are the finite-difference rates of the angles along the body's
    rotation at the body rates omega (to 1e-6); position, velocity and omega are copied."""
    for _ in range(20):
        q = RNG.normal(size=4)
        q *= np.sign(q[3]) / np.linalg.norm(q)
        r = Rotation.from_quat(q)
        if abs(r.as_euler("ZYX")[1]) > 1.3:  # keep away from theta = +-pi/2, where ZYX angles are singular
            continue
        w = RNG.normal(size=3)
        meas = adapter.measurement_of(_state(q, w))
        assert np.allclose(meas[MS_R : MS_R + 9], r.as_matrix().ravel(), atol=1e-14)
        again = quadtrack.measurement(attitude=meas[MS_EULER : MS_EULER + 3])
        assert np.allclose(again[MS_R : MS_R + 9], meas[MS_R : MS_R + 9], atol=1e-14)
        h = 1e-6
        ahead, back = (
            adapter.measurement_of(_state((r * Rotation.from_rotvec(s * h * w)).as_quat(), w)) for s in (1.0, -1.0)
        )
        rates = (ahead[MS_EULER : MS_EULER + 3] - back[MS_EULER : MS_EULER + 3]) / (2 * h)
        assert np.allclose(meas[MS_EULER_RATE : MS_EULER_RATE + 3], rates, atol=1e-6)
        assert np.array_equal(meas[MS_OMEGA : MS_OMEGA + 3], w)
        assert np.array_equal(meas[MS_POS : MS_POS + 3], (0.1, -0.2, 0.3))
        assert np.array_equal(meas[MS_VEL : MS_VEL + 3], (0.4, 0.5, -0.6))


def test_yaw_is_unwrapped_against_the_previous_one_and_the_quaternion_of_the_angles_is_their_rotation():
    """A yaw of 3 pi + 0.1 read one step after 3 pi is 3 pi + 0.1, not 0.1 - pi; quaternion_of_euler is
    the quaternion of R = Rz Ry Rx (scipy's intrinsic ZYX)."""
    q = Rotation.from_euler("ZYX", (0.1 - math.pi, 0.2, -0.3)).as_quat()
    meas = adapter.measurement_of(_state(q), psi_prev=3 * math.pi)
    assert meas[MS_EULER : MS_EULER + 3] == pytest.approx((-0.3, 0.2, 3 * math.pi + 0.1), abs=1e-12)
    for phi, theta, psi in RNG.uniform(-1.2, 1.2, size=(10, 3)):
        ours = Rotation.from_quat(adapter.quaternion_of_euler(phi, theta, psi))
        assert np.allclose(ours.as_matrix(), Rotation.from_euler("ZYX", (psi, theta, phi)).as_matrix(), atol=1e-15)


def test_the_reference_of_a_flat_output_is_value_rate_and_acceleration_per_axis():
    """Rows x, y, z, psi of value, rate, acceleration; RotorPy's figure-eight is quadtrack's."""
    flat = comparison.figure_eight().update(1.3)
    ref = adapter.reference_of({**flat, "yaw": 0.4, "yaw_dot": -0.1})
    assert np.array_equal(ref[:3], np.column_stack((flat["x"], flat["x_dot"], flat["x_ddot"])))
    assert np.array_equal(ref[3], (0.4, -0.1, 0.0))
    assert np.allclose(ref[:3], quadtrack.Reference(_figure_eight_config())(1.3)[:3], atol=1e-15)


def _figure_eight_config():
    return {"reference": {"kind": "figure_eight", "params": {"ax": 1.0, "by": 0.5, "omega": 0.8, "z0": 0.5}}}


def _hover_calls(controller, rate, n):
    """``n`` calls of ``controller.update`` from a simulator at ``rate`` Hz at hover, RotorPy's way
    (the time a running sum of the period); the commands."""
    flat = {"x": np.zeros(3), "x_dot": np.zeros(3), "x_ddot": np.zeros(3), "yaw": 0.0, "yaw_dot": 0.0}
    t, out = 0.0, []
    for _ in range(n):
        out.append(controller.update(t, _state((0.0, 0.0, 0.0, 1.0), x=(0.01, 0, 0), v=(0, 0, 0)), flat))
        t += 1.0 / rate
    return out


def test_the_adapter_steps_at_the_controllers_rate_and_holds_the_command_in_between():
    """At 2 kHz the command changes every other call and is the controller's at 1 kHz, in RotorPy's
    rotor order and units (w = sqrt(f / k_eta)); at 1.5 kHz or 500 Hz the adapter refuses; a call back
    at t = 0 starts a new run."""
    fast = _hover_calls(adapter.Controller(PARAMS, "pid"), 2000, 8)
    assert all(fast[k] is fast[k + 1] for k in range(0, 8, 2))
    plain = _hover_calls(adapter.Controller(PARAMS, "pid"), 1000, 4)
    for held, stepped in zip(fast[::2], plain):
        assert np.array_equal(held["cmd_motor_thrusts"], stepped["cmd_motor_thrusts"])
    f = plain[-1]["cmd_motor_thrusts"]
    assert np.array_equal(plain[-1]["cmd_motor_speeds"], np.sqrt(f / PARAMS["k_eta"]))
    assert np.allclose(mixer(0.2, 0.2) @ f, (plain[-1]["cmd_thrust"], *plain[-1]["cmd_moment"]), atol=1e-12)
    for rate in (1500, 500):
        with pytest.raises(ValueError, match="whole multiple of 1000 Hz"):
            _hover_calls(adapter.Controller(PARAMS, "pid"), rate, 4)
    again = adapter.Controller(PARAMS, "pid")
    first = _hover_calls(again, 1000, 4)
    assert np.array_equal(_hover_calls(again, 1000, 4)[-1]["cmd_motor_thrusts"], first[-1]["cmd_motor_thrusts"])


def test_the_adapter_gives_the_controller_the_vehicle_as_its_model_and_reports_its_attitude_command():
    """A preset's name is flown with the vehicle's parameters and RotorPy's g as its model; a
    ``quadtrack.Controller`` is flown as it is. ``cmd_q`` is the inner loop's attitude reference."""
    wrapped = adapter.Controller(PARAMS, "pid")
    assert wrapped.controller.config.plant.gravity == 9.81
    own = quadtrack.Controller("pid")
    assert adapter.Controller(PARAMS, own).controller is own and own.config.plant.gravity == 9.8
    command = _hover_calls(wrapped, 1000, 3)[-1]
    att = wrapped.diagnostics[DG_ATT : DG_ATT + 3]
    assert abs(att[1]) > 0  # the 1 cm offset in x asks for a pitch
    assert np.allclose(Rotation.from_quat(command["cmd_q"]).as_euler("ZYX")[::-1], att, atol=1e-14)


def test_the_rms_position_error_is_taken_over_the_samples_up_to_the_duration():
    """sqrt(mean |e|^2) and max |e| over the 2001 samples of 2 s at 1 kHz (a constant 3-4-5 mm error
    gives 5 mm); a run of 1.5 s has no RMS for 2 s (NaN), only its peak."""
    e = np.tile((0.003, 0.004, 0.0), (2001, 1))
    reference = np.ones((2001, 3))
    assert comparison.rms_position_error(e + reference, reference, 2.0) == pytest.approx((0.005, 0.005), rel=1e-12)
    rms, peak = comparison.rms_position_error(e[:1500] + 1.0, reference[:1500], 2.0)
    assert math.isnan(rms) and peak == pytest.approx(0.005)
    assert comparison.rms_position_error(e + reference, reference, 1.0)[0] == pytest.approx(0.005, rel=1e-12)


@pytest.mark.parametrize(
    ("name", "aero", "bound"),
    # the paper-tuned gains (the README's table); the robust proposed controller's 1 s differs by 30 % between
    # the two integrators (RotorPy's RK45 at rtol 1e-3), and the robust PID diverges with the rotor lag
    [("pid-papertuned", False, 2e-3), ("ppstsmc-papertuned", True, 2e-3), ("SE3Control", True, 0.03)],
)
def test_a_controller_flies_the_figure_eight_alike_on_rotorpys_multirotor_and_quadtracks_rigid_body(name, aero, bound):
    """1 s of the figure-eight on RotorPy's own Multirotor and Environment at 1 kHz (a quadtrack preset
    through the adapter, or RotorPy's SE3Control) and on quadtrack's rigid body of the same vehicle (the
    preset in the kernel, SE3Control through ``RotorPyController``): the RMS position errors agree to
    1e-6 of themselves (measured 1e-10 over 2 s) and are within the bound."""
    theirs, ours = comparison.fly_rotorpy(name, aero, 1.0), comparison.fly_quadtrack(name, aero, 1.0)
    assert (theirs.exit, ours.exit) == ("TIMEOUT", "ok")
    assert theirs.rms == pytest.approx(ours.rms, rel=1e-6) and theirs.peak == pytest.approx(ours.peak, rel=1e-6)
    assert theirs.rms < bound


def test_ppstsmc_seed_tuned_loses_its_attitude_loop_to_the_rotor_lag_without_aerodynamic_damping():
    """The paper's vehicle's 15 ms rotor lag without aerodynamics, on both plants: with the paper-tuned gains
    the robust funnel re-opens the roll funnel and the attitude diverges within 1 s (quadtrack's tilt
    limit, RotorPy's rotor over-spin); the robust defaults fly the second, but with the paper's funnel
    (ppstsmc-robust) their roll error leaves it at 0.29 s. The robust defaults fly 2 s of the figure-eight
    on quadtrack's rigid body inside the funnel, and so do, with 1 mm, their ablation without the
    exponential gain and the proposed controller on instant rotors (README, RotorPy section)."""
    for fly in (comparison.fly_rotorpy, comparison.fly_quadtrack):
        seed_funnel = fly("ppstsmc-robust", False, 1.0)
        assert seed_funnel.t_end == pytest.approx(0.289, abs=2e-3) and seed_funnel.why == "funnel_exit, phi"
        seed_tuned = fly("ppstsmc-papertuned", False, 1.0)
        assert seed_tuned.t_end < 1.0 and seed_tuned.exit in ("state_limit", "OVER_SPIN"), seed_tuned
        robust = fly("ppstsmc", False, 1.0)
        assert robust.exit in ("ok", "TIMEOUT") and robust.t_end == pytest.approx(1.0), robust
    run = quadtrack.simulate(comparison.quadtrack_config("ppstsmc", False, 2.0), record=False)
    assert run.status == "ok" and run.metrics["success"] and run.metrics["mean_abs_error"]["x"] < 5e-3
    for name, tau_m in (("ppstsmc-expgain", None), ("ppstsmc", 0.0)):
        config = comparison.quadtrack_config(name, False, 2.0)
        if tau_m is not None:
            config["plant"]["rotors"]["tau_m"] = tau_m
        run = quadtrack.simulate(config)
        assert run.status == "ok" and run.metrics["mean_abs_error"]["x"] < 1e-3


def test_the_comparison_script_prints_its_table(monkeypatch, capsys):
    """A short run of benchmarks/rotorpy_comparison.py: the header and one row per controller, every cell
    a number of mm."""
    monkeypatch.setattr(
        sys, "argv", ["rotorpy_comparison.py", "--duration", "0.3", "--controllers", "sta", "SE3Control"]
    )
    comparison.main()
    lines = capsys.readouterr().out.strip().splitlines()
    assert (
        lines[1] == "| controller | RotorPy, aero off | RotorPy, aero on | quadtrack, aero off | quadtrack, aero on |"
    )
    rows = [line.strip("| ").split(" | ") for line in lines[3:]]
    assert [r[0] for r in rows] == ["sta", "SE3Control"]
    for row in rows:
        assert all(float(c) > 0 for c in row[1:])


def test_the_python_api_documents_a_flight_in_rotorpy(capsys):
    """The block of docs/python-api.md's "In RotorPy" runs and prints what it says."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "python-api.md").read_text()
    code = re.search(r"## In RotorPy\n.*?```python\n(.*?)```", text, re.S).group(1)
    exec(compile(code, "python-api.md", "exec"), {})
    assert capsys.readouterr().out.split() == ["ExitStatus.TIMEOUT", "0"]
