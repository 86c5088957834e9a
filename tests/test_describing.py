"""The describing functions of control/describing.py against the first Fourier coefficients of the compiled
laws of control/reaching.py, the harmonic balance's root against the closed form and a direct integration,
the channel read from a configuration, and ``quadtrack analyze``."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

import quadtrack
from quadtrack.cli import main
from quadtrack.config import build_spec
from quadtrack.config.feasibility import channel, predicted_oscillation, start_amplitude
from quadtrack.control import cascade, reaching
from quadtrack.control import describing as D
from quadtrack.control.cascade_slots import G_R0, G_RHO0, G_START, N_GAIN
from quadtrack.control.controllers import ROBUST, SE3, STA
from quadtrack.studies import describing as S


def _row(*params):
    g = np.zeros(N_GAIN)
    g[G_R0 : G_R0 + len(params)] = params
    return g


def _harmonic(f, a, breaks):
    """N = -(b1 + j a1) / a of u(theta) along s = a sin theta, by adaptive quadrature between breaks."""
    parts = list(zip(breaks[:-1], breaks[1:]))
    b1 = sum(quad(lambda t: f(t) * math.sin(t), lo, hi, epsabs=1e-12, epsrel=1e-11, limit=400)[0] for lo, hi in parts)
    a1 = sum(quad(lambda t: f(t) * math.cos(t), lo, hi, epsabs=1e-12, epsrel=1e-11, limit=400)[0] for lo, hi in parts)
    return -(b1 + 1j * a1) / (math.pi * a)


def _sta_family(law, g, a, w, cap=None):
    """N = P - j Q / w of a super-twisting law from its compiled proportional output (the target s' at
    state 0) and its state's rate; ``cap`` the amplitude where the law has a kink."""
    breaks = [0.0, math.pi, 2 * math.pi]
    if cap is not None and a > cap:
        c = math.asin(cap / a)
        breaks = sorted([0.0, c, math.pi - c, math.pi, math.pi + c, 2 * math.pi - c, 2 * math.pi])
    p = _harmonic(lambda t: -law(a * math.sin(t), 0.0, g, 0.0)[0], a, breaks)
    q = _harmonic(lambda t: -law(a * math.sin(t), 0.0, g, 0.0)[1], a, breaks)
    return -(p - 1j * q / w)


@pytest.mark.parametrize("a", [1e-3, 0.3, 2.0, 9.0])
def test_the_exponential_law_against_its_fourier_coefficient(a):
    params, w = (1.0, 17.3, 118.0, 1.0), 60.0
    want = _sta_family(reaching.exponential_super_twisting, _row(*params), a, w)
    got = D.describing_function("exp_super_twisting", params, a, np.array([w]))[0]
    assert abs(got - want) <= 1e-6 * abs(want)


@pytest.mark.parametrize("a", [0.5, 2.0, 10.0, 80.0])
def test_the_capped_law_against_its_fourier_coefficient(a):
    params = (1.0, 17.3, 118.0, 1.0, 4.23)
    cap = (math.log(4.23) / 1.0) ** 2
    want = _sta_family(reaching.capped_exponential_super_twisting, _row(*params), a, 60.0, cap)
    got = D.describing_function("capped_super_twisting", params, a, np.array([60.0]))[0]
    assert abs(got - want) <= 1e-6 * abs(want)


@pytest.mark.parametrize("a", [0.01, 0.7, 20.0])
def test_the_generalized_law_against_its_fourier_coefficient(a):
    params, w = (12.0, 300.0, 0.8), 45.0
    want = _sta_family(reaching.generalized_super_twisting, _row(*params), a, w)
    got = D.describing_function("gsta", params, a, np.array([w]))[0]
    assert abs(got - want) <= 1e-6 * abs(want)


def test_the_classic_law_and_the_relay_have_their_closed_forms():
    a, w = 0.37, 45.0
    assert D.power_df(0.0, a) == pytest.approx(4.0 / (math.pi * a), rel=1e-12)
    assert D.power_df(0.5, 1.0) == pytest.approx(D.DF_C1, abs=1e-4)
    assert D.power_df(1.0, 3.0) == pytest.approx(1.0, rel=1e-12)
    got = D.describing_function("exp_super_twisting", (1.0, 30.0, 440.0, 0.0), a, np.array([w]))[0]
    assert got == pytest.approx(D.sta_df(30.0, 440.0, a, w), rel=1e-12)
    want = _sta_family(reaching.exponential_super_twisting, _row(1.0, 30.0, 440.0, 0.0), a, w)
    assert abs(got - want) <= 1e-6 * abs(want)


