"""The incremental (INDI) inner loop (control/indi.py): its filter against its transfer function, its
actuator model, one step of the loop computed by hand, the disturbance it estimates on a known plant,
one estimate per loop (INDI or the observer), and every preset without it unchanged."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

import quadtrack
from quadtrack.config import Config, build_spec
from quadtrack.control import cascade, indi
from quadtrack.control.cascade_slots import (
    G_INDI_DELAY,
    G_INDI_TAU,
    G_INDI_WN,
    G_LOBS,
    N_INDI_DELAY,
)
from quadtrack.control.design import Design, Indi, Loop, Surface
from quadtrack.control.presets import PAPER_FUNNELS_INNER, PAPER_FUNNELS_OUTER, PRESETS, design
from quadtrack.core.layout import DG_DHAT, DG_U, MS_EULER_RATE, MS_OMEGA, N_DIAG, N_MEAS, P_IX, P_IY, P_IZ
from quadtrack.model.dynamics import drift, rigid_body

WN, DT = 50.0, 1e-3


def _filter_matrices(wn, dt):
    """Ad = exp(A dt) and Bd = int_0^dt exp(A s) ds B of H(s) = wn^2 / (s^2 + sqrt 2 wn s + wn^2), by the
    matrix exponential of the augmented system (van Loan)."""
    m = np.zeros((3, 3))
    m[:2, :2] = [[0.0, 1.0], [-(wn**2), -math.sqrt(2.0) * wn]]
    m[1, 2] = wn**2
    e = expm(m * dt)
    return e[:2, :2], e[:2, 2]


def test_the_filter_step_is_the_exact_discretisation_of_the_butterworth():
    for wn, dt in ((WN, DT), (300.0, 2e-3), (5.0, 1e-4)):
        ad, bd = _filter_matrices(wn, dt)
        got = indi.filter_coefficients(wn, dt)
        np.testing.assert_allclose(got, [ad[0, 0], ad[0, 1], ad[1, 0], ad[1, 1], bd[0], bd[1]], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("w", [5.0, 30.0, 50.0, 150.0])
def test_the_filters_gain_and_phase_follow_its_transfer_function(w):
    """A sine of frequency w through the filter, its steady response fitted by least squares: y against
    H(jw) and y' against jw H(jw). The input is held over the period that ends at the sample: the step
    is x_k = Ad x_(k-1) + Bd u_k, of transfer function z (zI - Ad)^-1 Bd, which the fit matches to 1e-6;
    it leads H by about half a period, and is H to within that phase and 1 % of gain."""
    cfg = np.array(indi.filter_coefficients(WN, DT))
    n = int(round(40.0 / WN / DT)) + 4 * int(round(2 * math.pi / w / DT))
    t = DT * np.arange(n)
    state = np.zeros(2)
    out = np.zeros((n, 2))
    for k in range(n):
        indi.filter_step(state, 0, math.sin(w * t[k]), cfg, 0)
        out[k] = state
    keep = t > 40.0 / WN  # past the transient
    basis = np.column_stack([np.sin(w * t[keep]), np.cos(w * t[keep])])
    h = WN**2 / ((1j * w) ** 2 + math.sqrt(2.0) * WN * 1j * w + WN**2)
    ad, bd = _filter_matrices(WN, DT)
    z = np.exp(1j * w * DT)
    discrete = z * np.linalg.solve(z * np.eye(2) - ad, bd)
    for col, expected in ((0, h), (1, 1j * w * h)):
        (a, b), *_ = np.linalg.lstsq(basis, out[keep, col], rcond=None)
        measured = complex(a, b)  # a sin + b cos = Im((a + j b) e^(j w t))
        assert abs(measured / discrete[col] - 1.0) < 1e-6, (col, measured, discrete[col])
        assert abs(abs(measured) / abs(expected) - 1.0) < 0.01
        assert 0.0 < np.angle(measured / expected) < w * DT


def test_the_filter_has_unit_dc_gain_and_its_rate_is_the_signals_derivative():
    cfg = np.array(indi.filter_coefficients(WN, DT))
    state = np.zeros(2)
    for k in range(3000):  # a sampled ramp of slope 2: y' settles at the slope, to (wn dt)^2 / 12 of it
        indi.filter_step(state, 0, 2.0 * k * DT, cfg, 0)
    assert state[1] == pytest.approx(2.0 * (1.0 - (WN * DT) ** 2 / 12.0), rel=1e-5)
    state[:] = 0.0
    for _ in range(3000):
        indi.filter_step(state, 0, 0.7, cfg, 0)
    assert state[0] == pytest.approx(0.7, rel=1e-12) and abs(state[1]) < 1e-12


def test_the_actuator_model_delays_then_lags_the_torque():
    """Delay n = 2, then u_act -> d u_act + (1 - d) u_line with d = exp(-dt / tau_m): a torque commanded
    at step 0 reaches the lag at step 2."""
    tau, n = 0.02, 2
    d = indi.lag_decay(tau, DT)
    assert d == pytest.approx(math.exp(-DT / tau), rel=1e-15) and indi.lag_decay(0.0, DT) == 0.0
    state = np.zeros(1 + N_INDI_DELAY)
    acts = []
    for u in (1.0, 2.0, 3.0, 4.0, 5.0):
        indi.actuator_step(state, 0, 1, n, d, u)
        acts.append(state[0])
    expected, a = [], 0.0
    for u_line in (0.0, 0.0, 1.0, 2.0, 3.0):
        a = d * a + (1 - d) * u_line
        expected.append(a)
    np.testing.assert_allclose(acts, expected, rtol=1e-15)
    state[:] = 0.0
    indi.actuator_step(state, 0, 1, 0, 0.0, 1.5)  # no delay, no lag: the torque itself
    assert state[0] == 1.5


def _design(indi_loop: Indi, observer_gain: float = 0.0) -> Design:
    """A PD cascade on Euler errors (the ``pd`` law, s = e' + c e), INDI or not in its attitude loop."""
    outer = Loop("raw", "pd", {"k": 4.0}, Surface(c3=3.0), PAPER_FUNNELS_OUTER, 2.0)
    inner = Loop("raw", "pd", {"k": 400.0}, Surface(c3=40.0), PAPER_FUNNELS_INNER, observer_gain, indi=indi_loop)
    return Design("pd-indi", outer, inner)


def _controller(d: Design, model):
    params = d.params(Config().controller.array("paper"), model)  # the default loop settings C_*: the clip mixing
    cfg, state = np.zeros(cascade.N_CFG), np.zeros(cascade.N_MEMORY)
    cascade.setup(params, model, DT, cfg)
    return params, cfg, state, cascade.workspace(params)


def _measurement(rates, angles=(0.05, -0.03, 0.2)):
    meas = np.zeros(N_MEAS)
    meas[3:6] = angles
    meas[MS_EULER_RATE : MS_EULER_RATE + 3] = rates
    meas[MS_OMEGA : MS_OMEGA + 3] = rates
    meas[15:24] = np.eye(3).ravel()
    return meas


def test_one_step_of_the_loop_is_the_hand_computed_incremental_inversion():
    """From rest on the rates w0, a step measured w1: the rate filter's y' is -a10 (w1 - w0) (Ad, Bd by
    the matrix exponential); the actuator model and its filter start at the torque u0 = -f0 / G that
    holds w0 (f0 the belief's drift there) and stay on it; so INDI's estimate is y' - f1 - G u0 and its
    torque the same law's without any estimate minus that estimate over G, f1 the drift at w1."""
    model = build_spec(Config()).model
    w0, w1 = np.array([0.1, -0.2, 0.05]), np.array([0.4, -0.1, -0.15])
    ad, _ = _filter_matrices(WN, DT)
    rate_dot_f = -ad[1, 0] * (w1 - w0)
    f0, f1 = np.zeros(6), np.zeros(6)
    drift(_measurement(w0), rigid_body(model), f0)
    drift(_measurement(w1), rigid_body(model), f1)
    gain = 1.0 / model[[P_IX, P_IY, P_IZ]]  # G = 1 / I of the belief
    d_hat = rate_dot_f - f1[3:] - gain * (-f0[3:] / gain)
    r = np.zeros((4, 3))
    r[:, 0] = 0.01, 0.02, 0.03, 0.1
    u = {}
    for name, loop in (("indi", Indi(WN, 0.02, 2)), ("plain", Indi())):
        params, cfg, state, work = _controller(_design(loop), model)
        cascade.reset(params, cfg, state, _measurement(w0), 0.0)
        diag = np.zeros(N_DIAG)
        cascade.step(params, cfg, state, DT, _measurement(w1), r, np.zeros(4), diag, work)
        u[name] = diag[DG_U + 1 : DG_U + 4].copy()
        if name == "indi":
            np.testing.assert_allclose(diag[DG_DHAT + 3 : DG_DHAT + 6], d_hat, rtol=1e-12)
    np.testing.assert_allclose(u["indi"], u["plain"] - d_hat / gain, rtol=1e-10, atol=1e-12)
    assert np.all(np.abs(u["indi"] - u["plain"]) > 1e-4)  # a change far above the tolerance
    assert np.all(np.abs(f0[3:5]) > 1e-3)  # the start's roll and pitch torques are not zero (yaw's is: Ix = Iy)


def _step_disturbed(inner: dict, name: str = "se3") -> "quadtrack.Run":
    """Hover on the paper's plant (instant rotors) with a step of 3 rad/s^2 on roll from t = 1 s."""
    return quadtrack.simulate(
        {
            "controller": {"name": name, "inner": inner},
            "reference": {"kind": "hover"},
            "disturbance": {"kind": "step", "channels": ["phi"], "amplitude": 3.0, "t_on": 1.0},
            "initial": {"position": [0.0, 0.0, 0.0], "attitude": [0.0, 0.0, 0.0]},
            "simulation": {"duration": 3.0},
        }
    )


def test_on_a_known_plant_indi_estimates_the_disturbance_and_removes_the_pd_laws_offset():
    """The paper's plant with instant rotors, believed exactly (tau_m = 0, no delay): a constant
    disturbance of 3 rad/s^2 on roll leaves SE(3)'s PD attitude law without an estimate an offset of
    d / k_R; with INDI the estimate converges to d and the offset goes."""
    k = design("se3").inner.law_params["k"]
    plain = _step_disturbed({"observer_gain": 0.0}).series
    with_indi = _step_disturbed({"observer_gain": 0.0, "indi": {"cutoff": 60.0}}).series
    late = plain["t"] > 2.5
    assert np.mean(plain["e_phi"][late]) == pytest.approx(3.0 / k, rel=0.05)  # e'' = -k e - c e' + d
    assert np.max(np.abs(with_indi["e_phi"][late])) < 1e-3 * 3.0 / k
    np.testing.assert_allclose(with_indi["d_hat_phi"][late], 3.0, rtol=1e-3)
    assert np.all(plain["d_hat_phi"] == 0.0)


def test_a_loop_flies_indi_or_the_observer_not_both():
    with pytest.raises(ValueError, match="observer_gain must be 0 in a loop with indi"):
        _design(Indi(WN), observer_gain=1.0)
    with pytest.raises(ValueError, match=r"inner\.observer_gain: must be 0 with indi"):
        Config(controller={"name": "se3", "inner": {"indi": {"cutoff": 50.0}}})
    with pytest.raises(ValueError, match="indi is a piece of the attitude"):
        Design("x", _design(Indi(WN)).inner, _design(Indi()).inner)
    with pytest.raises(ValueError, match=r"inner\.indi\.delay: out of range \(got 11; allowed 0 <= delay <= 10\)"):
        Config(controller={"name": "se3", "inner": {"observer_gain": 0.0, "indi": {"cutoff": 50.0, "delay": 11}}})


def test_with_indi_on_the_compiled_loop_uses_its_estimate_not_the_observers():
    """A parameter row made by hand with both INDI and an observer gain: the step flies INDI's estimate
    and the observer's gain changes nothing."""
    model = build_spec(Config()).model
    w0, w1 = np.array([0.1, -0.2, 0.05]), np.array([0.4, -0.1, -0.15])
    out = []
    for lobs in (0.0, 25.0):
        params, cfg, state, work = _controller(_design(Indi(WN, 0.01, 1)), model)
        cascade.gain_rows(params)[3:, G_LOBS] = lobs
        cascade.reset(params, cfg, state, _measurement(w0), 0.0)
        diag = np.zeros(N_DIAG)
        for k in (1, 2, 3):
            cascade.step(params, cfg, state, k * DT, _measurement(w1 * k), np.zeros((4, 3)), np.zeros(4), diag, work)
        out.append(diag[DG_U + 1 : DG_U + 4].copy())
    np.testing.assert_array_equal(out[0], out[1])


def test_indi_is_off_in_every_preset_but_the_indi_ones_and_its_model_alone_changes_nothing():
    """Every other preset writes zeros to the INDI slots, and an actuator model without a cutoff flies
    the preset value for value (the step reads the slots only with the cutoff on)."""
    for name, make in PRESETS.items():
        d = make()
        on = getattr(d.inner, "indi", Indi()).on
        assert on == name.startswith(("ppstsmc-lag-indi", "se3-indi")), name
        if d.module == "cascade" and not on:
            assert not d.gain_rows()[:, [G_INDI_WN, G_INDI_TAU, G_INDI_DELAY]].any(), name
    idle = {"indi": {"tau_m": 0.03, "delay": 4}}
    configs = [
        {"controller": {"name": "ppstsmc-lag", "inner": inner}, "simulation": {"duration": 2.0}} for inner in ({}, idle)
    ]
    assert build_spec(Config(**configs[1])).params[cascade.CP_GAINS :].any()
    runs = quadtrack.simulate_many(configs, record=True)
    assert runs[0].metrics == runs[1].metrics
    for column, values in runs[0].series.items():
        np.testing.assert_array_equal(values, runs[1].series[column], err_msg=column)


def test_a_tuned_indi_loop_is_written_with_its_cutoff_and_read_back():
    """The tuner's overrides of an INDI design carry its INDI settings (the cutoff is a tuned gain), and
    the configuration made of them builds the same design."""
    from quadtrack.studies.tuning import overrides

    base = design("se3-indi")
    tuned = replace(base, inner=replace(base.inner, indi=Indi(123.0, 0.01, 3)))
    table = overrides(tuned)
    assert table["inner"]["indi"] == {"cutoff": 123.0, "tau_m": 0.01, "delay": 3} and "indi" not in table["outer"]
    assert Config(controller={"name": "se3-indi", **table}).controller.design() == tuned
