"""Every compiled controller clips its rotor thrust commands to its belief's rotor range on any plant and
reports it (DG_SATURATED); the run's metrics count it (``command_saturated_fraction``)."""

import numpy as np
import pytest

import quadtrack
from quadtrack.config import Config, build_spec
from quadtrack.control import lqr, modules
from quadtrack.control.presets import PRESETS
from quadtrack.core.layout import (
    DG_LIMITED,
    DG_U,
    M_CMD_SAT_STEPS,
    M_MIN_F,
    M_PEAK_F,
    M_SAT_STEPS,
    MS_POS,
    MS_R,
    N_DIAG,
    N_MEAS,
    P_FMAX,
    P_FMIN,
)
from quadtrack.model.vehicles import thrust_range
from quadtrack.simulation import entry
from quadtrack.simulation.run import SimSettings, simulate_batch

SHORT = SimSettings(dt=1e-3, duration=1.0)
HOSTILE = {
    # inside every preset's funnel at t = 0 (rho0: 0.7 m on x, y, 1.8 m on z, 0.5 rad on psi), far from
    # the reference in every other state: the first commands ask for far more than the rotors give
    "position": (0.65, -0.65, -1.2),
    "attitude": (0.4, -0.4, 0.45),
    "velocity": (3.0, -3.0, 2.0),
    "rates": (4.0, -4.0, 2.0),
}


def _hostile(controller: str, duration: float = 20.0) -> Config:
    """The paper's scenario from the hostile start on the paper's plant without rotor limits (the default)."""
    return Config(controller={"name": controller}, initial=HOSTILE, simulation={"duration": duration})


def _specs():
    """Every preset, the LQR among them: every compiled controller of ``modules.CONTROLLERS``."""
    specs = {name: build_spec(_hostile(name)) for name in PRESETS}
    assert {s.structure.controller for s in specs.values()} == {p.code for p in modules.CONTROLLERS.pieces}
    return specs


def test_the_belief_of_a_plant_without_rotor_limits_holds_its_vehicles_range():
    spec = build_spec(Config())
    assert np.isinf(spec.plant[P_FMAX]) and np.isinf(spec.plant[P_FMIN])
    assert (spec.model[P_FMIN], spec.model[P_FMAX]) == thrust_range("paper") == pytest.approx((0.0, 15.0), abs=2e-3)
    given = build_spec(Config(plant={"rotor_max": 12.0}, model={"rotor_max": 10.0}))
    assert (given.model[P_FMIN], given.model[P_FMAX]) == (0.0, 10.0)


def test_every_controller_commands_thrusts_within_its_belief_range_from_a_hostile_start():
    """On a plant that clips nothing, the rotors give what the controller commands: its peak and least
    thrusts are the commands', and every record and every preset keeps them within its belief's range."""
    specs = _specs()
    result = simulate_batch(list(specs.values()), SHORT)
    for i, (name, spec) in enumerate(specs.items()):
        m = result.metrics[i]
        lo, hi = spec.model[P_FMIN], spec.model[P_FMAX]
        assert lo <= m[M_MIN_F] <= m[M_PEAK_F] <= hi, (name, result.status_name(i), m[M_MIN_F], m[M_PEAK_F])
        assert m[M_CMD_SAT_STEPS] > 0, name  # the start is hostile to each: it did clip
        assert m[M_SAT_STEPS] == 0, name


def test_the_saturation_metric_counts_the_steps_with_a_clipped_command():
    """Where the controller clips, a rotor gives exactly a limit of the belief's range (the plant has
    none): the steps with a rotor at such a limit are the counted ones."""
    run = quadtrack.simulate(_hostile("ppstsmc", 2.0))
    lo, hi = thrust_range("paper")
    f = np.column_stack([run.series[f"F{i}"] for i in range(1, 5)])
    at_limit = np.sum(np.any((f == lo) | (f == hi), axis=1))
    assert 0 < at_limit < len(f)
    assert run.metrics["command_saturated_fraction"] == pytest.approx(at_limit / len(f), rel=1e-12)
    assert run.metrics["rotor_saturated_steps"] == 0


class _Hover:
    """A Python controller at hover thrust that reports no diagnostics."""

    def reset(self, measurement, t):
        pass

    def step(self, t, measurement, reference):
        return np.full(4, 4.9)


def test_a_controller_that_does_not_report_saturation_counts_none():
    run = quadtrack.simulate(Config(simulation={"duration": 0.1}), controller=_Hover())
    assert run.metrics["command_saturated_fraction"] == 0.0


def test_the_lqr_bounds_the_attitude_command_its_rows_hold():
    """Far from the reference the LQR's roll and pitch rows hold an attitude command beyond the tilt
    bound: it is brought back to the bound (DG_LIMITED), and near the reference it is left alone."""
    spec = _specs()["lqr"]
    k = spec.params[: lqr.N_K].reshape(4, 12)
    cfg, state, diag = np.zeros(modules.N_CCFG), np.zeros(modules.N_CMEMORY), np.full(N_DIAG, np.nan)
    code = spec.structure.controller
    entry.controller_setup(code, spec.params, spec.model, 1e-3, cfg)
    r = np.zeros((4, 3))
    for offset, limited in ((5.0, True), (0.01, False)):
        meas = np.zeros(N_MEAS)
        meas[MS_POS], meas[MS_POS + 1] = offset, -offset
        meas[MS_R], meas[MS_R + 4], meas[MS_R + 8] = 1.0, 1.0, 1.0
        entry.controller_reset(code, spec.params, cfg, state, meas, 0.0)
        entry.controller_step(code, spec.params, cfg, state, 0.0, meas, r, np.zeros(4), diag)
        assert diag[DG_LIMITED] == (1.0 if limited else 0.0)
        # at the level attitude and rest, U2 = K_phi phi_c and U3 = K_theta theta_c
        phi_c, theta_c = diag[DG_U + 1] / k[1, 3], diag[DG_U + 2] / k[2, 4]
        tilt, tilt_max = np.hypot(phi_c, theta_c), spec.params[lqr.LQ_TILT]
        assert tilt == pytest.approx(tilt_max, rel=1e-12) if limited else 0.0 < tilt < tilt_max
