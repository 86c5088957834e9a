"""The controller and the plant as units: stepped from Python they are the kernel, bit for bit; every
observer starts at rest; every preset holds hover; a controller of one's own flies on the same plant,
monitor and metrics."""

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import quadtrack
from quadtrack.config import Config, build_spec
from quadtrack.control import cascade
from quadtrack.control.cascade_slots import CS_ZOBS, G_LOBS
from quadtrack.control.presets import PRESETS
from quadtrack.core.layout import DG_DHAT, MS_VEL, N_NOISE, ST_FUNNEL_EXIT, ST_OK
from quadtrack.simulation.run import simulate_batch
from quadtrack.simulation.stepped import fly

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _config(preset, **sections):
    """A 2 s disturbed seed run of ``preset`` started in motion, on rotors limited to 8 N (so the
    rotors clip and some presets stop early: every path of the loop is compared)."""
    base = {
        "controller": {"name": preset},
        "disturbance": {"kind": "paper"},
        "simulation": {"duration": 2.0},
        "initial": {"velocity": (0.3, -0.2, 0.1), "rates": (0.05, -0.05, 0.02)},
        "plant": {"rotor_max": 8.0},
    }
    return Config(**{**base, **sections})


@pytest.mark.parametrize("noise", [False, True], ids=["exact", "noisy"])
@pytest.mark.parametrize("preset", list(PRESETS))
def test_the_stepped_loop_is_the_kernel_bit_for_bit(preset, noise):
    cfg = _config(preset)
    spec, settings = build_spec(cfg), cfg.simulation.settings()
    if noise:
        spec = replace(spec, noise=np.full(N_NOISE, 1e-3), seed=7)
    kernel = simulate_batch([spec], settings, record=(0,))
    stepped = fly(spec, settings, quadtrack.Controller(cfg), record=True)
    assert kernel.status[0] == stepped.status[0]
    assert np.array_equal(kernel.metrics, stepped.metrics, equal_nan=True)
    assert np.array_equal(kernel.records, stepped.records, equal_nan=True)


RIGID = {
    "kind": "rigid_body",
    "rotors": {"efficiency": [0.8, 1.0, 1.0, 1.0]},
    "wind": {"mean": [1.0, 0.0, 0.0], "w20": 7.7},
}
"""The realistic paper vehicle with a weakened rotor in Dryden wind."""


@pytest.mark.parametrize("preset", ["ppstsmc", "pid", "se3"])
def test_the_stepped_loop_is_the_kernel_bit_for_bit_on_the_rigid_body(preset):
    """The rigid body with wind (seeded), measurement noise and a delay of 2 periods."""
    cfg = _config(preset, plant={**RIGID, "sensors": {"delay": 2, "noise_position": 1e-3, "noise_rates": 1e-3}})
    spec, settings = replace(build_spec(cfg), seed=7), cfg.simulation.settings()
    kernel = simulate_batch([spec], settings, record=(0,))
    stepped = fly(spec, settings, quadtrack.Controller(cfg), record=True)
    assert kernel.status[0] == stepped.status[0]
    assert np.array_equal(kernel.metrics, stepped.metrics, equal_nan=True)
    assert np.array_equal(kernel.records, stepped.records, equal_nan=True)


BUDGET_ROTORS = {"rotor_min": 0.0, "rotor_max": 15.0}
"""The paper's plant on the tuning budget's rotors: every preset completes the run (on unlimited rotors the
robust IFPRRL diverges, and a diverged run has no hand loop to compare)."""
HAND_LOOPS = [(p, BUDGET_ROTORS) for p in PRESETS] + [
    (p, RIGID)
    for p in ("ppstsmc", "pid-papertuned", "se3", "sta")  # those complete on RIGID (not pid's robust gains)
]


