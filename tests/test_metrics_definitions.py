"""Every figure of a run's metrics against its definition (``quadtrack.simulation.metrics``), recomputed here from
the run's recorded time series: the monitor folds the metrics in on the fly and the recorder writes the
series, so a wrong fold, a wrong slot or a wrong definition shows as a disagreement. And every recorded
column against the quantity it names, taken from the units stepped by hand."""

import math

import numpy as np
import pytest

import quadtrack
from quadtrack.core.layout import CHANNELS, DG_ATT, DG_DHAT, DG_RHO, DG_S, FUNNEL_CLOSED, REC_COLUMNS, STATE_NAMES

PRESETS = ("ppstsmc", "eerl", "ifpprl", "sta", "pid", "se3")
# rotor limits (N; hover takes 4.9 N a rotor): at 12 N the start transient clips some rotors; at 6 and 7 N
# the paper-tuned PID and super-twisting baseline, which do not stop at a funnel exit, leave their funnels
# and come back (the robust PID keeps its funnel there, the robust STA diverges at 7 N)
CASES = [(p, 12.0) for p in PRESETS] + [("pid-papertuned", 6.0), ("sta-papertuned", 7.0)]


def _run(preset, rotor_max):
    cfg = quadtrack.load_config(
        {
            "controller": {"name": preset},
            "disturbance": {"kind": "paper"},
            "plant": {"rotor_max": rotor_max},
            "simulation": {"duration": 3.0},
        }
    )
    return cfg, quadtrack.simulate(cfg)


def _first(mask, t):
    return t[np.argmax(mask)] if mask.any() else math.nan


@pytest.mark.parametrize("preset,rotor_max", CASES)
def test_every_metric_is_its_definition_over_the_recorded_run(preset, rotor_max):
    cfg, run = _run(preset, rotor_max)
    s, m, dt = run.series, run.metrics, cfg.simulation.dt
    assert run.status == "ok" and m["diverged"] is False and m["status_time"] is None
    t = s["t"]
    assert m["valid_until"] == pytest.approx(t[-1])
    design = cfg.controller.design()
    funnels = design.outer.funnels + design.inner.funnels
    exits = 0
    for c, fn in zip(CHANNELS, funnels):
        e, rho = s[f"e_{c}"], s[f"rho_{c}"]
        ae, e0 = np.abs(e), abs(e[0])
        assert m["mean_abs_error"][c] == pytest.approx(ae.mean(), rel=1e-12)
        assert m["initial_error"][c] == e0
        rise = _first(ae <= 0.1 * e0, t) - _first(ae <= 0.9 * e0, t) if e0 > 0 else math.nan
        rises = {**m["rise_time"], **m["rise_time_attitude"]}
        assert rises[c] == (None if math.isnan(rise) else pytest.approx(rise, abs=1e-12))
        outside = ae > 0.05 * e0
        settle = None if e0 == 0 or outside[-1] else t[np.flatnonzero(outside)[-1]] + dt
        assert m["settling_time"][c] == (None if settle is None else pytest.approx(settle, abs=1e-12))
        ratio = np.where(e >= 0, e / (fn.delta_minus * rho), -e / (fn.delta_plus * rho))
        assert m["funnel_worst"][c] == pytest.approx(max(ratio.max(), 0.0), rel=1e-12)
        late = rho <= FUNNEL_CLOSED * fn.rhoinf
        assert m["funnel_worst_late"][c] == (pytest.approx(ratio[late].max(), rel=1e-12) if late.any() else None)
        out = ratio >= 1.0
        entries = int(out[0]) + int(np.sum(out[1:] & ~out[:-1]))
        assert m["funnel_exits_per_channel"][c] == entries
        exits += entries
    assert m["funnel_exits"] == exits
    rises = [m["rise_time"][c] for c in ("x", "y", "z", "psi") if m["rise_time"][c] is not None]
    never = [c for c in ("x", "y", "z", "psi") if m["initial_error"][c] > 0 and m["rise_time"][c] is None]
    assert m["rise_time"]["never"] == never and m["rise_time"]["min"] == min(rises)
    assert m["rise_time"]["max"] == (None if never else max(rises))
    f = np.column_stack([s[f"F{i}"] for i in range(1, 5)])
    assert m["peak_rotor_thrust"] == f.max() and m["min_rotor_thrust"] == f.min()
    assert m["rotor_saturated_steps"] == np.sum(np.any((f >= rotor_max) | (f <= 0.0), axis=1)) > 0
    # the controller clips its commands to its belief's range, the plant's here: the same steps
    assert m["command_saturated_fraction"] == pytest.approx(m["rotor_saturated_steps"] / len(t), rel=1e-12)
    tilt = np.arccos(np.cos(s["phi"]) * np.cos(s["theta"]))
    assert m["peak_tilt"] == pytest.approx(tilt.max(), rel=1e-9)
    for i in range(1, 5):
        u = s[f"U{i}"]
        assert m["chattering"][f"U{i}"] == pytest.approx(np.abs(np.diff(u)).sum() / t[-1], rel=1e-9)