def test_the_static_and_two_input_laws_against_their_fourier_coefficients():
    a, w, c = 0.8, 70.0, 25.0
    params = (0.5, 40.0, 3.0, 0.6, 1.8)
    want = _harmonic(
        lambda t: reaching.fixed_time_power(a * math.sin(t), 0.0, _row(*params), 0.0)[0], a, [0, math.pi, 2 * math.pi]
    )
    got = D.describing_function("ifpprl", params, a, np.array([w]))[0]
    assert abs(got - want) <= 1e-6 * abs(want)
    params = (120.0, 0.2, 2.1, 1.9, 1e-6)
    psi, amp_e = math.atan2(w, c), a / math.hypot(w, c)

    def eerl(t):
        return reaching.enhanced_exponential(a * math.sin(t), amp_e * math.sin(t - psi), _row(*params), 0.0)[0]

    want = _harmonic(eerl, a, sorted([0.0, psi, math.pi, psi + math.pi, 2 * math.pi]))
    got = D.describing_function("eerl", params, a, np.array([w]), c)[0]
    assert abs(got - want) <= 1e-6 * abs(want)
    # the linear laws: s' = -k e = -k s / (jw + c), and the PI's integral
    assert D.describing_function("pd", (5.0,), a, np.array([w]), c)[0] == pytest.approx(5.0 / (1j * w + c))
    assert D.describing_function("pi", (5.0, 7.0), a, np.array([w]))[0] == pytest.approx(5.0 - 7j / w)


@pytest.mark.parametrize("amp", [0.5, 1.5, 3.0, 10.0])
def test_the_rotor_limits_against_their_fourier_coefficient(amp):
    knees = ((0.5, 1.0), (0.5, 2.0))

    def realised(t):
        x = amp * math.sin(t)
        return -sum(w * min(max(x, -d), d) for w, d in knees)  # u = -N s: the map's output, signed

    breaks = sorted({0.0, math.pi, 2 * math.pi} | {b for _, d in knees if d < amp for b in _kinks(d / amp)})
    want = _harmonic(realised, amp, breaks)
    assert D.saturation_df(knees, np.array([amp]))[0] == pytest.approx(want.real, rel=1e-9)
    assert abs(want.imag) < 1e-12


def _kinks(x):
    t = math.asin(x)
    return (t, math.pi - t, math.pi + t, 2 * math.pi - t)


def test_the_harmonic_balance_without_delay_is_the_closed_form():
    """Levant's law on s' = u through a first-order lag (c = 0): a = 1.309 tau^2 k2^2 / k1^2,
    w = 0.986 k1 / (tau sqrt k2), the coefficients to their 4 digits; a delay adds phase lag: a larger cycle."""
    k1, k2, tau = 30.0, 440.0, 0.015
    (cycle,) = D.limit_cycles(D.Channel("exp_super_twisting", (1.0, k1, k2, 0.0), 0.0, tau, 0.0))
    assert cycle.attracting
    assert cycle.a == pytest.approx(1.309 * tau**2 * k2**2 / k1**2, rel=2e-4)
    assert cycle.w == pytest.approx(0.986 * k1 / (tau * math.sqrt(k2)), rel=3e-4)
    (delayed,) = D.limit_cycles(D.Channel("exp_super_twisting", (1.0, k1, k2, 0.0), 0.0, tau, 0.005))
    assert delayed.a > cycle.a and delayed.w < cycle.w


