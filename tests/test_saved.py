"""Saved runs: the .npz reloads bit for bit with its metadata, the CSV and MATLAB exports hold the same
numbers, and what is not a saved run is refused with the file's name."""

import json

import numpy as np
import pytest
import scipy.io

from quadtrack import __version__
from quadtrack.api import simulate_grid
from quadtrack.config import with_overrides
from quadtrack.core.layout import CHANNELS, REC_COLUMNS
from quadtrack.results import saved
from quadtrack.results.output import OutputExists
from quadtrack.studies.paper import scenario_config

SHORT = {"dt": 0.001, "duration": 0.3, "substeps": 1, "record_every": 1}


@pytest.fixture(scope="module")
def run():
    config = with_overrides(scenario_config("disturbed"), simulation=SHORT)
    outcome = simulate_grid({"disturbed": {"ppstsmc": config}}).runs["disturbed"]["ppstsmc"]
    return saved.from_run("disturbed", "ppstsmc", outcome), outcome


def test_npz_reloads_bit_for_bit(run, tmp_path):
    rec, outcome = run
    paths = saved.save(rec, tmp_path / "r")
    assert [p.name for p in paths] == ["r.npz", "r.csv", "r.mat"] and all(p.stat().st_size > 0 for p in paths)
    back = saved.load(tmp_path / "r.npz")
    assert list(back.series) == list(REC_COLUMNS)
    for c in REC_COLUMNS:
        assert back.series[c].dtype == np.float64
        assert back.series[c].tobytes() == outcome.series[c].tobytes(), c
    assert len(back.series["t"]) == 301 and back.series["t"][-1] == pytest.approx(0.3)
    assert back.metadata == rec.metadata
    # plain numpy reads it without pickling
    with np.load(tmp_path / "r.npz", allow_pickle=False) as f:
        assert f["z"].tobytes() == outcome.series["z"].tobytes()
        assert json.loads(str(f["metadata"]))["controller"] == "ppstsmc"


def test_metadata_holds_what_a_figure_needs(run):
    rec, outcome = run
    m = rec.metadata
    assert (m["format"], m["version"], m["scenario"], m["controller"]) == (
        saved.FORMAT,
        __version__,
        "disturbed",
        "ppstsmc",
    )
    design = outcome.config.controller.design()
    for c, f in zip(CHANNELS, design.outer.funnels + design.inner.funnels):
        assert rec.funnel(c) == {
            "rho0": f.rho0,
            "rhoinf": f.rhoinf,
            "kappa": f.kappa,
            "delta_plus": f.delta_plus,
            "delta_minus": f.delta_minus,
        }
    assert rec.transform("x") == design.outer.transform and rec.transform("psi") == design.inner.transform
    assert m["config"]["simulation"] == SHORT and m["config"]["disturbance"]["kind"] == "paper"
    assert m["metrics"] == outcome.metrics
    # the recorded rho is the funnel of the metadata
    f = rec.funnel("z")
    rho = (f["rho0"] - f["rhoinf"]) * np.exp(-f["kappa"] * rec.series["t"]) + f["rhoinf"]
    np.testing.assert_allclose(rec.series["rho_z"], rho, rtol=1e-12)


def test_csv_and_mat_exports_hold_the_same_numbers(run, tmp_path):
    rec, outcome = run
    saved.save(rec, tmp_path / "r", ("csv", "mat"))
    with open(tmp_path / "r.csv") as f:
        assert f.readline().strip().split(",") == list(REC_COLUMNS)
    data = np.loadtxt(tmp_path / "r.csv", delimiter=",", skiprows=1)
    assert data.shape == (301, len(REC_COLUMNS))
    for j, c in enumerate(REC_COLUMNS):  # 17 significant digits read back exactly
        assert data[:, j].tobytes() == outcome.series[c].tobytes(), c
    mat = scipy.io.loadmat(tmp_path / "r.mat")
    for c in REC_COLUMNS:
        assert mat[c].shape == (301, 1) and mat[c][:, 0].tobytes() == outcome.series[c].tobytes(), c
    assert [str(n[0]) for n in mat["columns"].ravel()] == list(REC_COLUMNS)
    assert json.loads(str(mat["metadata"][0])) == rec.metadata


def test_an_existing_run_is_not_overwritten_without_force(run, tmp_path):
    rec, _ = run
    saved.save(rec, tmp_path / "r", ("npz",))
    before = (tmp_path / "r.npz").read_bytes()
    with pytest.raises(OutputExists, match="r.npz exists"):
        saved.save(rec, tmp_path / "r", ("npz",))
    saved.save(rec, tmp_path / "r", ("npz",), force=True)
    assert (tmp_path / "r.npz").read_bytes() == before  # the same run saves to the same bytes


