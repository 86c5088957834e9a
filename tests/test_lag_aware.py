"""The lag-aware pieces: the limit-cycle prediction behind the oscillation feasibility warning, the
warning itself, and the names of the lag-aware preset."""

import cmath
import math

import pytest

import quadtrack
from quadtrack.config import build_spec, oscillation_feasibility
from quadtrack.config.feasibility import DF_C1, predicted_oscillation, sta_limit_cycle
from quadtrack.control.cascade_slots import G_CLIP
from quadtrack.control.controllers import PPSTSMC, ROBUST, STA, split_name
from quadtrack.control.funnel import inverse_transform
from quadtrack.control.presets import PAPER_FUNNELS_INNER, design
from quadtrack.reports import labels


@pytest.mark.parametrize("delay", [0.0, 0.002, 0.005])
def test_the_limit_cycle_solves_the_harmonic_balance(delay):
    """W(jw) N(a, w) = -1 with W = e^(-jw T) / (jw (tau jw + 1)) and the super-twisting N(a, w)."""
    k1, k2, tau = 30.0, 440.0, 0.015
    a, w = sta_limit_cycle(k1, k2, tau, delay)
    n = DF_C1 * k1 / math.sqrt(a) - 4j * k2 / (math.pi * a * w)
    loop = cmath.exp(-1j * w * delay) / (1j * w * (tau * 1j * w + 1.0)) * n
    assert loop == pytest.approx(-1.0, abs=1e-9)


def test_the_limit_cycle_without_delay_is_the_closed_form():
    """a = 1.309 tau^2 k2^2 / k1^2, w = 0.986 k1 / (tau sqrt k2) (the coefficients to their 4 digits)."""
    k1, k2, tau = 30.0, 440.0, 0.015
    a, w = sta_limit_cycle(k1, k2, tau, 0.0)
    assert a == pytest.approx(1.309 * tau**2 * k2**2 / k1**2, rel=2e-4)
    assert w == pytest.approx(0.986 * k1 / (tau * math.sqrt(k2)), rel=3e-4)
    assert sta_limit_cycle(k1, k2, 0.0, 0.0) == (0.0, math.inf)  # no lag, no delay: no cycle
    assert sta_limit_cycle(k1, k2, tau, 0.005)[0] > a  # a delay adds phase lag: a larger cycle


def _spec(name, sensors=None, **rotors):
    plant = {"kind": "rigid_body", "rotors": rotors, "sensors": sensors or {}}
    cfg = quadtrack.load_config({"controller": {"name": name}, "plant": plant})
    return build_spec(cfg), cfg.simulation.dt


def test_the_predicted_oscillation_by_hand_on_the_raw_error():
    """sta: k1 = kp1, k2 = kp2; |e| = a / sqrt(w^2 + c^2) on s = e' + c e; the delay is half a period."""
    spec, dt = _spec("sta", tau_m=0.05)
    inner = STA.gain_sets[ROBUST]["inner"]
    a, w = sta_limit_cycle(inner["k1"], inner["k2"], 0.05, 0.5 * dt)
    assert list(predicted_oscillation(spec, dt)) == pytest.approx([a / math.hypot(w, inner["c"])] * 3, rel=1e-12)
    assert list(predicted_oscillation(_spec("pid", tau_m=0.05)[0], dt)) == [0.0] * 3  # no prediction for PI


def test_the_predicted_oscillation_under_the_funnel_is_a_share_of_rho_inf():
    """ppstsmc: k1 = kp1, k2 = kp2 (k = 1); lambda's amplitude a / sqrt(w^2 + K0^2), K0 = (1 + c1 ln c2) c3
    (c2 = 1: K0 = c3), and |e| = rho_inf alpha(lambda)."""
    spec, dt = _spec("ppstsmc", tau_m=0.03)
    inner = PPSTSMC.gain_sets[ROBUST]["inner"]
    a, w = sta_limit_cycle(inner["kp1"], inner["kp2"], 0.03, 0.5 * dt)
    lam = a / math.hypot(w, inner["c"])
    rho_inf = [f.rhoinf for f in PAPER_FUNNELS_INNER]
    expected = [r * inverse_transform(lam, 1.0, 1.0) for r in rho_inf]
    assert list(predicted_oscillation(spec, dt)) == pytest.approx(expected, rel=1e-12)


def test_the_oscillation_warning_names_the_channels_that_cannot_keep_their_band():
    assert oscillation_feasibility(*_spec("sta", tau_m=0.015)) == ""  # 0.015 rad predicted, band 0.05 rad
    slow = oscillation_feasibility(*_spec("sta", tau_m=0.05))  # 0.3 rad predicted
    assert slow.startswith("warning: the funnel's steady band is narrower than the predicted oscillation")
    assert "phi: rho_inf 0.05 < " in slow and "psi: rho_inf 0.02 < " in slow and "x:" not in slow
    assert "\n" not in slow
    noisy = oscillation_feasibility(*_spec("pid", sensors={"noise_position": 0.01}))  # 3 sigma 0.03 > 0.02
    assert "x: rho_inf 0.02 < 0 + 3 x 0.01" in noisy and "phi" not in noisy


def test_a_base_whose_name_holds_a_dash_is_labelled_and_split():
    assert split_name("ppstsmc-lag-cap") == ("ppstsmc-lag", "cap")
    assert split_name("ppstsmc-funnel") == ("ppstsmc", "funnel") and split_name("ppstsmc-lag") == ("ppstsmc-lag", "")
    assert split_name("lqr-x") == ("lqr", "x")  # no base: the first part
    assert labels.label("ppstsmc-lag") == "Proposed, lag-aware"
    assert labels.label("ppstsmc-lag-cap") == f"Proposed, lag-aware{labels.VARIANT_SEPARATOR}cap"
    assert labels.label("ppstsmc-papertuned") == "Proposed (paper-tuned)"


def test_the_faithful_proposed_controller_keeps_the_uncapped_law_and_no_clip():
    for loop in (design("ppstsmc").outer, design("ppstsmc").inner):
        assert loop.law == "exp_super_twisting" and loop.funnel_options.clip == 0.0
        assert (loop.rows()[:, G_CLIP] == 0.0).all()
    lag = design("ppstsmc-lag")
    assert lag.outer.law == lag.inner.law == "capped_super_twisting"
    assert design("ppstsmc-lag-cap").inner.law == "exp_super_twisting"
    assert "kappa_max" not in design("ppstsmc-lag-cap").inner.law_params
