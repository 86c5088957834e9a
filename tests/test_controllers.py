"""Comparison controllers, ablations and the shared tuning procedure (issue 3)."""

import math

import numpy as np
import pytest

from quadtrack.api import simulate_grid
from quadtrack.config import Config, build_spec
from quadtrack.control import cascade, presets
from quadtrack.control.cascade_slots import (
    G_A,
    G_C1,
    G_C3,
    G_C4,
    G_DMINUS,
    G_HOLD,
    G_LOBS,
    G_R0,
    G_RHO0,
    G_START,
    G_WDECAY,
    N_GAIN,
    N_REACH,
)
from quadtrack.control.controllers import CONTROLLERS
from quadtrack.control.design import Design
from quadtrack.control.geometric import euler_errors, geometric_errors
from quadtrack.control.reaching import REACHING_NAMES, reaching_law
from quadtrack.core import layout as L
from quadtrack.objects import measurement
from quadtrack.reports.tables import paper_claim
from quadtrack.studies.paper import SCENARIOS, scenario_config
from quadtrack.studies.tuning import failure

BASES = tuple(n for n, r in CONTROLLERS.items() if r.compared)
"""The controllers compared (tuned by the common procedures; the LQR's record says why it is not)."""
PAPER_TUNED = tuple(n for n in (f"{b}{presets.PAPER_TUNED_SUFFIX}" for b in BASES) if n in presets.PRESETS)
"""The paper-tuned presets: every base that has that gain set (ppstsmc-lag was tuned on the realistic vehicle only)."""
OBSERVERLESS = tuple(n for n in presets.PRESETS if n.endswith("-observer"))
ALL = tuple(presets.PRESETS)


def _row(*params):
    g = np.zeros(N_GAIN)
    g[G_R0 : G_R0 + len(params)] = params
    return g


# --- each reaching law's s' on a frozen state, against numbers worked out by hand ------------------
@pytest.mark.parametrize(
    "law, s, e, params, z, s_dot, z_dot",
    [
        # k=2, kp1=3, kp2=0.5, beta=1 at s=0.25: sqrt|s|=0.5, Lambda1 = 2 e^0.5 0.5 = e^0.5;
        # s' = -3 e^0.5 + z = -4.946163812 + 0.1; z' = -0.5 * 4 * e^1 * (1 + 0.5) = -3 e
        ("exp_super_twisting", 0.25, 9.0, (2.0, 3.0, 0.5, 1.0), 0.1, -4.846163812100385, -8.154845485377136),
        # beta=0 (classic STA, k1 = kp1 k = 3, k2 = kp2 k^2 = 0.5) at s=-0.25: s' = 3*0.5 - 0.1, z' = +0.5
        ("exp_super_twisting", -0.25, 9.0, (1.0, 3.0, 0.5, 0.0), -0.1, 1.4, 0.5),
        # EERL k=2, delta0=0.5, alpha=2, p=1 at s=-0.5, e=0.2: N = 0.5 + (1 + 5 - 0.5) e^-1 = 2.523336...;
        # s' = -2/N * sign(-0.5) = +0.792601...
        ("eerl", -0.5, 0.2, (2.0, 0.5, 2.0, 1.0, 1e-6), 0.0, 2.0 / (0.5 + 5.5 * math.exp(-1.0)), 0.0),
        # IFPRRL k1=2, k2=4, k3=1, a1=0.5, a2=2 at s=0.25: -(2*0.5 + 4*0.0625) - 0.25 = -1.5
        ("ifpprl", 0.25, 9.0, (2.0, 4.0, 1.0, 0.5, 2.0), 0.0, -1.5, 0.0),
        # PI kp=3, ki=2 at s=0.5, z=0.2: -1.5 - 0.4 = -1.9; z' = s
        ("pi", 0.5, 9.0, (3.0, 2.0), 0.2, -1.9, 0.5),
        # PD (error feedback) k=5 at e=0.2: -1.0
        ("pd", 0.5, 0.2, (5.0,), 0.0, -1.0, 0.0),
    ],
)
def test_reaching_law_matches_its_formula(law, s, e, params, z, s_dot, z_dot):
    got_s_dot, got_z_dot, ok = reaching_law(REACHING_NAMES.index(law), s, e, _row(*params), z)
    assert ok
    assert got_s_dot == pytest.approx(s_dot, rel=1e-12)
    assert got_z_dot == pytest.approx(z_dot, rel=1e-12)