def test_what_is_not_a_saved_run_is_refused_with_its_name(run, tmp_path):
    rec, _ = run
    (tmp_path / "text.npz").write_text("hello\n")
    np.savez(tmp_path / "plain.npz", x=np.zeros(3))
    other = saved.RecordedRun(rec.series, {**rec.metadata, "format": "quadtrack-run/0"})
    saved.save(other, tmp_path / "old", ("npz",))
    for name, why in (
        ("text.npz", "not a quadtrack saved run"),
        ("plain.npz", "not a quadtrack saved run"),
        ("old.npz", "saved in format 'quadtrack-run/0'"),
    ):
        with pytest.raises(ValueError, match=why) as info:
            saved.load(tmp_path / name)
        assert name in str(info.value)
    with pytest.raises(FileNotFoundError):
        saved.load(tmp_path / "missing.npz")


def test_an_unrecorded_outcome_cannot_be_saved():
    config = with_overrides(scenario_config("normal"), simulation=SHORT)
    outcome = simulate_grid({"normal": {"ppstsmc": config}}, record=False).runs["normal"]["ppstsmc"]
    with pytest.raises(ValueError, match="without recording"):
        saved.from_run("normal", "ppstsmc", outcome)


def test_a_run_that_stopped_inside_a_step_says_where_its_series_ends(tmp_path):
    """The metrics fold in the sample of the step that failed (valid_until) but the kernel records no
    sample for it (its inputs were never computed): the series ends one step earlier, and the metadata
    says so in ``recorded_until`` rather than leaving readers to take valid_until for the last sample."""
    config = with_overrides(
        scenario_config("disturbed", "ppstsmc-robust"),  # the paper's funnel: an exit ends the run
        simulation={**SHORT, "duration": 0.2},
        disturbance={"kind": "harmonic", "offset": 200.0, "channels": ["x"]},
    )
    outcome = simulate_grid({"disturbed": {"ppstsmc": config}}).runs["disturbed"]["ppstsmc"]
    rec = saved.from_run("disturbed", "ppstsmc", outcome)
    m = rec.metadata["metrics"]
    assert m["status"] == "funnel_exit" and m["status_time"] == m["valid_until"]
    steps = round(m["valid_until"] / SHORT["dt"])
    assert 10 < steps < 150 and m["valid_until"] == pytest.approx(steps * SHORT["dt"])  # inside the run
    t = rec.series["t"]
    assert rec.metadata["recorded_until"] == t[-1] == pytest.approx(m["valid_until"] - SHORT["dt"])
    assert rec.metadata["recorded_samples"] == len(t) == steps
    saved.save(rec, tmp_path / "r", ("npz",))
    assert saved.load(tmp_path / "r.npz").metadata["recorded_until"] == t[-1]


def test_runs_with_no_sample_save_and_reload(run, tmp_path):
    rec, _ = run
    empty = saved.RecordedRun(
        {c: v[:0] for c, v in rec.series.items()}, {**rec.metadata, "recorded_until": None, "recorded_samples": 0}
    )
    saved.save(empty, tmp_path / "e")
    back = saved.load(tmp_path / "e.npz")
    assert all(len(v) == 0 for v in back.series.values()) and back.metadata == empty.metadata
    assert scipy.io.loadmat(tmp_path / "e.mat")["t"].size == 0


def test_a_recorded_run_states_its_samples(run):
    rec, outcome = run
    assert rec.metadata["recorded_until"] == outcome.series["t"][-1] == pytest.approx(0.3)
    assert rec.metadata["recorded_samples"] == 301


@pytest.mark.parametrize("points", [1, 7, 100, 299, 300, 301, None])
def test_a_decimated_run_keeps_every_kth_sample_and_the_last(run, tmp_path, points):
    """``points`` = 100 of 301 samples keeps samples 0, 3, ..., 300: the recorded values themselves (bit
    for bit), the last sample always, the decimation in the metadata; None or enough points keep all."""
    _, outcome = run
    rec = saved.from_run("disturbed", "ppstsmc", outcome, points)
    every = saved.decimation(301, points)
    assert every == {1: 300, 7: 43, 100: 3, 299: 2, 300: 1, 301: 1, None: 1}[points]
    kept = sorted(set(range(0, 301, every)) | {300})
    assert len(rec.series["t"]) == rec.metadata["recorded_samples"] == len(kept)
    assert rec.metadata["decimation"] == every and rec.metadata["recorded_until"] == outcome.series["t"][-1]
    for c in REC_COLUMNS:
        assert rec.series[c].tobytes() == outcome.series[c][kept].tobytes(), c
    assert rec.metadata["metrics"] == outcome.metrics  # measured over every step whatever is kept
    saved.save(rec, tmp_path / "r", ("npz",))
    back = saved.load(tmp_path / "r.npz")
    assert back.metadata == rec.metadata and back.series["x"].tobytes() == rec.series["x"].tobytes()
