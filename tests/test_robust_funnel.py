"""The funnel's robust options (issue 11; docs/controller-math.md section 9) and the one definition of
success: every start admitted, the bound widened under saturation and returned after, a boundary hit
re-opened and counted, success computed alike for every controller."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

import quadtrack
from quadtrack.control.controllers import ROBUST_FUNNEL
from quadtrack.control.presets import PRESETS
from quadtrack.core import layout as L
from quadtrack.montecarlo.rows import run_row
from quadtrack.simulation.metrics import run_metrics, succeeded

FAR = {"position": (1.6, -1.4, -1.2), "attitude": (0.0, 0.0, 0.9)}  # rho0 = 0.7, 0.7, 1.8 m and 0.5 rad
OUT = {"position": (0.9, -0.9, 0.0), "attitude": (0.0, 0.0, 0.6)}  # outside the paper's funnels in x, y and psi
BUDGET_ROTORS = {"rotor_min": 0.0, "rotor_max": 15.0}
UNLIMITED_BELIEF = {"rotor_min": -1e9, "rotor_max": 1e9}  # the controller clips at +-1 GN: never


def _fly(cfg, steps):
    """Fly ``cfg`` for ``steps`` control steps with the units; the controller's bound and prescribed
    funnel (DG_BOUND, DG_RHO) and whether the controller clipped a rotor command (DG_SATURATED), per step."""
    plant, reference, controller = quadtrack.Plant(cfg), quadtrack.Reference(cfg), quadtrack.Controller(cfg)
    meas = plant.reset()
    controller.reset(meas)
    bound, rho, clipped = np.zeros((steps, 6)), np.zeros((steps, 6)), np.zeros(steps, dtype=bool)
    for k in range(steps):
        f = controller.step(plant.t, meas, reference(plant.t))
        assert controller.status == L.ST_OK, k
        bound[k] = controller.diagnostics[L.DG_BOUND : L.DG_BOUND + 6]
        rho[k] = controller.diagnostics[L.DG_RHO : L.DG_RHO + 6]
        clipped[k] = controller.diagnostics[L.DG_SATURATED] == 1.0
        meas = plant.step(f)
    return bound, rho, clipped


def test_a_start_far_outside_the_seed_funnels_is_accepted_and_flown():
    """The robust funnel admits and flies FAR, with the paper-tuned gains on the paper's unlimited rotors,
    believed unlimited (within the vehicle's 15 N that start diverges). (With the robust defaults it
    diverges, at 7 ms on unlimited rotors and at 0.4 s on [0, 15] N ones: a finding, README; they fly OUT,
    also outside the paper's funnels, on the rotors of their tuning.)"""
    cfg = {
        "controller": {"name": "ppstsmc-papertuned"},
        "initial": FAR,
        "model": UNLIMITED_BELIEF,
        "simulation": {"duration": 8.0},
    }
    with pytest.raises(ValidationError, match="outside its funnel"):
        quadtrack.load_config({**cfg, "controller": {"name": "ppstsmc-robust"}})  # the paper's funnel refuses it
    controller = quadtrack.Controller(cfg)
    meas = quadtrack.measurement(position=FAR["position"], attitude=FAR["attitude"])
    controller.reset(meas)
    controller.step(0.0, meas, quadtrack.Reference(cfg)(0.0))
    e = [1.6, -1.4, -1.2 - 0.5]  # against the paper's reference's start (0, 0, 0.5)
    np.testing.assert_allclose(controller.diagnostics[L.DG_BOUND : L.DG_BOUND + 3], np.abs(e) / ROBUST_FUNNEL.margin)
    assert controller.diagnostics[L.DG_BOUND + 5] == pytest.approx((0.9 - 0.0) / ROBUST_FUNNEL.margin)
    # roll: opened against the first attitude command (a steep one for this start), not against the
    # filtered command, which starts on the measured roll (an error of 0 at t = 0)
    assert controller.diagnostics[L.DG_ATT] == 0.0 and controller.diagnostics[L.DG_BOUND + 3] > 0.5
    run = quadtrack.simulate(cfg, record=False)
    m = run.metrics
    assert m["status"] == "ok" and m["success"] and m["funnel_widened_time"] > 0.0
    assert m["funnel_exits_per_channel"]["x"] >= 1  # monitored against the prescribed funnel: out at t = 0
    near = {"initial": OUT, "plant": BUDGET_ROTORS, "simulation": {"duration": 8.0}}
    with pytest.raises(ValidationError, match="outside its funnel"):
        quadtrack.load_config({**near, "controller": {"name": "ppstsmc-robust"}})
    m = quadtrack.simulate({**near, "controller": {"name": "ppstsmc"}}, record=False).metrics
    assert m["status"] == "ok" and m["success"] and m["funnel_exits_per_channel"]["psi"] >= 1


def test_saturation_widens_the_bound_and_it_returns_after():
    """Rotors of 7 N (28 N against the 19.6 N of hover) saturate the paper's climb at the start: the
    saturation-aware option widens the bound while they do, and the bound is the prescribed funnel again
    once they no longer do."""
    opts = {"free_start": False, "recovery": False}
    base = {
        "plant": {"rotor_max": 7.0},
        "controller": {"name": "ppstsmc", "outer": {"funnel_options": opts}, "inner": {"funnel_options": opts}},
    }
    bound, rho, clipped = _fly(base, 4000)
    assert clipped[:50].any() and not clipped[-1000:].any()
    widened = bound > rho
    assert widened[:500, :3].any()  # the outer loop's bound widened while the rotors clipped
    assert not widened[:, :].any(axis=1)[0]  # not before the first shortfall
    # once the rotors no longer clip, the width decays towards the prescribed funnel: over the last
    # second it shrinks at every step, by at least e^-1.5 (the slower of the width's decay, width_decay
    # kappa = 1.8/s, and the auxiliary system's, k = 2/s, with its double pole)
    extra = bound[:, :3] - rho[:, :3]
    assert np.all(np.diff(extra[-1000:], axis=0) < 0.0)
    assert np.all(extra[-1] < math.exp(-1.5) * extra[-1001]) and np.all(extra[-1] < 0.02 * extra.max(axis=0))
    off = {**opts, "saturation_widening": False}
    bound_off, rho_off, _ = _fly(
        {**base, "controller": {"name": "ppstsmc", "outer": {"funnel_options": off}, "inner": {"funnel_options": off}}},
        300,
    )
    np.testing.assert_array_equal(bound_off, rho_off)  # without the option the bound is the funnel


def test_a_forced_boundary_hit_is_recovered_and_counted():
    """A 1000 m/s^2 push on x from t = 0.05 s: the paper's funnel ends the run at the exit; the recovery
    option re-opens the x funnel, counts it, and the run goes on to the end with status ok. (The robust
    defaults keep their funnel under 200 and 400 m/s^2.)"""
    push = {"kind": "harmonic", "offset": 1000.0, "channels": ["x"]}
    cfg = {"disturbance": push, "simulation": {"duration": 0.5}}
    seed = quadtrack.simulate({**cfg, "controller": {"name": "ppstsmc-robust"}}, record=False).metrics
    assert seed["status"] == "funnel_exit" and not seed["success"]
    m = quadtrack.simulate({**cfg, "controller": {"name": "ppstsmc"}}, record=False).metrics
    assert m["status"] == "ok" and not m["diverged"]
    assert m["funnel_recoveries"] == m["funnel_recoveries_per_channel"]["x"] >= 1
    assert 0.0 < m["funnel_recovery_first"] <= m["funnel_recovery_last"] < 0.5
    assert m["funnel_widened_time"] > 0.0


def test_idle_options_change_nothing():
    """In the paper's scenario on rotors believed unlimited nothing saturates and every start is inside: the
    options leave the run bit for bit as the paper's funnel flies it."""
    configs = [{"controller": {"name": n}, "model": UNLIMITED_BELIEF} for n in ("ppstsmc", "ppstsmc-robust")]
    runs = quadtrack.simulate_many(configs)
    a, b = (r.metrics for r in runs)
    assert a == b and a["funnel_widened_time"] == 0.0


def _row(late, status=0):
    m = np.zeros(L.N_METRIC)
    m[L.M_FUNNEL_LATE : L.M_FUNNEL_LATE + 6] = late
    m[L.M_N_SAMPLES], m[L.M_T_END] = 1.0, 1.0
    return run_metrics(m, status, 1e-3)


def test_success_is_the_band_once_the_funnel_has_closed():
    assert _row([0.5] * 6)["success"] and _row([math.nan] * 6)["success"]  # nothing broken, or not closed yet
    assert not _row([0.5] * 5 + [1.0])["success"]  # one channel on its bound after closing
    assert not _row([0.5] * 6, status=L.ST_STATE_LIMIT)["success"]  # a run that stopped diverged
    assert succeeded(0, [None, 0.99]) and not succeeded(0, [1.5])


def test_success_is_computed_alike_for_every_preset():
    """One 6 s run of every preset on the budget's rotors (every funnel has closed by then: z's at 5.8 s;
    on unlimited rotors the robust IFPRRL diverges at once): success is ``succeeded`` of its status and
    late band for each, in the run's metrics and the study's rows alike."""
    names = sorted(PRESETS)
    run = {"disturbance": {"kind": "paper"}, "simulation": {"duration": 6.0}, "plant": BUDGET_ROTORS}
    runs = quadtrack.simulate_many([{**run, "controller": {"name": n}} for n in names])
    for name, run in zip(names, runs):
        m = run.metrics
        late = list(m["funnel_worst_late"].values())
        assert all(v is not None for v in late), name  # the prescribed band applies to every controller
        assert m["success"] == (not m["diverged"] and max(late) < 1.0), name
        assert run_row(m)["success"] == m["success"], name
    frame = quadtrack.simulate({"simulation": {"duration": 0.1}}).to_pandas()
    assert frame.attrs["success"] is True and frame.attrs["status"] == "ok"


def test_feasibility_is_stated_from_the_rotors_the_reference_and_the_start():
    from quadtrack.config import build_spec, funnel_feasibility

    def warning(**sections):
        cfg = quadtrack.load_config(sections)
        return funnel_feasibility(build_spec(cfg), cfg.simulation.duration)

    assert warning() == "" and warning(plant={"rotor_max": 15.0}, disturbance={"kind": "paper"}) == ""
    below_hover = warning(plant={"rotor_max": 4.0})  # 16 N for the 19.6 N of hover
    assert below_hover.startswith("warning: the prescribed funnel cannot be kept") and "16.0 N" in below_hover
    assert "\n" not in below_hover
    far = warning(initial={"position": (12.0, 0.0, 0.0)})  # kappa^2 |e0| = 9.7 m/s^2 sideways
    assert far == ""  # a tilt of 0.76 rad, within tilt_max = 1.2 rad: feasible
    steep = warning(initial={"position": (40.0, 0.0, 0.0)})  # 32.8 m/s^2 sideways: a tilt of 1.27 rad
    assert "a tilt of 1.27 rad, tilt_max is 1.20 rad" in steep