def test_eerl_gain_fades_with_the_error():
    """Near the surface EERL's gain tends to k|e|/(1 + |e|): halving a small e about halves s'."""
    g = _row(2.0, 0.5, 2.0, 1.0, 1e-6)
    code = REACHING_NAMES.index("eerl")
    big, small = reaching_law(code, 1e-9, 2e-3, g, 0.0)[0], reaching_law(code, 1e-9, 1e-3, g, 0.0)[0]
    assert big == pytest.approx(-2.0 * 2e-3 / 1.002, rel=1e-6)
    assert small / big == pytest.approx(0.5 * 1.002 / 1.001, rel=1e-6)


# --- geometric attitude errors ----------------------------------------------------------------------
def test_geometric_errors_of_a_pure_yaw_offset():
    """R = Rz(0.3), R_d = I: e_R = (0, 0, sin 0.3); with Omega_d = 0, e_Omega = Omega and a_d = 0."""
    x = measurement(attitude=(0.0, 0.0, 0.3), rates=(0.1, -0.2, 0.4))
    out = np.zeros((3, 3))
    geometric_errors(x, np.zeros((3, 3)), np.zeros(18), out)
    np.testing.assert_allclose(out[:, 0], (0.0, 0.0, math.sin(0.3)), atol=1e-15)
    np.testing.assert_allclose(out[:, 1], (0.1, -0.2, 0.4), atol=1e-15)
    np.testing.assert_allclose(out[:, 2], 0.0, atol=1e-15)


def test_geometric_errors_agree_with_euler_errors_to_first_order():
    """Desired angles of order 1e-2, angle errors of order 1e-4: e_R equals the Euler-angle error up to
    terms of order |error| |angle| (1e-6)."""
    rng = np.random.default_rng(1)
    att = np.zeros((3, 3))
    att[:, 0] = 1e-2 * rng.normal(size=3)
    x = measurement(attitude=att[:, 0] + 1e-4 * rng.normal(size=3))
    geo, eul = np.zeros((3, 3)), np.zeros((3, 3))
    geometric_errors(x, att, np.zeros(18), geo)
    euler_errors(x, att, None, eul)
    assert np.abs(eul[:, 0]).min() > 1e-5
    np.testing.assert_allclose(geo[:, 0], eul[:, 0], atol=5e-6)


def _rot(phi, theta, psi):
    cf, sf, ct, st, cp, sp = (
        math.cos(phi),
        math.sin(phi),
        math.cos(theta),
        math.sin(theta),
        math.cos(psi),
        math.sin(psi),
    )
    return (
        np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
        @ np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
        @ np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
    )