@pytest.mark.parametrize(("preset", "plant"), HAND_LOOPS, ids=[f"{p}-{q.get('kind', 'paper')}" for p, q in HAND_LOOPS])
def test_a_hand_loop_of_plant_and_controller_reproduces_simulate(preset, plant):
    cfg = _config(preset, plant=plant)
    run = quadtrack.simulate(cfg)
    assert run.status == "ok"
    plant, reference, controller = quadtrack.Plant(cfg), quadtrack.Reference(cfg), quadtrack.Controller(cfg)
    meas = plant.reset()
    controller.reset(meas)
    states, thrusts = [meas[:12]], []
    for _ in range(round(cfg.simulation.duration / cfg.simulation.dt)):
        meas = plant.step(controller.step(plant.t, meas, reference(plant.t)))
        thrusts.append(plant.thrusts.copy())
        states.append(meas[:12])
    names = ("x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "dphi", "dtheta", "dpsi")
    assert np.array_equal(np.array(states), np.column_stack([run.series[n] for n in names]))
    assert np.array_equal(np.array(thrusts), np.column_stack([run.series[f"F{i}"] for i in range(1, 5)])[:-1])


@pytest.mark.parametrize("preset", [p for p in PRESETS if PRESETS[p]().module == "cascade"])
def test_every_observer_starts_at_rest(preset):
    """Started in motion, d_hat(0) = 0 (controller-math section 7): z(0) = -L x2(0); an INDI attitude loop's
    estimate too, to rounding (its actuator model starts on the torque -f / G that holds the rates)."""
    controller = quadtrack.Controller(preset)
    meas = quadtrack.measurement(position=(0.2, -0.2, 0.0), velocity=(0.8, -0.5, 0.3), rates=(0.4, -0.3, 0.2))
    controller.reset(meas)
    for c in range(6):
        assert controller.state[CS_ZOBS + c] == -cascade.gain_rows(controller.params)[c, G_LOBS] * meas[MS_VEL + c]
    controller.step(0.0, meas, quadtrack.Reference()(0.0))
    d_hat = controller.diagnostics[DG_DHAT : DG_DHAT + 6]
    if PRESETS[preset]().inner.indi.on:
        assert np.array_equal(d_hat[:3], np.zeros(3)) and np.max(np.abs(d_hat[3:])) < 1e-12
    else:
        assert np.array_equal(d_hat, np.zeros(6))


def test_a_start_in_motion_on_limited_rotors_keeps_the_funnel():
    """The run of issue 9: 0.8 m/s at the start, rotors limited to 15 N. With every observer started at
    0 it reported 34 m/s^2 of disturbance that is not there and left its funnel at 0.26 s."""
    run = quadtrack.simulate(
        {"initial": {"velocity": (0.8, 0.0, 0.0)}, "plant": {"rotor_max": 15.0}, "simulation": {"duration": 3.0}},
        record=False,
    )
    assert run.status == "ok" and run.metrics["funnel_exits"] == 0


@pytest.mark.parametrize("preset", list(PRESETS))
def test_every_preset_holds_hover_on_the_exact_model(preset):
    cfg = Config(
        controller={"name": preset},
        reference={"kind": "hover", "params": {"x": 0.5, "y": -1.0, "z": 2.0, "psi": 0.3}},
        initial={"position": (0.5, -1.0, 2.0), "attitude": (0.0, 0.0, 0.3)},
        simulation={"duration": 3.0},
    )
    run = quadtrack.simulate(cfg)
    assert run.status == "ok"
    for c in ("x", "y", "z", "phi", "theta", "psi"):
        assert np.max(np.abs(run.series[f"e_{c}"])) < 1e-7, c
    for f in ("F1", "F2", "F3", "F4"):
        np.testing.assert_allclose(run.series[f], 0.25 * 2.0 * 9.8, rtol=1e-3)


def test_a_controller_that_gives_up_returns_no_thrust():
    controller = quadtrack.Controller({"controller": {"name": "ppstsmc-robust"}})  # the paper's funnel
    far = quadtrack.measurement(position=(5.0, 0.0, 0.0))  # outside the x funnel (rho0 = 0.7 m)
    controller.reset(far)
    f = controller.step(0.0, far, quadtrack.Reference()(0.0))
    assert controller.status == ST_FUNNEL_EXIT and controller.status_name == "funnel_exit"
    assert np.all(np.isnan(f))
    controller.reset(quadtrack.measurement(position=(0.2, -0.2, 0.0), attitude=(0.0, 0.0, 0.2)))
    assert controller.status == ST_OK


def test_the_units_refuse_arrays_of_the_wrong_shape():
    controller = quadtrack.Controller("pid")
    with pytest.raises(ValueError, match=r"measurement must have shape \(24,\)"):
        controller.reset(np.zeros(12))
    with pytest.raises(ValueError, match=r"reference must have shape \(4, 3\)"):
        controller.step(0.0, quadtrack.measurement(), np.zeros(4))
    with pytest.raises(ValueError, match=r"thrusts must have shape \(4,\)"):
        quadtrack.Plant().step(np.zeros(3))


class _Hover:
    """The smallest controller of one's own: every rotor at a quarter of the weight."""

    def reset(self, measurement, t):
        self.reset_at = (measurement.copy(), t)

    def step(self, t, measurement, reference):
        return np.full(4, 0.25 * 2.0 * 9.8)


def test_an_own_controller_is_judged_by_the_same_monitor():
    cfg = {
        "reference": {"kind": "hover", "params": {"z": 1.0}},
        "initial": {"position": (0.0, 0.0, 1.0), "attitude": (0.0, 0.0, 0.0)},
        "simulation": {"duration": 1.0},
    }
    own = _Hover()
    run = quadtrack.simulate(cfg, controller=own)
    assert run.status == "ok" and own.reset_at[1] == 0.0 and own.reset_at[0][2] == 1.0
    assert run.metrics["mean_abs_error"]["z"] < 1e-12  # the weight is carried exactly
    assert run.metrics["mean_abs_error"]["phi"] is None  # no attitude reference to measure against
    assert run.metrics["funnel_exits"] == 0 and run.series["rho_x"][0] == 0.7  # the prescribed funnel
    np.testing.assert_array_equal(run.series["F1"], 4.9)
    with pytest.raises(ValueError, match="4 rotor thrusts"):
        quadtrack.simulate(cfg, controller=type("Three", (_Hover,), {"step": lambda s, t, m, r: (1, 2, 3)})())


def test_an_own_controller_that_outputs_nan_ends_as_non_finite():
    nan = type("NaN", (_Hover,), {"step": lambda s, t, m, r: np.full(4, math.nan if t > 0.5 else 4.9)})()
    run = quadtrack.simulate({"simulation": {"duration": 1.0}}, controller=nan, record=False)
    assert run.status == "non_finite_state" and run.metrics["status_time"] == pytest.approx(0.501)


def test_the_lqr_example_tracks_the_disturbed_seed_scenario():
    sys.path.insert(0, str(EXAMPLES))
    try:
        from lqr_controller import HoverLQR
    finally:
        sys.path.remove(str(EXAMPLES))
    cfg = quadtrack.load_config({"disturbance": {"kind": "paper"}})
    run = quadtrack.simulate(cfg, controller=HoverLQR(cfg), record=False)
    m = run.metrics
    assert m["status"] == "ok" and m["peak_rotor_thrust"] < 15.0 and m["min_rotor_thrust"] > 0.0
    # no integral action: a steady error under the paper's disturbance, well away from the proposed one's
    assert 0.03 < m["mean_abs_error"]["x"] < 0.1 and m["mean_abs_error"]["z"] < 0.1
    assert quadtrack.simulate_many([cfg, cfg], controller=HoverLQR)[1].metrics == m
