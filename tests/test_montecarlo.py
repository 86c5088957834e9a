"""Monte-Carlo studies: the same seed gives the same table whatever the threads, the chunking or the
backend (a Dask LocalCluster), an interrupted study resumed equals an uninterrupted one, and the
summary and the command line say what they should."""

import ast
import json
from pathlib import Path

import numba
import numpy as np
import pyarrow.parquet as pq
import pytest

from quadtrack import montecarlo as mc
from quadtrack.cli import main

STUDY = {
    "disturbance": {"kind": "paper"},
    "simulation": {"duration": 2.0},
    "uncertainty": {
        "mass_scale": [0.8, 1.2],
        "inertia_scale": [0.8, 1.2],
        "disturbance_phase": [-0.5, 0.5],
        "initial_position": [-0.05, 0.05],
        "initial_attitude": [-0.05, 0.05],
        "noise_position": 1e-4,
        "noise_rates": 1e-3,
    },
}
RUNS, SEED = 12, 3


def _plan(runs=RUNS, seed=SEED, controllers=("ppstsmc", "pid"), study=STUDY):
    cfg = mc.StudyConfig.model_validate(study)
    return mc.Plan({n: cfg.nominal(n) for n in controllers}, cfg.uncertainty, runs, seed)


def _rows(plan, out, **options):
    """The table of ``plan`` run into the folder ``out``, and its summary."""
    summary = mc.run_study(plan, out=out, **options)
    return mc.read_rows(out), summary


@pytest.fixture(scope="module")
def reference_rows(tmp_path_factory):
    return _rows(_plan(), tmp_path_factory.mktemp("reference"), chunk_size=RUNS)[0]


def _same_rows(a, b):
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert ra.keys() == rb.keys()
        for k in ra:
            assert ra[k] == rb[k] or (ra[k] != ra[k] and rb[k] != rb[k]), (k, ra[k], rb[k])


def test_draws_depend_on_the_seed_and_run_index_only():
    u = _plan().uncertainty
    few, many = mc.draw(u, SEED, range(5)), mc.draw(u, SEED, range(2, 9))
    for col in mc.DRAW_COLUMNS:
        np.testing.assert_array_equal(few[col][2:], many[col][:3])
    assert np.all((few["mass_scale"] >= 0.8) & (few["mass_scale"] <= 1.2))
    assert np.all(np.abs(few["dz0"]) <= 0.05) and len(set(few["noise_seed"])) == 5
    assert not np.array_equal(few["mass_scale"], mc.draw(u, SEED + 1, range(5))["mass_scale"])


def test_every_controller_flies_the_same_draws(reference_rows):
    by_run = {}
    for r in reference_rows:
        by_run.setdefault(r["run"], []).append(tuple(r[c] for c in mc.DRAW_COLUMNS))
    assert sorted(by_run) == list(range(RUNS))
    assert all(len(set(v)) == 1 and len(v) == 2 for v in by_run.values())


def test_the_plant_varies_and_the_controller_model_does_not():
    plan = _plan()
    spec = plan.specs()["ppstsmc"]
    draws = mc.draw(plan.uncertainty, SEED, range(3))
    run = mc.perturbed(spec, draws, 1, plan.uncertainty.sigma())
    assert run.plant[0] == pytest.approx(spec.plant[0] * draws["mass_scale"][1])
    np.testing.assert_array_equal(run.model, spec.model)
    assert run.seed == draws["noise_seed"][1] and run.noise[0] == 1e-4 and run.noise[9] == 1e-3
    assert run.dist[0, 3] == pytest.approx(spec.dist[0, 3] + draws["disturbance_phase"][1])


@pytest.mark.parametrize("chunk_size", [1, 5, 8])
def test_same_table_across_chunk_sizes(reference_rows, chunk_size, tmp_path):
    rows, _ = _rows(_plan(), tmp_path, chunk_size=chunk_size)
    _same_rows(rows, reference_rows)


def test_same_table_with_one_thread(reference_rows, tmp_path):
    numba.set_num_threads(1)
    try:
        rows, _ = _rows(_plan(), tmp_path, chunk_size=5)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    _same_rows(rows, reference_rows)


