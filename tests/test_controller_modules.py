"""Contract tests over every compiled controller of ``control/modules.CONTROLLERS``, and the worked example
of a controller of another shape than the cascade: the compiled LQR (``control/lqr.py``), one module and
one record, flown by the kernel and from Python without other edits."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from quadtrack.config import Config, build_spec
from quadtrack.control import lqr, modules
from quadtrack.core.layout import DG_ATT, DG_RHO, N_DIAG, ST_OK
from quadtrack.simulation import entry
from quadtrack.simulation.run import SimSettings, simulate_batch
from quadtrack.simulation.stepped import fly

SHORT = SimSettings(dt=1e-3, duration=3.0)
ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("piece", modules.CONTROLLERS.pieces, ids=lambda p: p.name)
def test_every_controller_module_keeps_the_contract(piece):
    module = modules.MODULES[piece.code]
    assert piece.doc and module.__doc__
    assert 0 < module.N_PARAM <= modules.N_CPARAM and module.N_CFG <= modules.N_CCFG
    assert module.N_MEMORY <= modules.N_CMEMORY and isinstance(module.REPORTS_FUNNEL, bool)
    for name in ("setup", "reset", "step", "workspace"):
        assert callable(getattr(module, name)), name


LQR = {"controller": {"name": "lqr"}, "disturbance": {"kind": "paper"}}
"""The paper's disturbed scenario flown by the compiled LQR, chosen by its name as any controller is."""


def _lqr_spec(config=None):
    """A run of ``config`` (default ``LQR``): the configuration builds it on the LQR's own module."""
    spec = build_spec(config or Config(**LQR))
    assert spec.structure.controller == modules.CONTROLLERS.by_name("lqr").code
    return spec


class _Compiled:
    """The compiled controller ``code`` called one step at a time from Python (``simulation/entry.py``)."""

    def __init__(self, spec, dt):
        self.code, self.params, self.model, self.dt = spec.structure.controller, spec.params, spec.model, dt
        self.funnel, self.reports_funnel = spec.funnel, modules.MODULES[self.code].REPORTS_FUNNEL
        self.cfg, self.state = np.zeros(modules.N_CCFG), np.zeros(modules.N_CMEMORY)
        self.diagnostics, self.status = np.full(N_DIAG, np.nan), ST_OK

    def reset(self, meas, t):
        entry.controller_setup(self.code, self.params, self.model, self.dt, self.cfg)
        entry.controller_reset(self.code, self.params, self.cfg, self.state, meas, t)

    def step(self, t, meas, r):
        f = np.zeros(4)
        self.status = entry.controller_step(
            self.code, self.params, self.cfg, self.state, t, meas, r, f, self.diagnostics
        )
        if not self.reports_funnel:  # as the kernel does
            entry.monitor_prescribe(t, self.funnel, self.diagnostics)
        return f


def test_the_kernel_flies_the_lqr_and_the_python_loop_reproduces_it_bit_for_bit():
    spec = _lqr_spec()
    kernel = simulate_batch([spec], SHORT, record=(0,))
    stepped = fly(spec, SHORT, _Compiled(spec, SHORT.dt))
    assert kernel.status_name(0) == "ok"
    np.testing.assert_array_equal(kernel.metrics, stepped.metrics)
    series, again = kernel.series(0), stepped.series(0)
    for column in series:
        np.testing.assert_array_equal(series[column], again[column], err_msg=column)
    assert abs(series["e_x"][-1]) < 0.1 * abs(series["e_x"][0])  # it tracks: from 0.2 m to about 0.01 m in 3 s