def test_a_stopped_run_reports_when_and_why():
    """Rotors limited to 5.5 N cannot follow the paper's climb: the run leaves its funnel (the paper's,
    which neither widens nor re-opens); the metrics say when, and the series ends one step before (the
    last step was measured, not flown)."""
    cfg = quadtrack.load_config(
        {
            "controller": {"name": "ppstsmc-robust"},
            "disturbance": {"kind": "paper"},
            "plant": {"rotor_max": 5.5},
            "simulation": {"duration": 2.0},
        }
    )
    run = quadtrack.simulate(cfg)
    m, t = run.metrics, run.series["t"]
    assert run.status == "funnel_exit" and m["diverged"] is True
    assert m["status_time"] == m["valid_until"] == pytest.approx(t[-1] + cfg.simulation.dt)
    assert m["settling_time"] == dict.fromkeys(CHANNELS)  # nothing settles in a run that stopped
    assert m["funnel_exits"] == sum(m["funnel_exits_per_channel"].values()) >= 1


def _true_error(meas, r, diag, c):
    """x, y, z, psi against the reference; phi, theta against the controller's attitude references."""
    if c < 3:
        return meas[c] - r[c, 0]
    return meas[c] - (r[3, 0] if c == 5 else diag[DG_ATT + c - 3])


def test_every_recorded_column_is_what_its_name_says():
    """The recorded series of a run against a hand loop of the same units (plant, reference, controller):
    every column of ``layout.REC_COLUMNS`` is the quantity it names, bit for bit."""
    cfg = quadtrack.load_config({"disturbance": {"kind": "paper"}, "simulation": {"duration": 0.3}})
    series = quadtrack.simulate(cfg).series
    plant, reference, controller = quadtrack.Plant(cfg), quadtrack.Reference(cfg), quadtrack.Controller(cfg)
    meas = plant.reset()
    controller.reset(meas)
    rows = []
    for _ in range(len(series["t"])):
        t, d = plant.t, plant.disturbance.copy()
        r = reference(t)
        f_cmd = controller.step(t, meas, r)
        diag = controller.diagnostics.copy()
        after = plant.step(f_cmd)
        row = {"t": t, **dict(zip(STATE_NAMES, meas[:12])), "phi_d": diag[DG_ATT], "theta_d": diag[DG_ATT + 1]}
        row.update({f"{n}_d": r[i, 0] for i, n in enumerate(("x", "y", "z", "psi"))})
        row.update({f"U{i + 1}": plant.inputs[i] for i in range(4)})
        row.update({f"F{i + 1}": plant.thrusts[i] for i in range(4)})
        for c, n in enumerate(CHANNELS):
            row.update(
                {
                    f"d_{n}": d[c],
                    f"d_hat_{n}": diag[DG_DHAT + c],
                    f"s_{n}": diag[DG_S + c],
                    f"e_{n}": _true_error(meas, r, diag, c),
                    f"rho_{n}": diag[DG_RHO + c],
                }
            )
        rows.append(row)
        meas = after
    assert set(rows[0]) == set(REC_COLUMNS)
    for name in REC_COLUMNS:
        np.testing.assert_array_equal(series[name], [row[name] for row in rows], err_msg=name)
