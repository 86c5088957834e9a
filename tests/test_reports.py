"""Results folders: ``reproduce --out`` writes every figure (PNG and SVG), the tables, results.json and a
self-contained HTML report naming every scenario and controller; ``simulate --out`` does the same for
one run; ``plot`` draws the same figures, byte for byte, from the saved runs; headless Chromium renders
the report; the progress bar shows on a terminal only.

One ``reproduce --out`` for the whole module: drawing the figures is the slow part (about a minute)."""

import base64
import json
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from html import escape as html_escape
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

import quadtrack
from quadtrack.api import simulate_grid
from quadtrack.cli import main
from quadtrack.cli.progress import Phases
from quadtrack.cli.reproduce import CONTROLLERS, realistic
from quadtrack.config import with_overrides
from quadtrack.control.presets import PRESETS
from quadtrack.core.layout import CHANNELS, REC_COLUMNS
from quadtrack.reports import bundle, figures, labels, report
from quadtrack.reports.tables import claim_rows, claim_verdict, markdown_claim_table, markdown_table, study_claims
from quadtrack.results import saved
from quadtrack.results.output import OutputExists, atomic_folder
from quadtrack.studies.paper import SCENARIOS, scenario_config

PNG = b"\x89PNG\r\n\x1a\n"

REPRODUCED = (*SCENARIOS, *realistic())
"""The scenarios of ``quadtrack reproduce``: the paper's, then the same on the realistic vehicle."""


class Named:
    def __init__(self, controller):
        self.controller = controller


def _expected_figures(scenario_controllers) -> list:
    return [name for name, _, _ in figures.plan([Named(c) for c in scenario_controllers])]


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "results"
    assert main(["reproduce", "--out", str(out), "--quiet"]) == 0
    return out


def _check_figure_files(folder, scenario, names, svg=True):
    for name in names:
        png = folder / "figures" / scenario / f"{name}.png"
        assert png.read_bytes()[:8] == PNG, png
        if svg:
            svg_file = folder / "figures" / scenario / f"{name}.svg"
            assert ET.parse(svg_file).getroot().tag.endswith("svg"), svg_file
        height, width = matplotlib.image.imread(png).shape[:2]
        assert width >= 900 and height >= 600, (png, width, height)


def test_reproduce_writes_every_figure_table_and_run(reproduced):
    assert sorted(p.name for p in reproduced.iterdir()) == sorted(bundle.ENTRIES)
    names = _expected_figures(CONTROLLERS)
    # the overlaid set, the proposed controller's own funnel figure, one per base with variants
    assert {
        "trajectory",
        "tracking",
        "errors",
        "attitude",
        "inputs",
        "observer",
        "sliding",
        "errors_ppstsmc",
        "errors_ppstsmc-variants",
    } <= set(names)
    for scenario in REPRODUCED:  # PNG only unless --formats asks for SVG
        _check_figure_files(reproduced, scenario, names, svg=False)
        assert sorted(p.name for p in (reproduced / "figures" / scenario).iterdir()) == sorted(
            f"{n}.png" for n in names
        )
        for c in CONTROLLERS:
            run = saved.load(reproduced / "runs" / scenario / f"{c}.npz")
            assert (run.scenario, run.controller) == (scenario, c)
            m = run.metadata["metrics"]  # a run that stopped early ends at its last valid sample
            assert run.metadata["recorded_until"] == run.series["t"][-1], c
            # decimated to about saved.SAVED_POINTS samples (20 001 recorded: every 10th), unless --full-series
            assert run.metadata["decimation"] == (
                10 if m["status"] == "ok" else saved.decimation(round(m["valid_until"] / 1e-3), saved.SAVED_POINTS)
            ), c
            assert len(run.series["t"]) <= saved.SAVED_POINTS + 1, c
            if m["status"] == "ok":
                assert run.series["t"][-1] == m["valid_until"] == 20.0, c
            else:  # the sample of the failing step is in the metrics but not recorded (saved.from_run)
                assert 0.0 <= m["valid_until"] - run.series["t"][-1] <= 1e-3 + 1e-9, (c, m["valid_until"])
    results = json.loads(
        (reproduced / "results.json").read_text(), parse_constant=lambda c: pytest.fail(f"{c} in results.json")
    )
    assert {s: sorted(r) for s, r in results["scenarios"].items()} == {s: sorted(CONTROLLERS) for s in REPRODUCED}
    tables = (reproduced / "tables.md").read_text()
    assert tables.count("| Proposed |") == len(REPRODUCED) and "(0.0018)" in tables  # the paper's figure