def test_se3_matches_an_independent_implementation_of_lee_et_al():
    """se3 without observer, normal scenario, 0.2 s, believing its rotors unlimited: the kernel's U equals
    Lee's law written out with numpy matrices (PD force, ZYX R_d from the filtered commands,
    f = F_des . R e3, the SO(3) moment) on the paper's plant stepped by RK4, to round-off."""
    d = presets.design("se3-observer")
    co, ko, ci, ki = d.outer.surface.c3, d.outer.law_params["k"], d.inner.surface.c3, d.inner.law_params["k"]
    m, g, inertia, wn, dt, n = 2.0, 9.8, np.array([0.0021, 0.0021, 0.0036]), presets.COMMAND_FILTER_WN, 1e-3, 200

    def deriv(x, u):
        p, q, r = x[9:12]
        acc = u[0] / m * _rot(*x[3:6])[:, 2] - (0.0, 0.0, g)
        ang = (
            np.array(
                [
                    (inertia[1] - inertia[2]) * q * r,
                    (inertia[2] - inertia[0]) * p * r,
                    (inertia[0] - inertia[1]) * p * q,
                ]
            )
            + u[1:]
        ) / inertia
        return np.concatenate([x[6:12], acc, ang])

    w5, w10 = math.pi / 5, math.pi / 10
    x, filt, expected = np.array([0.2, -0.2, 0, 0, 0, 0.2, 0, 0, 0, 0, 0, 0.0]), np.zeros((2, 2)), []
    for k in range(n + 1):
        t = k * dt
        pos = np.array([math.sin(w5 * t), math.cos(w10 * t) - 1, t + 0.5])
        vel = np.array([w5 * math.cos(w5 * t), -w10 * math.sin(w10 * t), 1.0])
        acc = np.array([-w5 * w5 * math.sin(w5 * t), -w10 * w10 * math.cos(w10 * t), 0.0])
        ux, uy, uz = m * (acc - co * (x[6:9] - vel) - ko * (x[:3] - pos) + (0.0, 0.0, g))
        theta_c = math.atan(ux / uz)
        phi_c = math.atan(math.cos(theta_c) * -uy / uz)
        f = uz / (math.cos(theta_c) * math.cos(phi_c)) * (_rot(phi_c, theta_c, 0.0)[:, 2] @ _rot(*x[3:6])[:, 2])
        if k == 0:
            filt[:, 0] = x[3:5]
        fdd = wn * wn * (np.array([phi_c, theta_c]) - filt[:, 0]) - 2 * wn * filt[:, 1]
        q = _rot(*x[3:6]).T @ _rot(filt[0, 0], filt[1, 0], 0.0)
        om, om_d, om_dd = x[9:12], np.array([*filt[:, 1], 0.0]), np.array([*fdd, 0.0])
        e_r = 0.5 * np.array([q[1, 2] - q[2, 1], q[2, 0] - q[0, 2], q[0, 1] - q[1, 0]])
        moment = (
            -inertia * (ki * e_r + ci * (om - q @ om_d))
            + np.cross(om, inertia * om)
            - inertia * (np.cross(om, q @ om_d) - q @ om_dd)
        )
        u = np.array([f, *moment])
        expected.append(u)
        filt[:, 1] += dt * fdd
        filt[:, 0] += dt * filt[:, 1]
        k1 = deriv(x, u)
        k2 = deriv(x + 0.5 * dt * k1, u)
        k3 = deriv(x + 0.5 * dt * k2, u)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + deriv(x + dt * k3, u))
    cfg = scenario_config("normal", "se3-observer").model_dump()
    cfg["simulation"]["duration"] = n * dt
    cfg["model"].update(rotor_min=-1e9, rotor_max=1e9)  # Lee's law unclipped: a belief without rotor limits
    series = simulate_grid({"n": {"se3": Config(**cfg)}}).runs["n"]["se3"].series
    got = np.stack([series[c] for c in ("U1", "U2", "U3", "U4")], axis=1)
    np.testing.assert_allclose(got, np.array(expected), rtol=0, atol=1e-10)
    assert np.abs(got[:, 1:]).max() > 0.1  # the attitude loop is working, not trivially zero


def test_geometric_design_refuses_the_funnel_transform():
    se3 = presets.design("se3")
    with pytest.raises(ValueError, match="raw transform"):
        Design("x", se3.outer, presets.design("ppstsmc").inner, attitude="geometric")
    assert se3.codes()["attitude"] == 1 and presets.design("pid").codes()["attitude"] == 0


# --- closed loop ------------------------------------------------------------------------------------
def test_every_controller_holds_hover_without_disturbance():
    """Exact model, no disturbance, start on a hover point: every error stays below 1e-7 for 3 s (round-off level)."""
    start = {"position": (1.0, -1.0, 2.0), "attitude": (0.0, 0.0, 0.3)}
    ref = {"kind": "hover", "params": {"x": 1.0, "y": -1.0, "z": 2.0, "psi": 0.3}}
    configs = {
        "hover": {
            n: Config(controller={"name": n}, reference=ref, initial=start, simulation={"duration": 3.0}) for n in ALL
        }
    }
    study = simulate_grid(configs, record=True)
    for name, outcome in study.runs["hover"].items():
        assert outcome.metrics["status"] == "ok", name
        worst = max(np.abs(outcome.series["e_" + c]).max() for c in L.CHANNELS)
        assert worst < 1e-7, (name, worst)
        assert len(outcome.series["t"]) == 3001


@pytest.fixture(scope="module")
def seed_runs():
    """Every controller in both paper scenarios (20 s), one batch."""
    configs = {s: {n: scenario_config(s, n) for n in ALL} for s in SCENARIOS}
    return {
        s: {n: o.metrics for n, o in ctrls.items()} for s, ctrls in simulate_grid(configs, record=False).runs.items()
    }