def test_the_compiled_lqr_is_the_python_lqr_of_the_example():
    """The compiled module against examples/lqr_controller.py's HoverLQR (numpy), same weights: the same
    thrusts to round-off, so the same run."""
    loaded = importlib.util.spec_from_file_location("lqr_example", ROOT / "examples" / "lqr_controller.py")
    example = importlib.util.module_from_spec(loaded)
    loaded.loader.exec_module(example)
    config = Config(**LQR)
    spec = _lqr_spec(config)
    compiled = simulate_batch([spec], SHORT, record=(0,)).series(0)
    d = config.controller.design()
    python = fly(spec, SHORT, example.HoverLQR(config, *lqr.weights(d.outer, d.inner))).series(0)
    for column in ("x", "y", "z", "psi", "F1", "F4"):
        np.testing.assert_allclose(compiled[column], python[column], rtol=0, atol=1e-9)


def test_a_controller_without_its_own_funnel_is_judged_against_the_prescribed_one():
    spec = _lqr_spec()
    result = simulate_batch([spec], SHORT, record=(0,))
    series = result.series(0)
    bounds = np.zeros((6, 3))
    entry.funnel_bounds(SHORT.duration, _funnel_rows_as_gains(spec.funnel), bounds)
    assert series["rho_x"][-1] == pytest.approx(bounds[0, 0], rel=1e-12)
    assert DG_RHO != DG_ATT  # the monitor's reference for phi, theta comes from the LQR's DG_ATT


def test_the_lqr_weights_of_the_configuration_reach_its_gains():
    """``[controller.inner] q_yaw`` is the Q entry of the yaw error: K's yaw row grows with it, the
    other inputs' rows stay (the yaw decouples from the rest about hover)."""
    base, stiff = (
        _lqr_spec(Config(**{**LQR, "controller": {"name": "lqr", "inner": over}})) for over in ({}, {"q_yaw": 1e3})
    )
    k, k_stiff = (s.params[: lqr.N_K].reshape(4, 12) for s in (base, stiff))
    assert abs(k_stiff[3, 5]) > 2 * abs(k[3, 5])
    np.testing.assert_allclose(k_stiff[:3], k[:3], rtol=1e-9, atol=1e-12)


def test_the_lqr_flies_a_monte_carlo_study_by_its_name(tmp_path):
    """Chosen by ``[controller] name``, the LQR flies the Monte-Carlo engine with no other edit, and its
    runs are those of the kernel."""
    from quadtrack.montecarlo import Plan, StudyConfig, read_rows, run_study

    study = StudyConfig.model_validate(
        {**LQR, "simulation": {"duration": 2.0}, "uncertainty": {"mass_scale": [0.9, 1.1]}}
    )
    run_study(Plan({"lqr": study.nominal()}, study.uncertainty, 3, 0), out=tmp_path / "study")
    rows = read_rows(tmp_path / "study")
    assert [r["controller"] for r in rows] == ["lqr"] * 3 and all(r["status"] == "ok" for r in rows)


def test_the_lqr_flies_the_gymnasium_environment_as_a_quadtrack_controller():
    """The environment's vehicle flown by ``quadtrack.Controller`` of the LQR (docs/envs.md, "Info")."""
    pytest.importorskip("gymnasium")
    import quadtrack
    from quadtrack.envs import TrackingEnv

    env = TrackingEnv({**LQR, "simulation": {"duration": 1.0}})
    controller = quadtrack.Controller(env.config.nominal())
    _, info = env.reset(seed=0)
    controller.reset(info["measurement"], 0.0)
    steps, done = 0, False
    while not done:
        thrusts = controller.step(info["t"], info["measurement"], info["reference"])
        _, _, terminated, truncated, info = env.step(env.action_of(thrusts))
        steps, done = steps + 1, terminated or truncated
    assert not terminated and steps == env.steps and info["status"] == "ok"
    assert abs(info["measurement"][0] - info["reference"][0, 0]) < 0.2


def _funnel_rows_as_gains(funnel):
    """The prescribed funnel rows in the gain-row slots ``cascade.funnels`` reads."""
    from quadtrack.control import cascade_slots as S

    gains = np.zeros((6, S.N_GAIN))
    gains[:, [S.G_RHO0, S.G_RHOINF, S.G_KAPPA, S.G_DPLUS, S.G_DMINUS]] = funnel
    return gains