def test_the_html_report_is_self_contained_and_names_everything(reproduced):
    html = (reproduced / "report.html").read_text()
    for scenario in REPRODUCED:
        assert f'<h2 id="scenario-{scenario}">Scenario: {scenario}</h2>' in html
    for c in CONTROLLERS:
        assert c in html, c
    assert f"quadtrack {quadtrack.__version__}" in html and "mean_abs_error" in html and "record_every" in html
    images = re.findall(r'<img alt="[^"]*" src="data:image/png;base64,([A-Za-z0-9+/=]+)">', html)
    names = _expected_figures(CONTROLLERS)
    assert len(images) == len(REPRODUCED) * len(names)
    embedded = {base64.b64decode(i) for i in images}
    files = {p.read_bytes() for p in reproduced.glob("figures/*/*.png")}
    assert embedded == files
    assert not re.search(r'(src|href)="(?!data:|#|runs/)', html)  # nothing outside the page but the runs
    md = (reproduced / "report.md").read_text()
    for target in re.findall(r"\]\(([^)#]+)\)", md):
        assert (reproduced / target).is_file(), target
    assert all(c in md for c in CONTROLLERS) and all(f"## Scenario: {s}" in md for s in REPRODUCED)


@pytest.mark.skipif(
    shutil.which("chromium") is None, reason="chromium is not installed (Debian: apt-get install -y chromium)"
)
def test_chromium_renders_the_report(reproduced, tmp_path):
    shot = tmp_path / "report.png"
    subprocess.run(
        [
            "chromium",
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={tmp_path / 'profile'}",
            f"--screenshot={shot}",
            "--window-size=1400,8000",
            (reproduced / "report.html").as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    image = matplotlib.image.imread(shot)[..., :3]
    assert image.shape[:2] == (8000, 1400)
    ink = (image < 0.9).any(axis=2).mean()
    assert ink > 0.05, f"only {ink:.1%} of the screenshot is not white"
    # the proposed controller's colour is drawn only in the figures: they were decoded and shown
    vermillion = np.array([0xD5, 0x5E, 0x00]) / 255
    assert (np.abs(image - vermillion).max(axis=2) < 0.08).sum() > 2000


def test_simulate_out_and_plot_give_the_same_figures(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("hover.toml").write_text(
        '[controller]\nname = "eerl"\n[simulation]\nduration = 2.0\n[disturbance]\nkind = "paper"\n'
    )
    assert (
        main(["simulate", "hover.toml", "--out", "one", "--export", "csv,mat", "--formats", "png,svg", "--quiet"]) == 0
    )
    names = _expected_figures(["eerl"])
    assert len(names) == 7
    _check_figure_files(Path("one"), "hover", names)
    assert sorted(p.name for p in Path("one/runs/hover").iterdir()) == ["eerl.csv", "eerl.mat", "eerl.npz"]
    html = Path("one/report.html").read_text()
    assert "Scenario: hover" in html and "eerl" in html and "seed&#x27;s published figure" not in html
    assert main(["plot", "one/runs/hover/eerl.npz", "--out", "again", "--formats", "png,svg", "--quiet"]) == 0
    assert sorted(p.name for p in Path("again").iterdir()) == ["figures"]
    for kind in ("png", "svg"):
        for name in names:
            a, b = Path(f"one/figures/hover/{name}.{kind}"), Path(f"again/figures/hover/{name}.{kind}")
            assert a.read_bytes() == b.read_bytes(), (name, kind)
    assert main(["plot", "one/runs/hover/eerl.npz", "--out", "again", "--quiet"]) == 2  # exists: refused
    # drawn in this process instead of the commands' worker processes: the same bytes again
    (png, svg) = bundle._draw(("one/runs/hover/eerl.npz",), "errors", Path("here") / "errors", ("png", "svg"))
    assert png.read_bytes() == Path("one/figures/hover/errors.png").read_bytes()
    assert svg.read_bytes() == Path("one/figures/hover/errors.svg").read_bytes()


def test_figures_from_memory_and_from_the_file_plot_the_same_arrays(tmp_path):
    config = with_overrides(scenario_config("disturbed"), simulation={"duration": 0.5})
    outcome = simulate_grid({"disturbed": {"ppstsmc": config}}).runs["disturbed"]["ppstsmc"]
    live = saved.from_run("disturbed", "ppstsmc", outcome)
    saved.save(live, tmp_path / "r", ("npz",))
    loaded = saved.load(tmp_path / "r.npz")
    for name in ("tracking", "errors"):
        a, b = (figures.FIGURES[name][0]([r]) for r in (live, loaded))
        lines_a = [l.get_xydata() for ax in a.axes for l in ax.get_lines()]
        lines_b = [l.get_xydata() for ax in b.axes for l in ax.get_lines()]
        assert len(lines_a) == len(lines_b) >= 8
        assert all(x.tobytes() == y.tobytes() for x, y in zip(lines_a, lines_b))


def test_funnel_figure_encloses_the_error_it_shows(tmp_path):
    """In the errors figure, every plotted error lies between the funnel bounds drawn in its panel."""
    config = with_overrides(scenario_config("disturbed"), simulation={"duration": 1.0})
    outcome = simulate_grid({"disturbed": {"ppstsmc": config}}).runs["disturbed"]["ppstsmc"]
    fig = figures.errors([saved.from_run("disturbed", "ppstsmc", outcome)])
    for ax in fig.axes[0:18:3] + fig.axes[1:18:3]:  # whole run and zoomed panels
        bound_lines = [l.get_ydata() for l in ax.get_lines() if l.get_color() == figures.BOUND]
        (error,) = [l.get_ydata() for l in ax.get_lines() if l.get_color() == figures.colour("ppstsmc")]
        lower, upper = bound_lines
        assert np.all(lower < error) and np.all(error < upper)
        lo, hi = ax.get_ylim()
        assert lo <= lower.min() and upper.max() <= hi  # the funnel is inside the panel's view


def test_styles_are_fixed_per_name():
    assert figures.style("ppstsmc") == {"color": "#D55E00", "linestyle": "-"}
    assert figures.style("eerl-observer") == {"color": figures.COLOURS["eerl"], "linestyle": figures.DASHED}
    assert figures.style("ppstsmc-funnel")["color"] == figures.VARIANT_COLOURS["funnel"]
    styles = [tuple(figures.style(c).values()) for c in CONTROLLERS]
    assert len(set(styles)) == len(CONTROLLERS)  # every controller of reproduce is told apart
    assert figures.style("my-own") == figures.style("my-own")  # any other name: stable


def test_a_results_folder_keeps_foreign_files_and_replaces_its_own_with_force(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    for force, text in ((False, "first"), (True, "second")):
        with atomic_folder(out, ("results.json", "figures"), force) as stage:
            (stage / "figures").mkdir()
            (stage / "figures" / "a.png").write_text(text)
            (stage / "results.json").write_text(text)
        assert (out / "results.json").read_text() == text and (out / "figures" / "a.png").read_text() == text
    with pytest.raises(OutputExists, match="results.json exists"):
        with atomic_folder(out, ("results.json",), False):
            pytest.fail("the body must not run")
    with pytest.raises(RuntimeError):
        with atomic_folder(tmp_path / "new", ("results.json",), False) as stage:
            (stage / "results.json").write_text("half")
            raise RuntimeError
    assert (out / "notes.txt").read_text() == "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left


def test_progress_shows_on_a_terminal_only(monkeypatch, capsys):
    for env, quiet, shown in (("1", False, True), ("1", True, False), ("0", False, False)):
        monkeypatch.setenv("TTY_COMPATIBLE", env)
        with Phases(quiet) as phases:
            phases.expect(2)
            phases.step("simulating 30 runs")
            phases.step("figure normal/errors")
        out = capsys.readouterr().out
        assert ("figure normal/errors" in out) == shown, (env, quiet, out)


# --- runs that stopped early, labels ----------------------------------------------------------------


def _stopped_runs():
    """A run that stops at its first step (beta = 1000: the gain would overflow at once; no sample
    recorded), one that leaves its funnel (the paper's, which an exit ends) at 75 ms, and a one-sample
    prefix of it, all 0.2 s long."""
    base = with_overrides(scenario_config("disturbed"), simulation={"duration": 0.2})
    controller = base.model_dump()["controller"]
    at_once = with_overrides(base, controller={**controller, "outer": {"law_params": {"beta": 1000.0}}})
    seed_funnel = with_overrides(scenario_config("disturbed", "ppstsmc-robust"), simulation={"duration": 0.2})
    pushed = with_overrides(seed_funnel, disturbance={"kind": "harmonic", "offset": 200.0, "channels": ["x"]})
    study = simulate_grid({"disturbed": {"ppstsmc": at_once, "eerl": pushed}}).runs["disturbed"]
    empty, early = (saved.from_run("disturbed", c, study[c]) for c in ("ppstsmc", "eerl"))
    one = saved.RecordedRun({k: v[:1] for k, v in early.series.items()}, {**early.metadata, "controller": "sta"})
    return empty, early, one


def test_figures_of_runs_with_no_or_one_sample_draw(tmp_path):
    empty, early, one = _stopped_runs()
    assert len(empty.series["t"]) == 0 and len(one.series["t"]) == 1 and empty.metadata["metrics"]["diverged"]
    for group in ([empty], [empty, early, one]):  # every figure function; the plan's others repeat errors
        for name, _, build in figures.plan(group)[: len(figures.FIGURES)]:
            fig = build()
            if len(group) > 1:  # laying out and drawing raises nothing (the next test saves [empty]'s)
                fig.savefig(tmp_path / "f.png", dpi=20)
            legend = [t.get_text() for t in fig.legends[0].get_texts()]
            for run in build.args[0]:  # every run drawn is named, and how it stopped
                assert any(t.startswith(figures.label(run.controller) + " (") for t in legend), (name, legend)
    legend = [t.get_text() for t in figures.tracking([empty, early]).legends[0].get_texts()]
    assert "Proposed (gain overflow at 0 s, nothing recorded)" in legend and figures.STOPPED in legend


def test_simulate_out_of_a_run_that_stops_at_its_first_step(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("c.toml").write_text(
        '[controller]\nname = "ppstsmc"\n[controller.outer.law_params]\nbeta = 1000.0\n[simulation]\nduration = 0.1\n'
    )
    assert main(["simulate", "c.toml", "--out", "one", "--quiet"]) == 0
    run = saved.load(Path("one/runs").glob("*/ppstsmc.npz").__next__())
    assert len(run.series["t"]) == 0 and run.metadata["metrics"]["status"] == "gain_overflow"
    assert len(list(Path("one/figures").glob("*/*.png"))) == len(_expected_figures(["ppstsmc"]))
    assert "gain_overflow" in Path("one/report.md").read_text()


def _recorded(name):
    """A two-sample run of controller ``name``, for figures that need no simulation."""
    funnel = {"rho0": 1.0, "rhoinf": 0.1, "kappa": 1.0, "delta_plus": 1.0, "delta_minus": 1.0}
    return saved.RecordedRun(
        {c: np.array([0.0, 0.1]) for c in REC_COLUMNS},
        {
            "controller": name,
            "scenario": "s",
            "metrics": _ok(),
            "funnel": {c: funnel for c in CHANNELS},
            "transform": {"outer": "raw", "inner": "raw"},
            "config": {"simulation": {"duration": 0.1}},
        },
    )


def _ok():
    return {"status": "ok", "diverged": False, "status_text": "completed", "status_time": None}


def test_every_preset_has_a_display_name_used_by_figures_and_report():
    assert set(labels.LABELS) == set(PRESETS)
    assert len(set(labels.LABELS.values())) == len(labels.LABELS)  # told apart
    assert labels.label("ppstsmc-funnel") == "Proposed \u2212 funnel" and labels.label("se3") == "SE(3)"
    assert labels.label("pid-observer") == "PID \u2212 observer" and labels.label("my-own") == "my-own"
    fig = figures.tracking([_recorded("pid"), _recorded("ppstsmc-expgain")])
    assert [t.get_text() for t in fig.legends[0].get_texts()][:2] == ["PID", "Proposed \u2212 expgain"]
    assert figures.plan([_recorded("se3"), _recorded("se3-observer")])[-1][1].startswith(
        "SE(3) against its variants without one ingredient (SE(3) \u2212 observer)."
    )
    blocks = report.contents(
        "t",
        "c",
        {"s": {"results": {"sta": _ok(), "ppstsmc": _ok()}, "figures": [], "runs": {}}},
        {"simulation": {}, "configs": {}, "designs": {}},
        False,
    )
    text = report.markdown([b for b in blocks if not isinstance(b, report.Table)])
    assert "Controllers: STA (sta), Proposed (ppstsmc)." in text
    assert "Status: STA: completed; Proposed: completed." in text


def test_the_reports_name_every_controller_and_build_no_table_of_their_own(reproduced):
    """Every table of report.md is tables.markdown_claim_table's (the paper's claim, first) or
    markdown_table's (which escape the pipes in the headers), and both reports name every controller by
    its display name and its key."""
    md = (reproduced / "report.md").read_text()
    html = (reproduced / "report.html").read_text()
    results = json.loads((reproduced / "results.json").read_text())["scenarios"]
    found = re.findall(r"^\|.*\|$(?:\n^\|.*\|$)*", md, flags=re.M)
    assert found == [markdown_claim_table(study_claims(results))] + [markdown_table(s, results[s]) for s in REPRODUCED]
    for c in CONTROLLERS:
        assert labels.described(c) in md and html_escape(labels.described(c)) in html, c


def test_the_report_carries_the_seed_claim_and_the_gains_flown(reproduced):
    """report.html, report.md and tables.md hold the paper claim's ratios and verdict (the README's, from
    tables.claim_verdict) and the gains each controller flew (the design, not the empty overrides)."""
    results = json.loads((reproduced / "results.json").read_text())
    claims = study_claims(results["scenarios"])
    verdict = claim_verdict(claims)
    assert verdict.startswith("Paper's claim (") and ("HOLDS" in verdict or "DOES NOT HOLD" in verdict)
    texts = {name: (reproduced / name).read_text() for name in ("report.html", "report.md", "tables.md")}
    for name, text in texts.items():
        assert (html_escape(verdict) if name.endswith(".html") else verdict) in text, name
        for scenario in claims:  # every ratio, as printed in the paper claim's rows
            for s, baseline, cells in claim_rows(claims):
                row = (scenario, baseline, *cells)
                if s == scenario and name.endswith(".html"):
                    assert "".join(f"<td>{html_escape(c)}</td>" for c in row) in text, (name, row)
                elif s == scenario:
                    assert "| " + " | ".join(row) + " |" in text, (name, row)
    designs = results["settings"]["designs"]
    for key in ("normal/ppstsmc", "disturbed/eerl", "normal/sta"):
        outer = designs[key]["outer"]
        shown = f"kp1 = {outer['law_params']['kp1']:.6g}" if "kp1" in outer["law_params"] else None
        line = report.flown(designs[key])
        assert line.startswith("outer: ") and "; inner: " in line
        assert f"observer_gain {outer['observer_gain']:.6g}" in line
        assert shown is None or shown in line
        assert f"<dt>{html_escape(key)}</dt><dd>{html_escape(line)}</dd>" in texts["report.html"], key
        assert f"- **{key}**: {line}" in texts["report.md"], key


def test_a_chattering_input_is_drawn_as_its_mean_over_a_light_band_under_every_line():
    """In the inputs and observer figures each run is the mean over 1/BINS of the run (a line) and the
    range within it (a band below all lines): a run that chatters at +-1 around 0 shows as a line at
    0 with a band from -1 to 1, and a smooth run's line stays on top of that band."""
    n = 2001
    t = np.linspace(0.0, 2.0, n)
    chatter, smooth = _recorded("sta"), _recorded("pid")
    chatter.series.update({c: np.where(np.arange(n) % 2 == 0, 1.0, -1.0) for c in REC_COLUMNS}, t=t)
    smooth.series.update({c: 0.5 * t for c in REC_COLUMNS}, t=t)
    for run in (chatter, smooth):
        run.metadata["config"]["plant"] = {"rotor_min": None, "rotor_max": None}
    for build in (figures.inputs, figures.observer):
        ax = build([chatter, smooth]).axes[0]
        lines = {line.get_label(): line for line in ax.get_lines()}
        bands = ax.collections
        assert len(bands) == 2 and all(
            b.get_zorder() < min(line.get_zorder() for line in lines.values()) for b in bands
        )
        mean = lines["STA"].get_ydata()
        assert len(mean) == figures.BINS and np.abs(mean).max() <= 1.0 / 20
        lo, hi = bands[0].get_paths()[0].vertices[:, 1].min(), bands[0].get_paths()[0].vertices[:, 1].max()
        assert (lo, hi) == (-1.0, 1.0)
        assert np.allclose(lines["PID"].get_ydata(), 0.5 * lines["PID"].get_xdata())


def test_full_series_saves_every_sample_and_the_default_about_saved_points(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("hover.toml").write_text('[controller]\nname = "pid"\n[simulation]\nduration = 4.5\n')
    assert main(["simulate", "hover.toml", "--out", "few", "--quiet"]) == 0
    assert main(["simulate", "hover.toml", "--out", "all", "--full-series", "--quiet"]) == 0
    few, full = (saved.load(f"{d}/runs/hover/pid.npz") for d in ("few", "all"))
    assert len(full.series["t"]) == 4501 and full.metadata["decimation"] == 1
    assert few.metadata["decimation"] == 3 and len(few.series["t"]) == 1501
    assert few.series["U1"].tobytes() == full.series["U1"][::3].tobytes()
    assert few.metadata["metrics"] == full.metadata["metrics"]
