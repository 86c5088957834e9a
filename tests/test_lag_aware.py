"""The lag-aware pieces: the limit-cycle prediction behind the oscillation feasibility warning, the
warning itself, and the names of the lag-aware preset."""

import math

import pytest

import quadtrack
from quadtrack.config import build_spec, oscillation_feasibility
from quadtrack.config.feasibility import channel, predicted_oscillation, start_amplitude
from quadtrack.control.cascade_slots import G_CLIP
from quadtrack.control.controllers import PPSTSMC, ROBUST, STA, split_name
from quadtrack.control.describing import predict
from quadtrack.control.funnel import inverse_transform
from quadtrack.control.presets import PAPER_FUNNELS_INNER, design
from quadtrack.reports import labels


def _spec(name, sensors=None, **rotors):
    plant = {"kind": "rigid_body", "rotors": rotors, "sensors": sensors or {}}
    cfg = quadtrack.load_config({"controller": {"name": name}, "plant": plant})
    return build_spec(cfg), cfg.simulation.dt


def test_the_predicted_oscillation_by_hand_on_the_raw_error():
    """sta: the harmonic balance of its channel (k1 = kp1, k2 = kp2, c, L; the delay is half a period);
    |e| = a / sqrt(w^2 + c^2) on s = e' + c e."""
    spec, dt = _spec("sta", tau_m=0.05)
    inner = STA.gain_sets[ROBUST]["inner"]
    ch = channel(spec, dt, 3)
    assert ch.params[1:3] == (inner["k1"], inner["k2"]) and ch.delay == 0.5 * dt and ch.observer == inner["L"]
    cycle = predict(ch).cycle
    assert cycle.e == pytest.approx(cycle.a / math.hypot(cycle.w, inner["c"]), rel=1e-12)
    yaw = predict(channel(spec, dt, 5)).cycle.e  # the same law on other rotor limits
    assert list(predicted_oscillation(spec, dt)) == pytest.approx([cycle.e, cycle.e, yaw], rel=1e-12)


def test_the_predicted_oscillation_under_the_funnel_is_a_share_of_rho_inf():
    """ppstsmc: lambda's amplitude a / sqrt(w^2 + K0^2), K0 = (1 + c1 ln c2) c3 (c2 = 1: K0 = c3), and
    |e| = rho_inf alpha(lambda) with the law's own funnel."""
    spec, dt = _spec("ppstsmc", tau_m=0.005)
    inner = PPSTSMC.gain_sets[ROBUST]["inner"]
    rho_inf = [f.rhoinf for f in PAPER_FUNNELS_INNER]
    for j in range(2):  # roll and pitch start level
        ch = channel(spec, dt, 3 + j)
        assert ch.funnel == (rho_inf[j], 1.0, 1.0) and ch.c == pytest.approx(inner["c"])
        cycle = predict(ch, start_amplitude(spec, 3 + j)).cycle
        lam = cycle.a / math.hypot(cycle.w, inner["c"])
        assert predicted_oscillation(spec, dt)[j] == pytest.approx(rho_inf[j] * inverse_transform(lam, 1.0, 1.0))


def test_the_oscillation_warning_names_the_channels_that_cannot_keep_their_band():
    assert oscillation_feasibility(*_spec("sta", tau_m=0.005)) == ""  # 0.0013 rad predicted, bands 0.05, 0.02 rad
    slow = oscillation_feasibility(*_spec("sta", tau_m=0.05))  # 0.3 rad predicted
    assert slow.startswith("warning: the funnel's steady band is narrower than the predicted oscillation")
    assert "phi: rho_inf 0.05 < " in slow and "psi: rho_inf 0.02 < " in slow and "x:" not in slow
    assert "\n" not in slow
    noisy = oscillation_feasibility(*_spec("pid", sensors={"noise_position": 0.01}))  # 3 sigma 0.03 > 0.02
    assert "x: rho_inf 0.02 < 0 + 3 x 0.01" in noisy  # and PID's attitude loop does not survive 15 ms of lag
    assert "phi: rho_inf 0.05 < a loop predicted to diverge" in noisy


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