@pytest.fixture(scope="module")
def budget_runs():
    """Every base controller, with either gain set, in both paper scenarios on rotors of the tuning budget."""
    base = Config(plant={"rotor_min": presets.ROTOR_BUDGET[0], "rotor_max": presets.ROTOR_BUDGET[1]})
    configs = {s: {n: scenario_config(s, n, base) for n in BASES + PAPER_TUNED + OBSERVERLESS} for s in SCENARIOS}
    return {
        s: {n: o.metrics for n, o in ctrls.items()} for s, ctrls in simulate_grid(configs, record=False).runs.items()
    }


def test_every_controller_tracks_the_seed_trajectory(seed_runs):
    """The paper's scenarios (unlimited rotors, as in the paper): the paper-tuned controllers track to within
    about a centimetre, and the proposed controller's ablations never diverge. (The robust defaults were
    tuned on [0, 15] N rotors, and here the belief keeps the vehicle's 15 N. Every default flies on the
    budget's rotors, below.)"""
    for scenario, results in seed_runs.items():
        for name, m in results.items():
            if name in PAPER_TUNED or name.startswith("ppstsmc-"):
                assert m["status"] in ("ok", "funnel_exit"), (scenario, name, m["status"])  # never diverges
            if name in PAPER_TUNED:  # the tuned controllers track to within about a centimetre on average
                assert m["status"] == "ok", (scenario, name)
                assert max(m["mean_abs_error"][c] for c in ("x", "y", "z", "psi")) < 0.02, (scenario, name)


def test_every_default_tracks_the_seed_trajectory_on_the_budgets_rotors(budget_runs):
    """On the [0, 15] N rotors they were tuned on, every base controller succeeds in both paper scenarios
    with either gain set and tracks to within about a centimetre; without its observer each baseline
    still flies to the end within 6 cm."""
    for scenario, results in budget_runs.items():
        for name, m in results.items():
            assert m["status"] == "ok", (scenario, name, m["status"])
            worst = max(m["mean_abs_error"][c] for c in ("x", "y", "z", "psi"))
            if name in OBSERVERLESS:
                assert worst < 0.06, (scenario, name)
            else:
                assert m["success"] and worst < 0.02, (scenario, name)


def test_seed_tuned_gains_respect_the_shared_budget(seed_runs):
    """Every base controller's paper-tuned gains meet the budget they were tuned under, in both seed
    scenarios (unlimited rotors)."""
    for name in PAPER_TUNED:
        for s in SCENARIOS:
            assert failure(seed_runs[s][name]) == "", (name, s)


def test_robust_defaults_respect_the_shared_budget_on_its_rotors(budget_runs):
    """Every base controller's robust default gains keep the budget (success, tilt at most 0.6 rad) in
    both paper scenarios on the [0, 15] N rotors of their tuning."""
    for name in BASES:
        for s in SCENARIOS:
            assert failure(budget_runs[s][name]) == "", (name, s)


@pytest.mark.parametrize("suffix", ["", presets.PAPER_TUNED_SUFFIX])
def test_seed_claim_ratios(seed_runs, suffix):
    """Each gain set's baselines are compared with the proposed controller of the same gain set."""
    normal = seed_runs["normal"]
    claim = paper_claim(normal)
    for name in (f"eerl{suffix}", f"ifpprl{suffix}"):
        r = claim[name]["ratios"]
        proposed = normal[f"ppstsmc{suffix}"]
        assert proposed["status"] == "ok" and None not in proposed["rise_time"].values()
        assert r["x"] == pytest.approx(normal[name]["mean_abs_error"]["x"] / proposed["mean_abs_error"]["x"])
        # a column the baseline has no figure for (it never rose: IFPRRL's robust gains diverge here) counts
        # for the proposed controller
        assert claim[name]["proposed_better_in_every_column"] == all(v is None or v > 1 for v in r.values())
        assert claim[name]["baseline_diverged"] == normal[name]["diverged"]


# --- ablations: exactly one ingredient, read from the assembled configuration -----------------------
INGREDIENTS = {
    "transform": None,  # structure codes outer_transform, inner_transform
    "funnel parameters": slice(G_RHO0, G_DMINUS + 1),
    "surface": slice(G_C1, G_A + 1),
    "reaching law": slice(G_R0, G_R0 + N_REACH),
    "observer": slice(G_LOBS, G_LOBS + 1),
    "funnel options": slice(G_START, G_WDECAY + 1),
    "antiwindup": slice(G_HOLD, G_HOLD + 1),
}


