"""The rotor mixing (``model/allocation.mix``): A^-1 U untouched where it fits; prioritised, roll and pitch
kept before the collective thrust and yaw given only the room left; the vehicle's default and the
configuration's choice reach every compiled controller."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import quadtrack
from quadtrack.config import Config, build_spec
from quadtrack.control import cascade, lqr
from quadtrack.control.cascade_slots import C_MIXER
from quadtrack.model.allocation import MIXERS, inputs_from_thrusts, mix, thrusts_from_inputs
from quadtrack.model.vehicles import VEHICLES, default_mixer

ARM, KYAW, F_MIN, F_MAX = 0.17, 0.0244, 0.0, 12.5  # the hummingbird's arm, yaw coefficient and rotor range
U = st.tuples(st.floats(-10.0, 80.0), st.floats(-6.0, 6.0), st.floats(-6.0, 6.0), st.floats(-1.5, 1.5)).map(np.array)


def _mixed(u, prioritised):
    f = np.empty(4)
    thrusts_from_inputs(u, ARM, KYAW, f)
    at_limit = mix(f, u, KYAW, F_MIN, F_MAX, prioritised)
    out = np.empty(4)
    inputs_from_thrusts(f, ARM, KYAW, out)
    return f, out, at_limit


@settings(max_examples=300, deadline=None)
@given(U)
def test_thrusts_that_fit_are_the_allocations_bit_for_bit_and_none_leaves_the_range(u):
    wanted = np.empty(4)
    thrusts_from_inputs(u, ARM, KYAW, wanted)
    for prioritised in (False, True):
        f, _, at_limit = _mixed(u, prioritised)
        assert np.all((F_MIN <= f) & (f <= F_MAX))
        assert at_limit == bool(np.any((f == F_MIN) | (f == F_MAX)))
        if np.all((F_MIN <= wanted) & (wanted <= F_MAX)):
            assert np.array_equal(f, wanted)


@settings(max_examples=300, deadline=None)
@given(U)
def test_prioritised_mixing_keeps_roll_and_pitch_before_thrust_and_gives_yaw_the_room_left(u):
    f, out, _ = _mixed(u, True)
    base = np.empty(4)
    thrusts_from_inputs(np.array([u[0], u[1], u[2], 0.0]), ARM, KYAW, base)  # the thrusts without yaw
    assert out[0] <= max(u[0], 4 * F_MIN) + 1e-9  # the collective never rises to make room for a torque
    if base.max() > F_MAX and np.ptp(base) <= F_MAX - F_MIN:
        assert out[1:3] == pytest.approx(u[1:3], abs=1e-9)  # roll and pitch whole, the collective lowered
        assert out[0] == pytest.approx(u[0] - 4 * (base.max() - F_MAX), abs=1e-9)
    else:  # the collective kept (in range), roll and pitch scaled down in their direction
        assert out[0] == pytest.approx(4 * np.clip(u[0] / 4, F_MIN, F_MAX), abs=1e-9)
        assert out[1] * u[2] == pytest.approx(out[2] * u[1], abs=1e-9)
        assert abs(out[1]) <= abs(u[1]) + 1e-9 and abs(out[2]) <= abs(u[2]) + 1e-9
    share = out[3] / u[3] if abs(u[3]) > 1e-6 else 1.0
    assert -1e-9 <= share <= 1 + 1e-9  # yaw only ever reduced, never reversed
    if share < 1 - 1e-9:  # and reduced only as far as the rotors need: one of them is at a limit
        assert np.any(np.isclose(f, F_MIN, atol=1e-9) | np.isclose(f, F_MAX, atol=1e-9))


def test_a_yaw_demand_no_longer_takes_the_roll_authority():
    """U4 alone needs 25 N of thrust difference on the hummingbird: clipped, it leaves rotors 2 and 4 at 0 and
    no room for roll; prioritised, roll is kept whole and yaw gets what is left."""
    u = np.array([10.0, -0.5, 0.0, -0.612])
    f_clip, out_clip, _ = _mixed(u, False)
    f_prio, out_prio, _ = _mixed(u, True)
    assert out_clip[1] == pytest.approx(0.0, abs=1e-12) and f_clip[1] == f_clip[3] == 0.0
    assert out_prio[1] == pytest.approx(-0.5) and out_prio[0] == pytest.approx(10.0)
    assert out_prio[3] / u[3] == pytest.approx(1.03 / 6.27, abs=2e-3)  # rotor 4's room: 1.03 N of 6.27


def test_the_vehicle_names_the_default_and_the_configuration_overrides_it():
    assert default_mixer("paper") == "clip" and {default_mixer(v) for v in VEHICLES if v != "paper"} == {"prioritised"}
    for name, slot in (("ppstsmc", cascade.CP_CTRL + C_MIXER), ("lqr", lqr.LQ_MIXER)):
        for vehicle, chosen, code in (
            ("paper", None, 0),
            ("hummingbird", None, 1),
            ("paper", "prioritised", 1),
            ("hummingbird", "clip", 0),
        ):
            controller = {"name": name} | ({"mixer": chosen} if chosen else {})
            config = Config(controller=controller, plant={"kind": "rigid_body", "vehicle": vehicle})
            assert build_spec(config).params[slot] == code == MIXERS.index(chosen or default_mixer(vehicle))
    with pytest.raises(ValueError, match="mixer"):
        Config(controller={"mixer": "airmode"})


def test_the_hummingbird_flies_the_pid_defaults_only_with_its_flight_stacks_mixing():
    """The paper's start has a yaw error of 0.2 rad: clipped, the yaw demand saturates the rotors from the
    first step and the vehicle tips over within 0.3 s; prioritised, it flies the whole run."""
    runs = {}
    for chosen in MIXERS:
        config = {
            "controller": {"name": "pid", "mixer": chosen},
            "plant": {"kind": "rigid_body", "vehicle": "hummingbird"},
            "simulation": {"duration": 3.0},
        }
        runs[chosen] = quadtrack.simulate(config, record=False)
    assert runs["clip"].status == "state_limit" and runs["clip"].metrics["status_time"] < 0.5
    assert runs["prioritised"].status == "ok"