def test_same_table_through_a_dask_local_cluster(reference_rows, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as cluster:
        rows, _ = _rows(_plan(), tmp_path, chunk_size=4, scheduler=cluster.scheduler_address)
    _same_rows(rows, reference_rows)


def test_an_interrupted_study_resumed_equals_an_uninterrupted_one(tmp_path, monkeypatch):
    plan = _plan()
    mc.run_study(plan, chunk_size=3, out=tmp_path / "whole")
    real, calls = mc.execution.simulate_chunk, []

    def interrupted_after_two(*args):
        calls.append(args[1]["noise_seed"][0])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(mc.execution, "simulate_chunk", interrupted_after_two)
    with pytest.raises(KeyboardInterrupt):
        mc.run_study(plan, chunk_size=3, out=tmp_path / "cut")
    assert len(list((tmp_path / "cut" / "chunks").iterdir())) == 2
    assert not (tmp_path / "cut" / "runs.csv").exists()
    calls.clear()
    mc.run_study(plan, out=tmp_path / "cut", resume=True)  # the chunk size comes from the study
    assert len(calls) == RUNS // 3 - 2  # the two finished chunks are not simulated again
    for name in ("runs.csv", "summary.json"):
        assert (tmp_path / "cut" / name).read_text() == (tmp_path / "whole" / name).read_text()
    assert pq.read_table(tmp_path / "cut" / "runs.parquet").equals(pq.read_table(tmp_path / "whole" / "runs.parquet"))
    assert json.loads((tmp_path / "cut" / "summary.json").read_text()) == json.loads(
        (tmp_path / "whole" / "summary.json").read_text()
    )


def test_a_folder_holding_another_study_is_refused(tmp_path):
    mc.run_study(_plan(runs=2), out=tmp_path)
    with pytest.raises(mc.OutputExists, match="--resume"):
        mc.run_study(_plan(runs=2), out=tmp_path)
    with pytest.raises(mc.OutputExists, match=r"a different study \(it differs in runs\); resume"):
        mc.run_study(_plan(runs=3), out=tmp_path, resume=True)
    with pytest.raises(mc.OutputExists, match=r"\(it differs in runs and seed\)"):
        mc.run_study(_plan(runs=3, seed=SEED + 1), out=tmp_path, resume=True)
    rows, _ = _rows(_plan(runs=3), tmp_path, force=True)
    assert len(rows) == 6


def test_summary_statistics_and_success_rate(tmp_path):
    rows, summary = _rows(_plan(), tmp_path, chunk_size=6)
    for name in ("ppstsmc", "pid"):
        mine = [r for r in rows if r["controller"] == name]
        s = summary["controllers"][name]
        assert s["runs"] == RUNS
        assert s["success_rate"] == sum(not r["diverged"] and r["funnel_exits"] == 0 for r in mine) / RUNS
        in_budget = [
            not r["diverged"] and 0 <= r["min_rotor_thrust"] <= r["peak_rotor_thrust"] <= 15 and r["peak_tilt"] <= 0.6
            for r in mine
        ]
        assert s["within_budget_rate"] == sum(in_budget) / RUNS
        values = np.array([r["mean_abs_error_x"] for r in mine if not r["diverged"]])
        stats = s["metrics"]["mean_abs_error_x"]
        assert stats["n"] == values.size
        assert stats["mean"] == pytest.approx(values.mean())
        assert stats["median"] == pytest.approx(np.median(values))
        assert stats["p5"] <= stats["median"] <= stats["p95"]
        assert stats["p95"] == pytest.approx(np.percentile(values, 95))
    assert summary["controllers"]["pid"]["success_rate"] == 1.0
    # the robust defaults were tuned on [0, 15] N rotors: on these unlimited ones the controller clips its
    # commands to the belief's 15 N, and none of the twelve starts diverges (believing the rotors
    # unlimited, two do, at 6 ms)
    assert summary["controllers"]["ppstsmc"]["diverged"] == 0
    assert summary["controllers"]["ppstsmc"]["statuses"] == {"ok": 12}


def test_divergent_runs_count_as_failures(tmp_path):
    study = {**STUDY, "uncertainty": {"disturbance_amplitude_scale": [1.0, 60.0]}}  # up to 60 m/s^2
    # the paper's funnel, which an exit ends (the robust options fly these runs to the end)
    rows, summary = _rows(_plan(runs=8, controllers=("ppstsmc-robust",), study=study), tmp_path)
    diverged = [r for r in rows if r["diverged"]]
    s = summary["controllers"]["ppstsmc-robust"]
    assert 0 < len(diverged) < 8 and s["diverged"] == len(diverged)
    assert s["success_rate"] == 1 - len(diverged) / 8
    assert all(r["status"] == "funnel_exit" and r["success"] is False for r in diverged)
    assert all(r["within_budget"] is False for r in diverged)
    assert s["metrics"]["mean_abs_error_x"]["n"] == 8 - len(diverged)  # statistics of the others only


def _toml(tmp_path, text, name):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return str(path)


def test_command_line_writes_the_tables_and_refuses_bad_input(tmp_path, capsys, monkeypatch):
    path = _toml(
        tmp_path,
        '[disturbance]\nkind = "paper"\n[simulation]\nduration = 1.0\n[uncertainty]\nmass_scale = [0.9, 1.1]\n',
        "study",
    )
    out = tmp_path / "mc"
    assert (
        main(
            [
                "montecarlo",
                path,
                "--runs",
                "4",
                "--seed",
                "1",
                "--controllers",
                "ppstsmc,pid",
                "--out",
                str(out),
                "--chunk-size",
                "3",
            ]
        )
        == 0
    )
    shown = capsys.readouterr().out
    assert "success" in shown and "Proposed" in shown and "PID" in shown
    assert (out / "runs.csv").read_text().count("\n") == 1 + 8
    assert pq.read_table(out / "runs.parquet").num_rows == 8
    assert "| Figure | Controller |" in (out / "summary.md").read_text()
    assert main(["montecarlo", path, "--runs", "4", "--seed", "1", "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["montecarlo", path, "--runs", "4", "--seed", "1", "--resume"]) == 2
    assert "--out" in capsys.readouterr().err
    bad = _toml(tmp_path, "[uncertainty]\nmass_scale = [1.2, 0.8]\n", "bad")
    assert main(["montecarlo", bad, "--runs", "4", "--seed", "1"]) == 2
    assert "uncertainty.mass_scale" in capsys.readouterr().err
    far = _toml(  # the paper's funnel cannot open from the error (the default controller's can: accepted)
        tmp_path, '[controller]\nname = "ppstsmc-robust"\n[uncertainty]\ninitial_position = [-1.0, 1.0]\n', "far"
    )
    assert main(["montecarlo", far, "--runs", "4", "--seed", "1"]) == 2
    assert "uncertainty.initial_position" in capsys.readouterr().err
    none = _toml(tmp_path, "[uncertainty]\ndisturbance_phase = [0.0, 1.0]\n", "none")
    assert main(["montecarlo", none, "--runs", "4", "--seed", "1"]) == 2
    assert "no disturbance" in capsys.readouterr().err
    assert main(["montecarlo", path, "--runs", "0", "--seed", "1"]) == 2
    assert main(["montecarlo", path, "--runs", "2", "--seed", "1", "--controllers", "ppstsmc,nope"]) == 2
    monkeypatch.setattr(mc.execution, "SCHEDULER_TIMEOUT", "1s")
    assert main(["montecarlo", path, "--runs", "2", "--seed", "1", "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "Dask scheduler" in capsys.readouterr().err


def test_no_core_module_imports_reports():
    """The dependency points from the command line, the public API (api.py, which draws a Run's figures)
    and the reports to the core, never back: the Markdown summary of a study is written by the command
    line (reports.montecarlo)."""
    package = Path(mc.__file__).parents[1]
    for path in package.rglob("*.py"):
        if path.relative_to(package).parts[0] in ("reports", "cli", "api.py"):  # the layers above the core
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                names = [node.module or ""] + ([a.name for a in node.names] if node.level else [])
                assert not any(n.split(".")[0] == "reports" for n in names), path
            elif isinstance(node, ast.Import):
                assert not any(a.name.startswith("quadtrack.reports") for a in node.names), path


def test_a_summary_shows_itself_in_a_notebook():
    """api.montecarlo's Summary is run_study's dict (summary.json) and Jupyter's HTML of it: the runs,
    each controller's outcomes and headline figures (median and 5-95 %) and a PNG of their spread."""
    import base64
    import html

    from quadtrack import api
    from quadtrack.reports.labels import label

    plan = _plan(runs=4)
    summary = api.montecarlo(plan, chunk_size=4)
    assert isinstance(summary, dict) and dict(summary) == mc.run_study(plan, chunk_size=4)
    page = summary._repr_html_()
    assert "4 runs of 2 controllers, seed 3" in page
    for name, c in summary["controllers"].items():
        z = c["metrics"]["mean_abs_error_z"]
        row = f"<td>{html.escape(label(name))}</td><td>{c['runs']}</td><td>{100 * c['success_rate']:.1f} %</td>"
        assert row in page and f"{z['median']:.4f} ({z['p5']:.4f}..{z['p95']:.4f})" in page, name
    png = page.split("data:image/png;base64,")[1].split("'")[0]
    assert base64.b64decode(png)[:8] == b"\x89PNG\r\n\x1a\n"
    one = api.Summary({**summary, "runs": 1, "controllers": {"pid": summary["controllers"]["pid"]}})
    assert "1 run of 1 controller, seed 3" in one._repr_html_()


def test_runs_csv_written_by_arrow_holds_the_numbers_of_the_rows(tmp_path):
    """runs.csv comes from Arrow's CSV writer: every field reads back to the value of the table's row,
    as the CSV the study wrote by hand before (rows.csv_text) does: floats exactly, a missing figure
    empty, flags true/false."""
    import csv
    import io

    rows, _ = _rows(_plan(runs=4), tmp_path, chunk_size=2)
    new = list(csv.reader(io.StringIO((tmp_path / "runs.csv").read_text())))
    old = list(csv.reader(io.StringIO(mc.rows.csv_text(rows, header=True))))
    assert new[0] == old[0] == list(rows[0]) and len(new) == len(old) == 1 + len(rows)
    for a_row, b_row in zip(new[1:], old[1:]):
        for name, a, b in zip(new[0], a_row, b_row):
            assert a == b or float(a) == float(b), (name, a, b)
    assert any("" in r for r in new[1:]) and {"true", "false"} & set(new[1])
