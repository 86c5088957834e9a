"""Whole runs of the proposed controller: the paper's scenarios, hover, compiled against plain Python,
and the transformed error of a recorded run against finite differences."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from quadtrack.api import simulate_grid
from quadtrack.config import Config, build_spec
from quadtrack.control import cascade, funnel
from quadtrack.simulation.run import simulate, simulate_batch
from quadtrack.studies.paper import SCENARIOS, scenario_config


@pytest.fixture(scope="module")
def seed_study():
    configs = {s: {"ppstsmc": scenario_config(s)} for s in SCENARIOS}
    return simulate_grid(configs, record=True)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_proposed_controller_stays_in_meaningful_funnels(seed_study, scenario):
    outcome = seed_study.runs[scenario]["ppstsmc"]
    m = outcome.metrics
    assert m["status"] == "ok" and not m["diverged"]
    assert m["funnel_exits"] == 0
    assert max(m["funnel_worst"].values()) < 1.0
    design = outcome.config.controller.design()
    for fn in design.outer.funnels + design.inner.funnels[2:]:
        assert fn.rhoinf <= 0.02  # x, y, z in m; psi in rad
    # the recorded errors never touch their bounds either
    s = outcome.series
    for c, fn in zip(("x", "y", "z", "phi", "theta", "psi"), design.outer.funnels + design.inner.funnels):
        e, rho = s[f"e_{c}"], s[f"rho_{c}"]
        assert np.all(-fn.delta_plus * rho < e) and np.all(e < fn.delta_minus * rho)


def test_seed_scenarios_track_the_reference(seed_study):
    for scenario in SCENARIOS:
        m = seed_study.runs[scenario]["ppstsmc"].metrics
        for c in ("x", "y", "z"):
            assert m["mean_abs_error"][c] < 0.02
        assert m["mean_abs_error"]["psi"] < 0.01
        assert m["rise_time"]["max"] < 1.0
        s = seed_study.runs[scenario]["ppstsmc"].series
        late = s["t"] > 5.0
        assert np.max(np.abs(s["e_x"][late])) < 0.02 and np.max(np.abs(s["e_z"][late])) < 0.02


def test_observer_estimates_the_seed_disturbance():
    # the observer gains are pinned: the tuned preset runs its inner-loop observer nearly off (L = 0.16)
    cfg = scenario_config("disturbed").model_dump()
    cfg["controller"].update(outer={"observer_gain": 28.0}, inner={"observer_gain": 56.0})
    s = simulate_grid({"d": {"ppstsmc": Config(**cfg)}}, record=True).runs["d"]["ppstsmc"].series
    late = s["t"] > 2.0
    for c in ("x", "y", "z", "phi", "theta", "psi"):
        assert np.max(np.abs(s[f"d_hat_{c}"][late] - s[f"d_{c}"][late])) < 0.1


def test_hover_without_disturbance_stays_at_hover():
    cfg = Config(
        reference={"kind": "hover", "params": {"x": 0.5, "y": -1.0, "z": 2.0, "psi": 0.3}},
        initial={"position": (0.5, -1.0, 2.0), "attitude": (0.0, 0.0, 0.3)},
        simulation={"duration": 5.0},
    )
    res = simulate(build_spec(cfg), cfg.simulation.settings())
    s = res.series(0)
    assert res.status_name(0) == "ok"
    for c in ("x", "y", "z", "phi", "theta", "psi"):
        assert np.max(np.abs(s[f"e_{c}"])) < 1e-7  # round-off, kept small by the loop
    # the discrete super-twisting integral switches on round-off: rotor chatter stays below 0.1 %
    for f in ("F1", "F2", "F3", "F4"):
        np.testing.assert_allclose(s[f], 4.9, rtol=1e-3)


def _short_seed_run_series(duration):
    cfg = scenario_config("disturbed").model_copy()
    cfg = Config(**{**cfg.model_dump(), "simulation": {"duration": duration}})
    return simulate(build_spec(cfg), cfg.simulation.settings()).series(0)


def test_compiled_and_plain_python_give_the_same_trajectory(tmp_path):
    duration = 0.3
    compiled = _short_seed_run_series(duration)
    out = tmp_path / "plain.npz"
    code = (
        f"import numpy as np, sys; sys.path.insert(0, {os.path.dirname(__file__)!r}); "
        f"from test_simulation import _short_seed_run_series; "
        f"np.savez({str(out)!r}, **_short_seed_run_series({duration!r}))"
    )
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=300)
    plain = np.load(out)
    for name, values in compiled.items():
        np.testing.assert_allclose(plain[name], values, rtol=0, atol=1e-9, err_msg=name)


def test_transformed_error_of_a_run_matches_finite_differences(seed_study):
    """Along the recorded x channel: lam' = r beta is the time derivative of lam, r = d lam / d e, and
    lam'' = r (U1/m r_x + d_x) + F (controller-math section 3, so F and r' are checked too)."""
    outcome = seed_study.runs["disturbed"]["ppstsmc"]
    s = outcome.series
    g = cascade.gain_rows(build_spec(outcome.config).params)[0]
    t, dt = s["t"], s["t"][1] - s["t"][0]
    w = math.pi / 5
    e, ed, xdd = s["e_x"], s["vx"] - w * np.cos(w * t), -w * w * np.sin(w * t)
    rows = np.array([funnel.funnel_error(e[k], ed[k], xdd[k], t[k], g)[:4] for k in range(len(t))])
    lam, lam_dot, r, big_f = rows.T
    phi, theta, psi = s["phi"], s["theta"], s["psi"]
    rx = np.cos(phi) * np.sin(theta) * np.cos(psi) + np.sin(phi) * np.sin(psi)
    # U is held over [t_k, t_k+1): the central difference at t_k sees the mean of both sides' inputs
    k = slice(1, -1)
    u1_mean = 0.5 * (s["U1"][1:-1] + s["U1"][:-2])
    lam_ddot = r[k] * (u1_mean / 2.0 * rx[k] + s["d_x"][k]) + big_f[k]
    fd_lam = (lam[2:] - lam[:-2]) / (2 * dt)
    fd_lam_dot = (lam_dot[2:] - lam_dot[:-2]) / (2 * dt)
    assert np.max(np.abs(fd_lam - lam_dot[k])) < 1e-3 * np.max(np.abs(lam_dot))
    smooth = t[k] > 1.0
    scale = np.max(np.abs(lam_ddot[smooth]))
    assert np.max(np.abs(fd_lam_dot[smooth] - lam_ddot[smooth])) < 2e-2 * scale
    h = 1e-7
    for i in (10, 500, 5000):
        fd_r = (
            funnel.funnel_error(e[i] + h, ed[i], xdd[i], t[i], g)[0]
            - funnel.funnel_error(e[i] - h, ed[i], xdd[i], t[i], g)[0]
        ) / (2 * h)
        assert r[i] == pytest.approx(fd_r, rel=1e-6)


def test_batch_results_do_not_depend_on_the_batch():
    """A run gives the same metrics alone and inside a batch with other runs."""
    specs = [build_spec(scenario_config(s)) for s in SCENARIOS]
    cfg = scenario_config("normal")
    settings = cfg.simulation.settings()
    both = simulate_batch(specs, settings)
    alone = simulate_batch(specs[1:], settings)
    np.testing.assert_array_equal(both.metrics[1], alone.metrics[0])


def test_reproduce_json_has_the_documented_shape(tmp_path):
    from quadtrack.cli import main

    path = tmp_path / "r.json"
    assert main(["reproduce", "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    for scenario in ("normal", "disturbed"):
        m = data["scenarios"][scenario]["ppstsmc"]
        assert set(m["mean_abs_error"]) >= {"x", "y", "z", "psi"}
        assert set(m["rise_time"]) >= {"x", "y", "z", "psi", "min", "max"}
        for key in ("funnel_exits", "diverged", "peak_rotor_thrust", "peak_tilt", "chattering"):
            assert key in m
    assert "settings" in data
    # the gains flown are recorded, resolved: the defaults' robust gains, and the paper-tuned variant's
    from quadtrack.control.controllers import CONTROLLERS, PAPER_TUNED, ROBUST

    for name, gain_set in (("eerl", ROBUST), ("eerl-papertuned", PAPER_TUNED)):
        gains = CONTROLLERS["eerl"].gain_sets[gain_set]
        flown = data["settings"]["designs"][f"disturbed/{name}"]
        assert flown["outer"]["observer_gain"] == gains["outer"]["L"]
        assert flown["inner"]["law_params"]["k"] == gains["inner"]["k"]
    ratio = data["paper_claim"]["disturbed"]["eerl"]["ratios"]["x"]
    errors = {c: data["scenarios"]["disturbed"][c]["mean_abs_error"]["x"] for c in ("eerl", "ppstsmc")}
    assert ratio == pytest.approx(errors["eerl"] / errors["ppstsmc"], rel=1e-12)


def test_a_study_refuses_runs_with_different_simulation_settings():
    from quadtrack.config import Config

    configs = {"a": {"short": Config(simulation={"duration": 0.1}), "long": Config(simulation={"duration": 0.2})}}
    with pytest.raises(ValueError, match=r"share the \[simulation\] settings"):
        simulate_grid(configs, record=False)


def test_late_funnel_use_starts_once_the_funnel_has_closed():
    from quadtrack.config import Config

    full = simulate_grid({"d": {"p": scenario_config("disturbed")}}, record=True).runs["d"]["p"]
    late, worst = full.metrics["funnel_worst_late"], full.metrics["funnel_worst"]
    series = full.series
    closed = series["rho_x"] <= 1.5 * 0.02  # x's funnel: rhoinf = 0.02 m, delta+ = delta- = 1
    assert late["x"] == pytest.approx(np.max(np.abs(series["e_x"][closed]) / series["rho_x"][closed]), rel=1e-12)
    assert late["x"] < worst["x"]
    # x's funnel closes at t = ln(0.68 / 0.01) / 0.9 = 4.69 s: a 2 s run never gets there
    short = simulate_grid(
        {"d": {"p": Config(**{**scenario_config("disturbed").model_dump(), "simulation": {"duration": 2.0}})}},
        record=False,
    ).runs["d"]["p"]
    assert short.metrics["funnel_worst_late"]["x"] is None and short.metrics["funnel_worst"]["x"] > 0
