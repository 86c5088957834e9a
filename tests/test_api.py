"""The public Python API: exports, load_config, simulate, simulate_many, Run, and the examples that
show them (each executed here as a reader would run it)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quadtrack
from quadtrack.core.layout import REC_COLUMNS
from quadtrack.results import saved

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SHORT = {"disturbance": {"kind": "paper"}, "simulation": {"duration": 1.0}}


def test_the_package_exports_the_documented_api():
    assert set(quadtrack.__all__) == {
        "__version__",
        "load_config",
        "simulate",
        "simulate_many",
        "Run",
        "Controller",
        "Plant",
        "Reference",
        "measurement",
    }
    for name in quadtrack.__all__:
        assert getattr(quadtrack, name) is not None
    with pytest.raises(AttributeError, match="no attribute 'simulation_of'"):
        quadtrack.simulation_of  # noqa: B018


def test_load_config_takes_a_dict_a_path_a_preset_or_a_config(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('[controller]\nname = "pid"\n')
    from_dict, from_path = quadtrack.load_config({"controller": {"name": "pid"}}), quadtrack.load_config(path)
    assert from_dict == from_path == quadtrack.load_config("pid") == quadtrack.load_config(from_dict)
    assert from_dict.controller.name == "pid"


def test_simulate_returns_a_run_with_metrics_series_and_a_table():
    run = quadtrack.simulate(SHORT)
    assert run.status == "ok" and run.controller == "ppstsmc"
    frame = run.to_pandas()
    assert list(frame.columns) == list(REC_COLUMNS[1:]) and frame.index.name == "t" and len(frame) == 1001
    np.testing.assert_array_equal(frame["z"].to_numpy(), run.series["z"])
    bare = quadtrack.simulate(SHORT, record=False)
    assert bare.series is None and bare.metrics == run.metrics
    with pytest.raises(ValueError, match="record=False"):
        bare.to_pandas()


def test_a_run_saves_and_reloads_bit_for_bit_and_plots(tmp_path):
    run = quadtrack.simulate(SHORT)
    paths = run.save(tmp_path / "r", kinds=("npz", "csv"))
    assert [p.name for p in paths] == ["r.npz", "r.csv"]
    back = saved.load(tmp_path / "r.npz")
    for c in REC_COLUMNS:
        np.testing.assert_array_equal(back.series[c], run.series[c])
    assert back.metadata["metrics"] == run.metrics
    figures = run.plot(tmp_path / "figs", names=("tracking",))
    assert [p.name for p in figures] == ["tracking.png", "tracking.svg"]
    assert all(p.stat().st_size > 0 for p in figures)


def test_simulate_many_is_the_batch_of_simulate():
    configs = [{**SHORT, "controller": {"name": name}} for name in ("eerl", "se3")]
    many = quadtrack.simulate_many(configs)
    assert [r.metrics for r in many] == [quadtrack.simulate(c, record=False).metrics for c in configs]
    with pytest.raises(ValueError, match="at least one"):
        quadtrack.simulate_many([])


@pytest.mark.parametrize("example", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_every_example_runs(example, tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / example), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip()