@pytest.mark.parametrize("name", ["sta", "ppstsmc-lag", "ifpprl"])
def test_a_predicted_cycle_is_a_root_of_the_harmonic_balance(name):
    """1 + L(a, jw) = 0 at the cycle found by the scan, and L's parts by hand at one point."""
    ch = channel(build_spec(S.sweep_config(name, 0.015, 2)), 0.001, 3)
    cycle = D.predict(ch).cycle
    assert cycle is not None and cycle.attracting
    assert abs(1.0 + ch.loop(cycle.a, np.array([cycle.w]))[0]) < 1e-6
    p, n = 1j * cycle.w, D.describing_function(ch.law, ch.params, cycle.a, np.array([cycle.w]), ch.c)[0]
    g, h = np.exp(-p * ch.delay) / (ch.tau * p + 1.0), ch.observer / (p + ch.observer)
    if not ch.knees or abs(ch.c * p + n * (p + ch.c)) * cycle.a / abs(p + ch.c) < 0.5 * ch.knees[0][1]:
        assert ch.loop(cycle.a, np.array([cycle.w]))[0] == pytest.approx(
            g / (1 + h * (g - 1)) * (ch.c * p + n * (p + ch.c)) / p**2, rel=1e-9
        )


def test_the_predicted_cycle_of_a_lag_plant_against_its_integration():
    """Levant's law on s' = u through a first-order lag and a delay of 2 ms, integrated directly: the
    amplitude within a factor 1.5 and the frequency within 25 % of the harmonic balance's."""
    k1, k2, tau, delay = 30.0, 440.0, 0.015, 0.002
    (cycle,) = D.limit_cycles(D.Channel("exp_super_twisting", (1.0, k1, k2, 0.0), 0.0, tau, delay))
    dt, steps = 1e-4, 40000
    lag = int(round(delay / dt))
    s, v, y = 0.05, 0.0, 0.0
    hist = [0.0] * (lag + 1)
    trace = np.zeros(steps)
    for i in range(steps):
        u = -k1 * math.sqrt(abs(s)) * math.copysign(1.0, s) + v
        hist.append(u)
        s, v, y = s + dt * y, v - dt * k2 * math.copysign(1.0, s), y + dt * (hist[-1 - lag] - y) / tau
        trace[i] = s
    late = trace[steps // 2 :]
    up = np.flatnonzero((late[:-1] < 0) & (late[1:] >= 0))
    w = 2 * math.pi / (np.mean(np.diff(up)) * dt)
    assert 1 / 1.5 < (np.ptp(late) / 2) / cycle.a < 1.5
    assert abs(w / cycle.w - 1) < 0.25


def test_solve_ivp_agrees_with_the_fixed_step_integration():
    """The same loop without delay by an adaptive integrator against the closed form (a check of the check)."""
    k1, k2, tau = 30.0, 440.0, 0.015

    def rhs(t, x):
        s, v, y = x
        return [y, -k2 * np.sign(s), (-k1 * math.sqrt(abs(s)) * np.sign(s) + v - y) / tau]

    sol = solve_ivp(rhs, (0.0, 3.0), [0.05, 0.0, 0.0], max_step=2e-4, rtol=1e-8, atol=1e-10)
    amp = np.ptp(sol.y[0, sol.t > 2.0]) / 2
    assert 1 / 1.5 < amp / (1.309 * tau**2 * k2**2 / k1**2) < 1.5


def test_the_channel_of_a_configuration_by_hand():
    """sta on the realistic paper vehicle with 10 ms of lag and 3 periods of delay: its inner gains, the
    delay plus half a period, the observer's gain, the rotors' limits (2 kg, 0.2 m arm, 0-15 N rotors:
    the roll torque follows the command to 2 arm m g / 4 = 1.96 N m, then at half slope to 3 N m)."""
    config = S.sweep_config("sta", 0.010, 3)
    ch = channel(build_spec(config), 0.001, 3)
    inner = STA.gain_sets[ROBUST]["inner"]
    assert ch.law == "exp_super_twisting" and ch.params[:4] == (1.0, inner["k1"], inner["k2"], 0.0)
    assert ch.c == pytest.approx(inner["c"]) and ch.observer == pytest.approx(inner["L"])
    assert ch.tau == 0.010 and ch.delay == pytest.approx(0.0035) and ch.funnel is None and ch.rho_inf == 0.05
    ix, g = 0.0021, 9.81
    knee = 2 * 0.2 * 2.0 * g / 4 / ix
    assert [w for w, _ in ch.knees] == [0.5, 0.5]
    assert ch.knees[0][1] == pytest.approx(knee, rel=2e-3)
    assert ch.knees[0][1] + ch.knees[1][1] == pytest.approx(2 * 0.2 * 15.0 / ix, rel=1e-3)


def test_a_linear_law_is_predicted_to_diverge_where_its_margin_is_gone():
    """SE(3)'s PD attitude loop: at rest without lag, unstable with 15 ms and 5 periods (a phase lag beyond
    its lead, which the rotors' limits cannot bound); the analysis of a configuration says so."""
    assert D.predict(channel(build_spec(S.sweep_config("se3", 0.0, 0)), 0.001, 3)) == D.Prediction(True, None, ())
    assert not D.predict(channel(build_spec(S.sweep_config("se3", 0.015, 5)), 0.001, 3)).stable
    (phi,) = S.analyze(S.sweep_config("se3", 0.0, 0), ("phi",))
    assert phi.channel.law == "pd" and phi.prediction.stable
    assert 0.005 < phi.critical_lag < 0.015 and 3 < phi.critical_delay < 7
    assert SE3.attitude == "geometric"


def test_the_oscillation_warning_uses_the_same_prediction():
    spec = build_spec(S.sweep_config("ppstsmc-lag", 0.015, 2))
    want = [D.predict(channel(spec, 0.001, i), start_amplitude(spec, i)).cycle.e for i in (3, 4, 5)]
    assert list(predicted_oscillation(spec, 0.001)) == pytest.approx(want, rel=1e-12)
    diverging = build_spec(S.sweep_config("se3", 0.015, 5))
    assert np.isinf(predicted_oscillation(diverging, 0.001)[:2]).all()


def test_the_start_amplitude_by_hand():
    """s(0) = c e(0) on the raw error (0.05 rad of roll); under the funnel c atanh(e(0) / rho(0)) (delta = 1),
    at most c atanh(G_START), the share of a funnel opened from the first error."""
    spec = build_spec(S.sweep_config("sta", 0.0, 0))
    assert start_amplitude(spec, 3) == pytest.approx(STA.gain_sets[ROBUST]["inner"]["c"] * 0.05)
    spec = build_spec(S.sweep_config("ppstsmc-lag", 0.0, 0))
    g = cascade.gain_rows(spec.params)[3]
    assert 0.05 / g[G_RHO0] < g[G_START]  # inside the prescribed funnel: nothing opened
    assert start_amplitude(spec, 3) == pytest.approx(channel(spec, 0.001, 3).c * math.atanh(0.05 / g[G_RHO0]))
    spec.x0[3] = 0.9 * g[G_RHO0]  # beyond the share: opened to hold e(0) at G_START
    assert start_amplitude(spec, 3) == pytest.approx(channel(spec, 0.001, 3).c * math.atanh(g[G_START]))


def test_measured_cycle_of_a_sine():
    t = np.arange(0.0, 4.0, 0.001)
    a, w, half = S.measured_cycle(t, 0.3 * np.sin(57.0 * t) + 0.05 * np.sin(3 * 57.0 * t) + 0.01)
    assert a == pytest.approx(0.3, rel=1e-2) and w == pytest.approx(57.0, rel=0.01) and 0.25 < half < 0.29
    assert S.harmonic(t, 0.2 * np.cos(57.0 * t), 57.0) == pytest.approx(0.2, rel=1e-2)
    assert all(math.isnan(x) for x in S.measured_cycle(t[:20], t[:20]))


def test_analyze_prints_the_channels(capsys):
    assert main(["analyze", "sta", "--tau-m", "0.015", "--delay", "2", "--channels", "phi"]) == 0
    out = capsys.readouterr().out
    assert "| phi | `exp_super_twisting` | attracting a = " in out and "critical lag" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", "nosuch"],
        ["analyze", "sta", "--channels", "x"],
        ["analyze", "sta", "--tau-m", "-1"],
        ["analyze", "sta", "--delay", "-2"],
        ["analyze", "lqr"],
        ["analyze", "missing.toml"],
    ],
)
def test_analyze_refuses_bad_input_with_status_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("quadtrack: ") and err.count("\n") == 1


def test_analyze_from_python_names_a_bad_channel():
    with pytest.raises(ValueError, match="'z' is not an attitude channel"):
        S.analyze(quadtrack.load_config("sta"), ("z",))