def _differences(a: str, b: str) -> set:
    sa, sb = build_spec(Config(controller={"name": a})), build_spec(Config(controller={"name": b}))
    pa, pb = sa.params, sb.params
    transforms = [cascade.CP_OUTER_TRANSFORM, cascade.CP_INNER_TRANSFORM]
    laws = [cascade.CP_OUTER_LAW, cascade.CP_INNER_LAW, cascade.CP_ATTITUDE]
    changed = {"transform"} if not np.array_equal(pa[transforms], pb[transforms]) else set()
    if sa.structure != sb.structure or not np.array_equal(pa[laws], pb[laws]):
        changed.add("other structure")
    ga, gb = cascade.gain_rows(pa), cascade.gain_rows(pb)
    for what, cols in INGREDIENTS.items():
        if cols is not None and not np.array_equal(ga[:, cols], gb[:, cols]):
            changed.add(what)
    if not np.array_equal(cascade.settings(pa), cascade.settings(pb)):
        changed.add("ctrl")
    for field in ("plant", "model", "ref", "dist", "x0"):
        if not np.array_equal(getattr(sa, field), getattr(sb, field)):
            changed.add(field)
    return changed


@pytest.mark.parametrize(
    "ablation, ingredient",
    [
        ("ppstsmc-funnel", "transform"),
        ("ppstsmc-surface", "surface"),
        ("ppstsmc-expgain", "reaching law"),
        ("ppstsmc-observer", "observer"),
        ("ppstsmc-freestart", "funnel options"),
        ("ppstsmc-satwiden", "funnel options"),
        ("ppstsmc-recovery", "funnel options"),
        ("ppstsmc-antiwindup", "antiwindup"),
        ("eerl-observer", "observer"),
        ("ifpprl-observer", "observer"),
        ("pid-observer", "observer"),
        ("se3-observer", "observer"),
        ("sta-observer", "observer"),
    ],
)
def test_ablation_changes_exactly_one_ingredient(ablation, ingredient):
    base = ablation.rsplit("-", 1)[0]
    assert _differences(base, ablation) == {ingredient}


def test_ablations_change_the_expected_slots():
    full = cascade.gain_rows(build_spec(Config(controller={"name": "ppstsmc"})).params)
    surface = cascade.gain_rows(build_spec(Config(controller={"name": "ppstsmc-surface"})).params)
    expgain = cascade.gain_rows(build_spec(Config(controller={"name": "ppstsmc-expgain"})).params)
    assert np.all(full[:, G_C1] > 0) and np.all(surface[:, [G_C1, G_C4]] == 0)
    np.testing.assert_array_equal(surface[:, G_C3], full[:, G_C3])  # the slope is kept
    assert np.all(full[:, G_R0 + 3] == 1.0) and np.all(expgain[:, G_R0 + 3] == 0.0)  # beta


def test_every_controller_is_judged_against_the_same_prescribed_funnel():
    """The monitor's funnel of every named controller, the LQR's too, is the proposed controller's."""
    ref = build_spec(Config(controller={"name": "ppstsmc"})).funnel
    for name in CONTROLLERS:
        np.testing.assert_array_equal(build_spec(Config(controller={"name": name})).funnel, ref, err_msg=name)


def test_baselines_share_the_funnel_used_for_monitoring():
    ref = cascade.gain_rows(build_spec(Config(controller={"name": "ppstsmc"})).params)[
        :, INGREDIENTS["funnel parameters"]
    ]
    for name in BASES:
        gains = cascade.gain_rows(build_spec(Config(controller={"name": name})).params)
        np.testing.assert_array_equal(gains[:, INGREDIENTS["funnel parameters"]], ref)


def test_a_baseline_that_never_rises_loses_that_column_of_the_seed_claim():
    from quadtrack.reports.tables import paper_claim

    def metrics(err, rise_min, rise_max, never=()):
        return {
            "mean_abs_error": {c: err for c in ("x", "y", "z", "psi")},
            "diverged": False,
            "rise_time": {"min": rise_min, "max": rise_max, "never": list(never)},
        }

    claim = paper_claim(
        {
            "ppstsmc": metrics(0.001, 0.05, 0.5),
            "eerl": metrics(0.002, 0.1, None, ["psi"]),
            "ifpprl": metrics(0.002, 0.1, 0.4),
        }
    )
    assert claim["eerl"]["ratios"]["max"] is None and claim["eerl"]["proposed_better_in_every_column"]
    assert not claim["ifpprl"]["proposed_better_in_every_column"]  # its max rise 0.4 s beats 0.5 s
