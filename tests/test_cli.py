"""The command line with bad input, numerical faults and interrupts.

Every user error exits with status 2 and one line on stderr; an internal error exits 1 and says how
to report it; a diverging run reports its cause and time in its JSON and its table; outputs are
claimed before any simulation and written atomically; Ctrl-C (SIGINT) exits 130, leaves no partial
file and says what was kept. ``test_bad_inputs_table`` also writes docs/bad-inputs.md (see there).
"""

import json
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import replace
from functools import partial
from pathlib import Path
from types import SimpleNamespace

import pytest
from hypothesis import settings
from test_untrusted import FOREIGN, made, run_case  # noqa: F401 - made is the fixture of the FOREIGN cases

import quadtrack.simulation.run as run_module
from quadtrack import __version__
from quadtrack import api as study_module
from quadtrack.api import simulate_grid
from quadtrack.cli import main, parser, progress
from quadtrack.config import Config, FieldError
from quadtrack.core.layout import N_DIAG, STATUS_NAMES, STATUS_TEXT
from quadtrack.montecarlo import storage
from quadtrack.results import output
from quadtrack.simulation.metrics import DEFINITIONS

DOC = Path(__file__).parents[1] / "docs" / "bad-inputs.md"
CONFIG = "config.toml"


@pytest.fixture(autouse=True)
def fresh_process(monkeypatch):
    """Each in-process command starts as a new process would: nothing written yet."""
    monkeypatch.setattr(output, "_written", [])


def cli(capsys, *argv):
    """Run the command in-process: (exit status, stdout, stderr)."""
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


# --- bad inputs: (what, configuration file text or None, command line, text the message must hold) --
# The command line's CONFIG stands for the configuration file written from the text.
BAD_INPUTS = [
    ("negative mass", "[plant]\nmass = -2.0", ["simulate", CONFIG], "plant.mass"),
    ("zero inertia", "[plant]\nix = 0.0", ["simulate", CONFIG], "plant.ix"),
    ("number given as a string", '[plant]\nmass = "2 kg"', ["simulate", CONFIG], "plant.mass"),
    ("boolean for a number", "[simulation]\ndt = true", ["simulate", CONFIG], "simulation.dt"),
    ("TOML nan", "[plant]\ngravity = nan", ["simulate", CONFIG], "plant.gravity"),
    (
        "TOML inf in a gain",
        "[controller.outer.law_params]\nk = inf",
        ["simulate", CONFIG],
        "controller.outer.law_params.k",
    ),
    ("misspelled key", "[plant]\nmas = 2.0", ["simulate", CONFIG], "plant.mas: unknown key; did you mean 'mass'?"),
    ("unknown vehicle", '[plant]\nvehicle = "hummingbrd"', ["simulate", CONFIG], "plant.vehicle"),
    (
        "rotor efficiency above 1",
        '[plant]\nkind = "rigid_body"\n[plant.rotors]\nefficiency = [1.2, 1.0, 1.0, 1.0]',
        ["simulate", CONFIG],
        "plant.rotors.efficiency[0]: out of range",
    ),
    (
        "thrust limits on the rigid body",
        '[plant]\nkind = "rigid_body"\nrotor_max = 15.0',
        ["simulate", CONFIG],
        "plant.rotor_max: is not used by kind = 'rigid_body'",
    ),
    ("negative rotor lag", "[plant.rotors]\ntau_m = -0.01", ["simulate", CONFIG], "plant.rotors.tau_m"),
    ("negative sensor delay", "[plant.sensors]\ndelay = -1", ["simulate", CONFIG], "plant.sensors.delay"),
    ("misspelled section", "[plnt]\nmass = 2.0", ["simulate", CONFIG], "plnt: unknown key; did you mean 'plant'?"),
    (
        "misspelled override key",
        "[controller.outer.surface]\nc33 = 2.0",
        ["simulate", CONFIG],
        "controller.outer.surface.c33: unknown key; did you mean 'c3'?",
    ),
    (
        "misspelled law parameter",
        "[controller.inner.law_params]\nkp3 = 1.0",
        ["simulate", CONFIG],
        "controller.inner.law_params.kp3: unknown key",
    ),
    ("unknown controller", '[controller]\nname = "ppstmc"', ["simulate", CONFIG], "controller.name"),
    (
        "controller name in capitals",
        '[controller]\nname = "PID"',
        ["simulate", CONFIG],
        "controller.name: unknown controller; did you mean 'pid'?",
    ),
    (
        "unknown reaching law",
        '[controller.outer]\nlaw = "super_twisting"',
        ["simulate", CONFIG],
        "controller.outer.law",
    ),
    ("section given as a number", "plant = 3", ["simulate", CONFIG], "plant: not a table"),
    ("rotor limits reversed", "[plant]\nrotor_min = 5.0\nrotor_max = 2.0", ["simulate", CONFIG], "plant.rotor_min"),
    ("negative model mass", "[model]\nmass = -1.0", ["simulate", CONFIG], "model.mass"),
    (
        "rho0 not above rhoinf",
        "[controller.outer.funnel.x]\nrho0 = 0.01",
        ["simulate", CONFIG],
        "controller.outer.funnel.x.rho0",
    ),
    (
        "rhoinf zero",
        "[controller.outer.funnel.z]\nrhoinf = 0.0",
        ["simulate", CONFIG],
        "controller.outer.funnel.z.rhoinf",
    ),
    (
        "kappa negative",
        "[controller.inner.funnel.psi]\nkappa = -1.0",
        ["simulate", CONFIG],
        "controller.inner.funnel.psi.kappa",
    ),
    (
        "delta+ zero",
        "[controller.outer.funnel.y]\ndelta_plus = 0.0",
        ["simulate", CONFIG],
        "controller.outer.funnel.y.delta_plus",
    ),
    (
        "delta- negative",
        "[controller.inner.funnel.phi]\ndelta_minus = -0.5",
        ["simulate", CONFIG],
        "controller.inner.funnel.phi.delta_minus",
    ),
    (
        "unknown funnel channel",
        "[controller.inner.funnel.ps]\nrho0 = 1.0",
        ["simulate", CONFIG],
        "controller.inner.funnel.ps",
    ),
    (
        "surface exponent a = 2",
        "[controller.outer.surface]\na = 2.0",
        ["simulate", CONFIG],
        "controller.outer.surface.a",
    ),
    ("surface c2 below 1", "[controller.inner.surface]\nc2 = 0.5", ["simulate", CONFIG], "controller.inner.surface.c2"),
    (
        "negative gain",
        "[controller.outer.law_params]\nkp1 = -2.0",
        ["simulate", CONFIG],
        "controller.outer.law_params.kp1",
    ),
    (
        "negative beta",
        "[controller.inner.law_params]\nbeta = -1.0",
        ["simulate", CONFIG],
        "controller.inner.law_params.beta",
    ),
    (
        "changed law without its parameters",
        '[controller.outer]\nlaw = "pi"',
        ["simulate", CONFIG],
        "controller.outer.law_params.kp: missing",
    ),
    (
        "EERL delta0 not below 1",
        '[controller.inner]\nlaw = "eerl"\nlaw_params = {k = 1.0, delta0 = 1.5, alpha = 1.0, p = 1.0, e_floor = 0.01}',
        ["simulate", CONFIG],
        "controller.inner.law_params.delta0",
    ),
    (
        "fixed-time exponent a1 not below 1",
        '[controller.outer]\ntransform = "raw"\nlaw = "ifpprl"\n'
        "law_params = {k1 = 1.0, k2 = 1.0, k3 = 1.0, a1 = 1.2, a2 = 1.5}",
        ["simulate", CONFIG],
        "controller.outer.law_params.a1",
    ),
    (
        "observer gain too large for dt",
        "[controller.outer]\nobserver_gain = 1500.0",
        ["simulate", CONFIG],
        "controller.outer.observer_gain",
    ),
    ("command filter too fast for dt", "[controller]\nfilter_wn = 600.0", ["simulate", CONFIG], "controller.filter_wn"),
    ("tilt bound at pi/2", "[controller]\ntilt_max = 1.6", ["simulate", CONFIG], "controller.tilt_max"),
    ("zero step", "[simulation]\ndt = 0.0", ["simulate", CONFIG], "simulation.dt"),
    ("step longer than the run", "[simulation]\ndt = 0.05\nduration = 0.01", ["simulate", CONFIG], "simulation.dt"),
    (
        "duration not a whole number of steps",
        "[simulation]\nduration = 1.0005",
        ["simulate", CONFIG],
        "simulation.duration",
    ),
    (
        "far too many steps",
        "[simulation]\ndt = 1e-6\nduration = 200.0",
        ["simulate", CONFIG],
        "simulation.dt: too many plant steps",
    ),
    ("subnormal step", "[simulation]\ndt = 5e-324", ["simulate", CONFIG], "simulation.dt: out of range"),
    (
        "step far below a microsecond",
        "[simulation]\ndt = 1e-320\nduration = 1e-320",
        ["simulate", CONFIG],
        "simulation.dt: out of range",
    ),
    ("no plant substep", "[simulation]\nsubsteps = 0", ["simulate", CONFIG], "simulation.substeps"),
    ("fractional substeps", "[simulation]\nsubsteps = 1.5", ["simulate", CONFIG], "simulation.substeps"),
    (
        "recording interval beyond the run",
        "[simulation]\nrecord_every = 50000",
        ["simulate", CONFIG],
        "simulation.record_every",
    ),
    (
        "initial x outside the paper's funnel",
        '[controller]\nname = "ppstsmc-robust"\n[initial]\nposition = [1.0, 0.0, 0.0]',
        ["simulate", CONFIG],
        "initial.position[0]",
    ),
    (
        "initial yaw outside the paper's funnel",
        '[controller]\nname = "ppstsmc-robust"\n[initial]\nattitude = [0.0, 0.0, 0.6]',
        ["simulate", CONFIG],
        "initial.attitude[2]",
    ),
    ("initial roll beyond pi/2", "[initial]\nattitude = [1.6, 0.0, 0.0]", ["simulate", CONFIG], "initial.attitude[0]"),
    (
        "initial speed beyond sanity",
        "[initial]\nvelocity = [2000.0, 0.0, 0.0]",
        ["simulate", CONFIG],
        "initial.velocity[0]",
    ),
    ("array too short", "[initial]\nposition = [0.0, 0.0]", ["simulate", CONFIG], "initial.position"),
    (
        "unknown disturbance channel",
        '[disturbance]\nkind = "harmonic"\nchannels = ["w"]',
        ["simulate", CONFIG],
        "disturbance.channels[0]",
    ),
    (
        "disturbance field its kind ignores",
        '[disturbance]\nkind = "paper"\na = 2.0',
        ["simulate", CONFIG],
        "disturbance.a",
    ),
    ("unknown reference kind", '[reference]\nkind = "circel"', ["simulate", CONFIG], "reference.kind"),
    (
        "unknown reference parameter",
        '[reference]\nkind = "circle"\nparams = {radus = 1.0}',
        ["simulate", CONFIG],
        "reference.params.radus",
    ),
    ("file not TOML", "[plant\nmass = 2.0", ["simulate", CONFIG], f"{CONFIG}: not valid TOML"),
    ("file not UTF-8", None, ["simulate", "latin1.toml"], "latin1.toml: not UTF-8 text"),
    ("missing file", None, ["simulate", "missing.toml"], "missing.toml: no such file"),
    ("folder instead of a file", None, ["simulate", "folder"], "folder: is a folder"),
    ("missing saved run", None, ["plot", "missing.npz", "--out", "figures"], "missing.npz: no such file"),
    ("folder instead of a saved run", None, ["plot", "folder", "--out", "figures"], "folder: is a folder"),
    ("unknown command", None, ["simulat"], "invalid choice: 'simulat'"),
    ("missing argument", None, ["simulate"], "required: CONFIG.toml"),
    ("unknown option", None, ["reproduce", "--jsn", "r.json"], "unrecognized arguments: --jsn"),
    (
        "misspelled controller option",
        "",
        ["montecarlo", CONFIG, "--runs", "2", "--seed", "0", "--controllers", "ifprrl"],
        "unknown controller 'ifprrl'; did you mean 'ifpprl'?",
    ),
    ("export without a results folder", "", ["simulate", CONFIG, "--export", "csv"], "--export csv needs --out"),
    ("result exists, no --force", "", ["simulate", CONFIG, "--json", "taken.json"], "taken.json exists"),
    ("result path is a folder", "", ["simulate", CONFIG, "--json", "folder", "--force"], "folder is a folder"),
    ("result folder is a file", "", ["simulate", CONFIG, "--json", "taken.json/r.json"], "taken.json is not a folder"),
    (
        "--json and --out the same path",
        "",
        ["simulate", CONFIG, "--json", "res", "--out", "res"],
        "--json res and --out res overlap",
    ),
    (
        "--json where the results folder writes",
        "",
        ["simulate", CONFIG, "--json", "res/results.json", "--out", "res"],
        "--json res/results.json and --out res overlap",
    ),
    (
        "--out inside the --json file",
        "",
        ["reproduce", "--json", "res", "--out", "res/all"],
        "--json res and --out res/all overlap",
    ),
    ("configuration path with a trailing slash", "", ["simulate", f"{CONFIG}/"], f"{CONFIG}/: ends in '/'"),
    (
        "study path with a trailing slash",
        "",
        ["montecarlo", f"{CONFIG}/", "--runs", "2", "--seed", "0"],
        f"{CONFIG}/: ends in '/'",
    ),
    ("saved run path with a trailing slash", None, ["plot", "run.npz/", "--out", "figures"], "run.npz/: ends in '/'"),
    (
        "recorded series beyond the memory",
        "[simulation]\nduration = 3600.0\ndt = 3.6e-5",
        ["simulate", CONFIG, "--out", "res"],
        "simulation.record_every: recording 100,000,001 samples",
    ),
    (
        "--runs beyond what a study can hold",
        "",
        ["montecarlo", CONFIG, "--runs", "1000000000000", "--seed", "0"],
        "runs: too many runs for one study of 1 controller",
    ),
    (
        "--runs x controllers beyond what a study can hold",
        "",
        [
            "montecarlo",
            CONFIG,
            "--runs",
            "1000000",
            "--seed",
            "0",
            "--controllers",
            "ppstsmc,eerl,ifpprl,sta,pid,se3,ppstsmc-funnel,ppstsmc-surface,ppstsmc-expgain,ppstsmc-observer,eerl-observer",
        ],
        "runs: too many runs for one study of 11 controllers",
    ),
    (
        "--runs beyond the free disk",
        "",
        ["montecarlo", CONFIG, "--runs", "1000000", "--seed", "0", "--out", "mc"],
        "mc: the study's table needs about 3.8 GiB and only 1.0 GiB are free there",
    ),
    (
        "study folder is a file",
        "",
        ["montecarlo", CONFIG, "--runs", "2", "--seed", "0", "--out", "taken.json"],
        "taken.json exists and is not a folder",
    ),
    (
        "--resume without --out",
        "",
        ["montecarlo", CONFIG, "--runs", "2", "--seed", "0", "--resume"],
        "--resume needs the --out folder",
    ),
    (
        "--scheduler without dask installed",
        "",
        ["montecarlo", CONFIG, "--runs", "2", "--seed", "0", "--scheduler", "tcp://127.0.0.1:8786"],
        "pip install 'quadtrack[distributed]'",
    ),
    (
        "study: a rotor limit scale without rotor limits",
        "[uncertainty]\nrotor_limit_scale = [0.9, 1.1]",
        ["montecarlo", CONFIG, "--runs", "2", "--seed", "0"],
        "uncertainty.rotor_limit_scale: the rotors have no thrust limit to scale",
    ),
    (
        "study: a rotor limit scale that puts the ceiling below the floor",
        "[plant]\nrotor_min = 14.0\nrotor_max = 15.0\n[uncertainty]\nrotor_limit_scale = [0.9, 1.1]",
        ["montecarlo", CONFIG, "--runs", "2", "--seed", "0"],
        "uncertainty.rotor_limit_scale: puts the thrust ceiling at or below the floor",
    ),
    (
        "study: a reference speed scale reaching zero",
        "[uncertainty]\nreference_speed_scale = [0.0, 1.5]",
        ["montecarlo", CONFIG, "--runs", "2", "--seed", "0"],
        "uncertainty.reference_speed_scale: a scale must be positive",
    ),
    (
        "tune: --scenarios files that do not share [simulation]",
        "[simulation]\nduration = 2.0\n[uncertainty]\nmass_scale = [0.9, 1.1]",
        ["tune", "pid", "--scenarios", CONFIG, "other.toml", "--evaluations", "2", "--population", "2"],
        "--scenarios: the files must share their [simulation] settings",
    ),
    (
        "tune: evaluations not a multiple of the population",
        "",
        ["tune", "pid", "--evaluations", "5", "--population", "2"],
        "--evaluations (5) must be a multiple of --population (2), e.g. 4",
    ),
    ("tune without cma installed", "", ["tune", "pid"], "pip install 'quadtrack[tune]'"),
    ("envelope: one point per axis", "", ["envelope", "--out", "env", "--points", "1"], "--points: must be"),
    (
        "envelope: a grid beyond what one envelope holds",
        "",
        ["envelope", "--out", "env", "--points", "1000000000"],
        "points: too large a grid for one envelope",
    ),
    (
        "envelope: a grid of a huge integer",
        "",
        ["envelope", "--out", "env", "--points", str(10**30)],
        "points: too large a grid for one envelope",
    ),
    (
        "envelope: a grid of too much flight",
        "[simulation]\nduration = 3600.0",
        ["envelope", CONFIG, "--out", "env", "--points", "3000", "--mass-points", "2", "--controllers", "pid"],
        "points: too much flight for one envelope",
    ),
    ("a key 100,000 levels deep", None, ["simulate", "deep.toml"], "deep.toml: nested too deeply"),
    ("arrays 100,000 levels deep", None, ["simulate", "arrays.toml"], "arrays.toml: nested too deeply"),
    ("a saved run that is a FIFO", None, ["plot", "fifo.npz", "--out", "figures"], "fifo.npz: not a regular file"),
    (
        "tune: its state file a planted link",
        "",
        ["tune", "pid", "--out", "tuned", "--evaluations", "2", "--population", "2"],
        "pid.state.json is a symbolic link",
    ),
    (
        "simulate: --json a FIFO, with --force",
        "",
        ["simulate", CONFIG, "--json", "out.json", "--force"],
        "out.json: not a regular file; give the name of a file to write",
    ),
    (
        "tune: its state file a FIFO",
        "",
        ["tune", "pid", "--out", "tuned", "--evaluations", "2", "--population", "2"],
        "tuned/pid.state.json: not a regular file",
    ),
    (
        "simulate: a figure folder a planted link",
        "",
        ["simulate", CONFIG, "--out", "res"],
        "res/figures is a symbolic link",
    ),
    (
        "envelope: its table a planted link",
        "",
        ["envelope", "--out", "env"],
        "env/envelope.md is a symbolic link",
    ),
]


def _planted(link: str):
    """A setup: ``link`` a symbolic link to victim.txt, the file an attacker wants overwritten."""

    def plant(m):
        Path("victim.txt").write_text("precious\n")
        Path(link).parent.mkdir(parents=True, exist_ok=True)
        Path(link).symlink_to(Path("victim.txt").absolute())

    return plant


BOUND = 5.0
"""Seconds of this process's CPU within which every bad input is refused (no work that grows with the
input; CPU time, so that a machine loaded by other work does not fail the bound)."""

SETUPS = {
    "a key 100,000 levels deep": lambda m: Path("deep.toml").write_text("a" + ".b" * 100_000 + " = 1\n"),
    "arrays 100,000 levels deep": lambda m: Path("arrays.toml").write_text("a = " + "[" * 100_000 + "]" * 100_000),
    "a saved run that is a FIFO": lambda m: os.mkfifo("fifo.npz"),
    "tune: its state file a planted link": _planted("tuned/pid.state.json"),
    "simulate: a figure folder a planted link": _planted("res/figures"),
    "tune: its state file a FIFO": lambda m: (Path("tuned").mkdir(), os.mkfifo("tuned/pid.state.json")),
    "simulate: --json a FIFO, with --force": lambda m: os.mkfifo("out.json"),
    "envelope: its table a planted link": _planted("env/envelope.md"),
    "tune: --scenarios files that do not share [simulation]": lambda m: Path("other.toml").write_text(
        "[uncertainty]\nmass_scale = [0.9, 1.1]\n"
    ),
    "tune without cma installed": lambda m: m.setitem(sys.modules, "cma", None),
    "recorded series beyond the memory": lambda m: m.setattr(study_module, "_available_memory", lambda: 16 * 2**30),
    "--runs beyond the free disk": lambda m: m.setattr(
        storage.shutil, "disk_usage", lambda path: SimpleNamespace(free=2**30)
    ),
    "--scheduler without dask installed": lambda m: m.setitem(sys.modules, "dask.distributed", None),
}
"""The state of the machine some bad inputs meet (memory, disk, installed packages), fixed so that their
messages are the same on every machine."""


def _setup(tmp_path, text):
    (tmp_path / "folder").mkdir()
    (tmp_path / "taken.json").write_text("{}\n")
    (tmp_path / "latin1.toml").write_bytes("[plant]\n# masse \u00e9\nmass = 2.0\n".encode("latin-1"))
    if text is not None:
        (tmp_path / CONFIG).write_text(text + "\n")


def _cell(text: str) -> str:
    return "`" + text.replace("\n", " ").replace("|", "\\|") + "`"


def _refused(capsys, what, *argv, expected) -> str:
    """Run ``argv`` and check that it is refused in one line holding ``expected``; returns the line."""
    status, out, err = cli(capsys, *argv)
    assert status == 2, (what, err)
    assert err.count("\n") == 1 and err.startswith("quadtrack: "), (what, err)
    assert expected in err, (what, err)
    assert "Traceback" not in err and out == ""
    return err.strip()


def test_bad_inputs_table(tmp_path, monkeypatch, capsys, made):  # noqa: F811 - made: the fixture imported above
    """Each bad input exits 2 with one line naming the field or file, before any simulation; the tables
    of them are docs/bad-inputs.md."""
    monkeypatch.setattr(run_module, "run_batch", _no_simulation)
    monkeypatch.setattr("quadtrack.reports.bundle.draw", _no_simulation)
    rows, took = [], {}
    for i, (what, text, argv, expected) in enumerate(BAD_INPUTS):
        case = tmp_path / f"case{i}"
        case.mkdir()
        monkeypatch.chdir(case)
        _setup(case, text)
        with monkeypatch.context() as m:
            SETUPS.get(what, lambda m: None)(m)
            started = time.process_time()
            err = _refused(capsys, what, *argv, expected=expected)
            took[what] = time.process_time() - started
        if Path("victim.txt").exists():  # a planted link: the file it points to is untouched
            assert Path("victim.txt").read_text() == "precious\n", what
        shown = "(no file)" if text is None else ("(empty)" if text == "" else text)
        rows.append(f"| {i + 1} | {what} | {_cell(shown)} | {_cell('quadtrack ' + ' '.join(argv))} | {_cell(err)} |")
    foreign = []
    for i, (what, how, make, argv, expected) in enumerate(FOREIGN):
        case = tmp_path / f"foreign{i}"
        case.mkdir()
        monkeypatch.chdir(case)
        monkeypatch.setattr(output, "_written", [])
        started = time.process_time()
        err = run_case(case, made, make, argv, partial(_refused, capsys, what, expected=expected))
        took[what] = time.process_time() - started
        if (case / "elsewhere").exists():  # a planted link: nothing was written where it points
            assert sorted(p.name for p in (case / "elsewhere").iterdir()) == ["victim.txt"], what
            assert (case / "elsewhere" / "victim.txt").read_text() == "precious\n", what
        foreign.append(f"| {i + 1} | {what} | {how} | {_cell('quadtrack ' + ' '.join(argv))} | {_cell(err)} |")
    assert len(rows) >= 25 and len(rows) + len(foreign) >= 90
    slow = {what: round(t, 1) for what, t in took.items() if t > BOUND}
    assert not slow, f"refused after more than {BOUND} s: {slow}"
    from test_validation import API_CASES, refusal, warm_up  # here: it needs gymnasium, an extra

    monkeypatch.undo()  # the API cases fly runs (the bad return values of a controller of one's own)
    monkeypatch.chdir(tmp_path)
    warm_up()
    api = [
        f"| {i + 1} | {what} | `{kind.__name__}` | {_cell(refusal(what, call, kind, expected))} |"
        for i, (what, call, kind, expected) in enumerate(API_CASES)
    ]
    text = _document(rows, foreign, api)
    if os.environ.get("QUADTRACK_WRITE_DOCS") == "1":
        output.write_text(DOC, text, force=True)
    assert DOC.exists() and DOC.read_text(encoding="utf-8") == text, (
        "docs/bad-inputs.md is out of date: regenerate it with "
        "QUADTRACK_WRITE_DOCS=1 pytest tests/test_cli.py -k bad_inputs_table"
    )


def _no_simulation(*args, **kwargs):
    raise AssertionError("a refused command must not simulate")


def _document(rows, foreign, api) -> str:
    ci = settings.get_profile("ci")
    statuses = "\n".join(f"| `{n}` | {t} |" for n, t in zip(STATUS_NAMES, STATUS_TEXT))
    return f"""# Bad inputs and the messages they get

<!-- Generated by tests/test_cli.py::test_bad_inputs_table; do not edit by hand. Regenerate with
     QUADTRACK_WRITE_DOCS=1 pytest tests/test_cli.py -k bad_inputs_table
     (without the variable the test fails when this file is out of date). -->

Every row below is run by the test suite: the command exits with status 2 and prints the one line
shown on stderr, without a traceback, and no simulation starts, within 5 s of CPU time (`BOUND`; a FIFO, a nesting
100,000 levels deep or a grid of a billion points is refused before any work that grows with it).
A symbolic link found where quadtrack writes (a result, a figure folder, a study's `chunks/` or `.lock`,
a tuning state file) is refused, and the file it points to is left as it was. A message about the configuration has
the form `<field>: <problem> (got <value>; allowed <range>)`, the field as a dotted path
(`controller.outer.surface.a`, `initial.position[0]`); an unknown key gets the closest valid name.
Numbers must be finite numbers: strings, booleans and TOML's `nan` and `inf` are refused.

An internal error (a bug) exits with status 1 and a line asking for a report; `QUADTRACK_DEBUG=1`
prints its traceback. Ctrl-C (SIGINT), SIGTERM and SIGHUP exit with status 130 at any moment, the start-up
included, say which results were completed and leave no partial file: every result is written to a
temporary name and renamed into place, and an existing result is only replaced with `--force`
(checked before any simulation starts). The processes that draw figures end with the command, even
when it is killed outright (`tests/test_cli.py::test_the_drawing_workers_end_with_the_command`).

{len(rows)} bad inputs:

| # | bad input | configuration file | command | message |
|---:|---|---|---|---|
{chr(10).join(rows)}

## Files from elsewhere

A saved run (`.npz`) and a study folder (`montecarlo --out`) may come from another machine, another
version or another person, so they are read as untrusted input. A saved run is validated whole before
anything is drawn: its metadata (`quadtrack.results.saved.Metadata`, a pydantic model), the shape, dtype and
length of every column, and its scenario and controller names, which become folder and file names and
must be plain file names. A study is resumed only from chunks that prove they belong: each carries the
study's identity (a digest of `study.json`), its run range and a digest of its rows, and must hold one
row per run and controller; a chunk that does not is refused by name before any simulation (remove it
to compute its runs again). One process at a time writes a study: it holds a lock (`fcntl.flock` on
`.lock` in the folder), and a second one, with `--resume`, `--force` or neither, is refused.
`tests/test_untrusted.py` also damages saved runs and study folders at random (truncated, bytes
flipped, chunks swapped, files replaced by folders or removed) and finds either such a refusal or the
correct result.

{len(foreign)} files from elsewhere, each refused with status 2 in one line:

| # | file from elsewhere | how it was made | command | message |
|---:|---|---|---|---|
{chr(10).join(foreign)}

## The Python API

The objects and functions of `import quadtrack` and `quadtrack.envs` check what they are handed in one
layer (`quadtrack/core/validation.py`): numbers real (not complex, strings or booleans) and finite, arrays of
the shape the layout gives, whole numbers where a count or a seed is meant. A wrong type raises a
`TypeError`, a wrong shape or value a `ValueError`, each in one line that names the argument and what it
takes, within 5 s of CPU time; an environment stepped before its reset, or a `Plant` stepped after its
state left the monitor's sanity limits (its `status`), raises a `RuntimeError`. A refused call changes no
state: the next good step of a `Controller` gives the thrusts it would have given without the refused one
(`tests/test_validation.py::test_a_refused_step_changes_nothing_and_the_next_good_one_is_the_same`). A
controller of one's own flown by `simulate` is held to its contract after every step: 4 real thrusts
(NaN or infinity end the run as `non_finite_state`, an outcome), `diagnostics` of {N_DIAG} real numbers
(NaN: not reported) and a `status` among the codes below. The compiled kernel checks none of this
itself; `Controller.step`'s scan for NaN and infinity runs inside its compiled entry point, before the
controller's step touches any state. The property tests of `tests/test_validation.py` hand every door
arrays of any dtype and shape with NaN, infinity and huge values, and find a clean refusal or a finite
result.

{len(api)} bad arguments, each held by `tests/test_validation.py::test_a_bad_argument_is_refused_in_one_line_naming_it`:

| # | bad argument | exception | message |
|---:|---|---|---|
{chr(10).join(api)}

## Runs that go wrong

A run that cannot go on is not an error of the command: it ends with a named status and the time it
was raised (`status`, `status_time` in the JSON, "status at t s" in the table), and its metrics cover
the valid part only (`valid_until`). No NaN or infinity reaches a table, a JSON file or a plot (such
figures are `null` / "-"). The steps at which the thrust extraction was limited (u_z raised to
`controller.uz_min`, or a command tilted beyond `controller.tilt_max` brought back to it with its
direction kept) are counted (`thrust_extraction_limited_steps`, first at
`thrust_extraction_limited_from`) without ending the run. Each status is provoked by a test
(`tests/test_cli.py::test_a_faulty_run_reports_its_cause_and_time`).

| status | meaning |
|---|---|
{statuses}

## Property tests and their budget

`tests/test_properties.py` draws random admissible configurations (they must run without an
exception and give finite or null figures), random inadmissible ones (refused, naming the field) and
random bytes and random TOML as a configuration file (refused in one line with status 2, or run).
The budget is the hypothesis profile `ci` of `tests/conftest.py`: max_examples = {ci.max_examples} per
test, deadline = {ci.deadline}, derandomize = {ci.derandomize} (the same examples on every run, so CI is
reproducible). Runs drawn by the property tests last 0.2 to 1 s.
"""


# --- exit statuses -----------------------------------------------------------------------------


def test_an_internal_error_exits_1_and_says_how_to_report_it(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")

    def broken(*args, **kwargs):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(run_module, "run_batch", broken)
    status, _, err = cli(capsys, "simulate", CONFIG)
    assert status == 1 and err.count("\n") == 1
    assert err.startswith("quadtrack: internal error: ZeroDivisionError: float division by zero; please report it")
    monkeypatch.setenv("QUADTRACK_DEBUG", "1")
    status, _, err = cli(capsys, "simulate", CONFIG)
    assert status == 1 and err.startswith("Traceback") and "in broken" in err


# (command line, the existing result it would overwrite) of each command with an output option
REFUSED_OUTPUTS = {
    "reproduce": [
        (["reproduce", "--json", "taken.json"], "taken.json"),
        (["reproduce", "--out", "taken.d"], "taken.d/results.json"),
    ],
    "simulate": [
        (["simulate", CONFIG, "--json", "taken.json"], "taken.json"),
        (["simulate", CONFIG, "--out", "taken.d"], "taken.d/results.json"),
    ],
    "tune": [(["tune", "ppstsmc", "--json", "taken.json", "--evaluations", "2", "--population", "2"], "taken.json")],
    "montecarlo": [(["montecarlo", CONFIG, "--runs", "2", "--seed", "0", "--out", "taken.d"], "taken.d/summary.json")],
    "plot": [],  # draws saved runs, simulates nothing
    "envelope": [(["envelope", CONFIG, "--out", "taken.d", "--points", "2"], "taken.d/envelope.json")],
}


def _subcommands():
    sub = next(a for a in parser()._actions if a.dest == "command")
    return sub.choices


def test_every_command_refuses_an_existing_result_before_simulating(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    _setup(tmp_path, "")
    (tmp_path / "taken.d").mkdir()
    for name in ("results.json", "summary.json", "envelope.json"):
        (tmp_path / "taken.d" / name).write_text("{}\n")
    monkeypatch.setattr(run_module, "run_batch", _no_simulation)
    for name, p in _subcommands().items():
        if not any("--force" in a.option_strings for a in p._actions):
            continue
        assert name in REFUSED_OUTPUTS, f"add the command {name!r} to REFUSED_OUTPUTS of {__file__}"
        for argv, target in REFUSED_OUTPUTS[name]:
            status, _, err = cli(capsys, *argv)
            assert status == 2 and err == f"quadtrack: {target} exists; pass --force to overwrite it\n", (argv, err)
    assert (tmp_path / "taken.json").read_text() == "{}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [CONFIG, "folder", "latin1.toml", "taken.d", "taken.json"]
    )


# the command line (without --out) of each command with --export
EXPORTING = {"reproduce": ["reproduce"], "simulate": ["simulate", CONFIG]}


def test_every_command_refuses_export_without_out(tmp_path, monkeypatch, capsys):
    """The exports are written into the --out folder: without one the command would write nothing."""
    monkeypatch.chdir(tmp_path)
    _setup(tmp_path, "")
    monkeypatch.setattr(run_module, "run_batch", _no_simulation)
    for name, p in _subcommands().items():
        if not any("--export" in a.option_strings for a in p._actions):
            continue
        assert name in EXPORTING, f"add the command {name!r} to EXPORTING of {__file__}"
        status, out, err = cli(capsys, *EXPORTING[name], "--export", "csv,mat")
        assert (
            status == 2
            and out == ""
            and err
            == (
                "quadtrack: --export csv,mat needs --out DIR: the exports are written beside the saved runs, "
                "in DIR/runs/\n"
            )
        ), (name, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([CONFIG, "folder", "latin1.toml", "taken.json"])


def test_simulate_json_has_the_version_and_definitions_as_reproduce_json(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")
    assert cli(capsys, "simulate", CONFIG, "--json", "run.json", "--quiet")[0] == 0
    data = _strict_json("run.json")
    assert data["version"] == __version__ and data["definitions"] == DEFINITIONS
    assert data["metrics"]["status"] == "ok" and data["settings"]["simulation"]["duration"] == 0.1


def test_json_dash_writes_the_json_alone_onto_standard_output(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")
    status, out, err = cli(capsys, "simulate", CONFIG, "--json", "-")
    assert status == 0 and err == ""
    data = json.loads(out)  # nothing but the JSON: no table, no bar
    assert data["metrics"]["status"] == "ok" and data["version"] == __version__
    assert sorted(p.name for p in tmp_path.iterdir()) == [CONFIG]  # no file called "-"


def test_simulate_points_a_study_file_to_montecarlo(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / CONFIG).write_text("[uncertainty]\nmass_scale = [0.8, 1.2]\n")
    status, out, err = cli(capsys, "simulate", CONFIG)
    assert (
        status == 2
        and out == ""
        and err
        == (
            f"quadtrack: {CONFIG}: has an [uncertainty] section, a Monte-Carlo study; run it with quadtrack "
            f"montecarlo {CONFIG} --runs N\n"
        )
    )


def test_rotor_max_alone_keeps_the_rotors_from_pushing(tmp_path, monkeypatch, capsys):
    """rotor_max = 5 N without rotor_min: the floor is 0 N (it was none: the rotors pushed at -2e5 N
    and the state left its sanity limits at 0.3 s)."""
    monkeypatch.chdir(tmp_path)
    # the paper's funnel (ppstsmc-robust): the robust one widens under saturation and keeps all four at 5 N
    (tmp_path / CONFIG).write_text(
        '[controller]\nname = "ppstsmc-robust"\n[plant]\nrotor_max = 5.0\n[simulation]\nduration = 0.5\n'
    )
    assert cli(capsys, "simulate", CONFIG, "--json", "run.json", "--quiet")[0] == 0
    m = _strict_json("run.json")["metrics"]
    assert m["status"] == "ok" and m["min_rotor_thrust"] == 0.0 and m["peak_rotor_thrust"] == 5.0


# --- numerical faults --------------------------------------------------------------------------

RAW_PI = {"transform": "raw", "law": "pi", "law_params": {"kp": 5.0, "ki": 1.0}}
HOVER = {
    "reference": {"kind": "hover", "params": {"z": 0.0}},
    "initial": {"position": [0.0, 0.0, 0.0], "attitude": [0.0, 0.0, 0.0]},
}
FAULTS = {
    # a gain so large that the command overflows to infinity at the first step
    "non_finite_state": ({"controller": {"outer": {"law_params": {"k": 1e308, "kp1": 10.0}}}}, 0.0, 0.0),
    # no funnel to stop it: a roll rate of 500 rad/s tips the vehicle past pi/2 within 4 ms
    "state_limit": (
        {"controller": {"outer": RAW_PI, "inner": RAW_PI}, "initial": {"rates": [500.0, 0.0, 0.0]}},
        0.004,
        0.003,
    ),
    # 200 m/s^2 pushing along x: more than the rotors can answer, x leaves its funnel (the paper's funnel,
    # ppstsmc-robust: the robust one re-opens instead of ending the run)
    "funnel_exit": (
        {
            "controller": {"name": "ppstsmc-robust"},
            "disturbance": {"kind": "harmonic", "offset": 200.0, "channels": ["x"]},
        },
        0.072,
        0.072,
    ),
    # beta = 1000: exp(beta sqrt|s|) would overflow at the initial error already
    "gain_overflow": ({"controller": {"outer": {"law_params": {"beta": 1000.0}}}}, 0.0, 0.0),
}


def _toml(data: dict, prefix="") -> str:
    """A small TOML writer for the nested dicts of these tests."""
    flat = {k: v for k, v in data.items() if not isinstance(v, dict)}
    lines = [f"[{prefix}]"] if prefix and flat else []
    lines += [f"{k} = {json.dumps(v)}" for k, v in flat.items()]
    for k, v in data.items():
        if isinstance(v, dict):
            lines.append(_toml(v, f"{prefix}.{k}" if prefix else k))
    return "\n".join(lines)


def _strict_json(path):
    def refuse(name):
        raise AssertionError(f"{name} in {path}")

    return json.loads(Path(path).read_text(), parse_constant=refuse)


@pytest.mark.parametrize("status", list(FAULTS))
def test_a_faulty_run_reports_its_cause_and_time(status, tmp_path, monkeypatch, capsys):
    data, t_status, t_valid = FAULTS[status]
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("COLUMNS", "200")
    (tmp_path / CONFIG).write_text(_toml({**data, "simulation": {"duration": 0.5}}) + "\n")
    code, out, err = cli(capsys, "simulate", CONFIG, "--json", "run.json")
    # no error (plain Python, NUMBA_DISABLE_JIT=1, warns of overflows); the push is beyond the rotors, as
    # the one-line feasibility warning says
    errors = [line for line in err.splitlines() if line.startswith("quadtrack: ")]
    assert code == 0 and all(line.startswith("quadtrack: warning: ") for line in errors)
    assert bool(errors) == (status == "funnel_exit")
    m = _strict_json("run.json")["metrics"]
    assert m["status"] == status and m["diverged"] and m["status_text"] == STATUS_TEXT[STATUS_NAMES.index(status)]
    assert m["status_time"] == pytest.approx(t_status) and m["valid_until"] == pytest.approx(t_valid)
    assert f"{status} at {t_status:.3f} s" in out
    # the recorded series stop at the last recorded sample and hold finite numbers only
    outcome = simulate_grid({"s": {"c": Config.model_validate({**data, "simulation": {"duration": 0.5}})}}).runs["s"][
        "c"
    ]
    t = outcome.series["t"]
    assert len(t) == round(t_status / 0.001)
    assert all(abs(v).max() < float("inf") for v in outcome.series.values() if len(v))


def test_a_limited_thrust_extraction_is_flagged_with_its_first_time(tmp_path, monkeypatch, capsys):
    """15 sin(20 t) m/s^2 along z: at its peaks no positive thrust can follow the hover, so u_z is
    raised to uz_min; the run goes on."""
    monkeypatch.chdir(tmp_path)
    data = {
        **HOVER,
        "disturbance": {"kind": "harmonic", "a": 15.0, "omega": 20.0, "channels": ["z"]},
        "simulation": {"duration": 1.0},
    }
    (tmp_path / CONFIG).write_text(_toml(data) + "\n")
    assert cli(capsys, "simulate", CONFIG, "--json", "run.json")[0] == 0
    m = _strict_json("run.json")["metrics"]
    assert m["status"] == "ok" and m["valid_until"] == 1.0
    assert 100 < m["thrust_extraction_limited_steps"] < 1000
    # the disturbance first exceeds g - uz_min/m after about 0.05 s (15 sin(20 t) = 9.75 at t = 0.035)
    assert 0.03 < m["thrust_extraction_limited_from"] < 0.1


def test_the_recorded_series_are_estimated_before_they_are_allocated():
    """An hour at dt = 3.6e-5 s with its series recorded is 1e8 samples of 57 columns, about 85 GiB with
    the copy cut per run (it died with MemoryError: Unable to allocate 42.5 GiB): refused with the
    record_every that fits, which then passes."""
    hour = Config.model_validate({"simulation": {"duration": 3600.0, "dt": 3.6e-5}}).simulation.settings()
    with pytest.raises(
        FieldError,
        match=r"simulation\.record_every: recording 100,000,001 samples .* needs about "
        r"84\.9 GiB .* allowed record_every >= 6, or no --out",
    ):
        study_module.check_record_memory(hour, 1, available=16 * 2**30)
    study_module.check_record_memory(replace(hour, record_every=6), 1, available=16 * 2**30)


# --- interrupts --------------------------------------------------------------------------------


def _leftovers(folder) -> list:
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*") if ".part" in p.name)


def test_an_interrupt_while_writing_leaves_no_partial_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")
    real = Path.write_text

    def half_then_interrupt(self, text, *args, **kwargs):
        real(self, text[: len(text) // 2], *args, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(Path, "write_text", half_then_interrupt)
    status, _, err = cli(capsys, "simulate", CONFIG, "--json", "run.json")
    assert status == 130
    assert err == "quadtrack: interrupted; no result was written; no partial file was left\n"
    assert not (tmp_path / "run.json").exists() and _leftovers(tmp_path) == []


def test_an_interrupt_says_what_was_kept(tmp_path, monkeypatch, capsys):
    from quadtrack.reports import bundle

    monkeypatch.chdir(tmp_path)
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(bundle, "write", interrupted)
    status, _, err = cli(capsys, "simulate", CONFIG, "--json", "run.json", "--out", "results")
    assert status == 130
    assert err == "quadtrack: interrupted; kept run.json; no partial file was left\n"
    assert _strict_json("run.json")["metrics"]["status"] == "ok"
    assert not (tmp_path / "results").exists() and _leftovers(tmp_path) == []


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_sigint_to_a_running_simulation(tmp_path, signum):
    """A real Ctrl-C (or SIGTERM, handled alike): the signal to a subprocess simulating an hour of flight
    (about 2 s of computing), sent once its start-up is over (a signal inside numba's compiler would be
    swallowed there)."""
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 3600.0\n")
    script = (
        "import sys; from quadtrack.cli import main; print('ready', file=sys.stderr, flush=True); "
        "sys.exit(main(sys.argv[1:]))"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", script, "simulate", CONFIG, "--json", "run.json"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_sigint_default,
    )
    assert proc.stderr.readline() == "ready\n"
    time.sleep(1.0)
    proc.send_signal(signum)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert err == "quadtrack: interrupted; no result was written; no partial file was left\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [CONFIG]


def _sigint_default() -> None:
    """In a child before it runs Python: SIGINT to its default, as a shell's foreground job has it, even
    when the suite itself runs with SIGINT ignored (``nohup``, a background job ``&``), which the child
    would inherit and, like any well-behaved command, keep."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _quadtrack(tmp_path, *argv) -> subprocess.Popen:
    """``python -m quadtrack ARGV`` in ``tmp_path``, as a user starts it (SIGINT not ignored)."""
    return subprocess.Popen(
        [sys.executable, "-m", "quadtrack", *argv],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_sigint_default,
    )


def _handling_signals(pid: int) -> bool:
    """Whether ``pid`` has its SIGTERM handler in place (Linux /proc: the caught-signals mask)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    return False


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("delay", [0.0, 0.2])
def test_a_signal_during_start_up_exits_130_in_one_line(tmp_path, signum, delay):
    """Ctrl-C or SIGTERM while the command still imports numba, numpy and matplotlib (about 1 s), from
    the moment its handlers are in place (waited for, so a loaded machine's slow start cannot make the
    signal come earlier): one line and status 130, not a traceback and not an ImportError from a
    half-loaded extension (an hour of flight, so that a fast start-up still finds the command running)."""
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 3600.0\n")
    proc = _quadtrack(tmp_path, "simulate", CONFIG, "--json", "run.json")
    deadline = time.monotonic() + 60
    while not _handling_signals(proc.pid):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.002)
    time.sleep(delay)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err == "quadtrack: interrupted; no result was written; no partial file was left\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [CONFIG]


@pytest.fixture
def sigint_handled():
    """SIGINT raising KeyboardInterrupt in this process (Python's default) for one test, also when the
    suite was started with SIGINT ignored; the disposition it found is restored after."""
    found = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, found)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_subcommands_import_is_held_until_the_imports_end(signum, sigint_handled):
    """A signal inside ``cli._held`` (main's imports of the subcommands) does not interrupt what runs
    there, so no extension module is left half-loaded; it is raised as KeyboardInterrupt once they end."""
    from quadtrack import cli

    finished = []
    with pytest.raises(KeyboardInterrupt), cli._signals(), cli._held():
        os.kill(os.getpid(), signum)
        time.sleep(0.05)  # the handler runs here, between bytecodes
        finished.append(True)
    assert finished == [True]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def _children(pid: int) -> list:
    """The processes whose parent is ``pid`` (Linux /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _running(pid: int) -> bool:
    """Whether ``pid`` still runs (a zombie, dead but not yet reaped by its new parent, does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _drawing(tmp_path, proc) -> list:
    """Wait until ``proc`` draws its figures into its staging folder; returns its worker processes."""
    deadline = time.monotonic() + 120
    while not any(tmp_path.glob(".res.*.part/figures/*/*")):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    return _children(proc.pid)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table in /proc")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGKILL])
def test_the_drawing_workers_end_with_the_command(tmp_path, signum):
    """SIGTERM while the figures are drawn: the command stops its workers, removes its staging folder
    and exits 130 in one line. SIGKILL, which it cannot handle: its workers die with it (they were
    left running for more than 10 minutes, holding the caller's pipes)."""
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")
    proc = _quadtrack(tmp_path, "simulate", CONFIG, "--out", "res")
    workers = _drawing(tmp_path, proc)
    assert len(workers) >= 2
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    deadline = time.monotonic() + 10
    while any(map(_running, workers)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(map(_running, workers))
    if signum == signal.SIGTERM:
        assert proc.returncode == 130
        assert err == "quadtrack: interrupted; no result was written; no partial file was left\n"
        assert sorted(p.name for p in tmp_path.iterdir()) == [CONFIG]


def test_the_reproduce_tables_break_no_number_at_80_columns(monkeypatch, capsys):
    """At 80 columns (COLUMNS=80, which rich reads) the tables split into parts and wrap headers
    between words, but print every figure whole: the same decimal numbers as at 200 columns, and no
    line wider than 80."""
    printed = {}
    for width in (80, 200):
        monkeypatch.setenv("COLUMNS", str(width))
        status, out, _ = cli(capsys, "reproduce")
        assert status == 0
        printed[width] = out
    assert max(map(len, printed[80].splitlines())) <= 80 < max(map(len, printed[200].splitlines()))
    numbers = {w: sorted(re.findall(r"-?\d+\.\d+", text)) for w, text in printed.items()}
    assert len(numbers[200]) > 300 and numbers[80] == numbers[200]
    assert "(0.0036)" not in printed[80] and "paper's figure" in printed[80]  # the paper's figures: a row of their own


def test_a_cold_kernel_cache_is_announced_on_stderr(tmp_path, monkeypatch, capsys):
    """A first run compiles its controller's kernel (about a minute): one line on stderr says so, also with
    --json - (standard output stays the JSON alone); --quiet and a warm cache print nothing."""
    from quadtrack.simulation import kernel

    monkeypatch.chdir(tmp_path)
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")
    assert cli(capsys, "simulate", CONFIG)[2] == ""  # the kernel is compiled (or cached): nothing to say
    monkeypatch.setattr(kernel, "will_compile", lambda k: True)
    said = re.escape(progress.COMPILING.format("cascade")) + "\n" + progress.COMPILED.format("cascade", 0.0)
    said = said.replace(" 0 s", r" \d+ s") + "\n"
    for argv, speaks in (([], True), (["--json", "-"], True), (["--quiet"], False)):
        status, out, err = cli(capsys, "simulate", CONFIG, *argv)
        assert status == 0 and bool(re.fullmatch(said, err)) == speaks and (err == "") != speaks, argv
        if "-" in argv:
            assert json.loads(out)["metrics"]["status"] == "ok"
    assert kernel.announce is None  # the command line's announcer ends with its command


def test_a_kernel_is_cached_when_the_index_of_numbas_cache_lists_it(tmp_path, monkeypatch):
    from quadtrack.control.modules import CASCADE
    from quadtrack.simulation.kernel import KERNELS, cached, will_compile

    simulate_grid({"s": {"c": Config.model_validate({"simulation": {"duration": 0.01}})}}, record=False)
    runs = KERNELS[CASCADE]
    assert cached(runs) and not will_compile(runs)
    if not hasattr(runs, "_cache"):  # NUMBA_DISABLE_JIT=1: nothing to compile, nothing to say
        return
    monkeypatch.setattr(runs._cache._cache_file, "_index_path", str(tmp_path / "none.nbi"))
    assert not cached(runs) and not will_compile(runs)  # compiled in this process: its next call does not compile


def test_json_dash_pipes_into_a_json_reader(tmp_path):
    """quadtrack simulate C.toml --json - | python -c 'json.load(sys.stdin)': through a real pipe."""
    (tmp_path / CONFIG).write_text("[simulation]\nduration = 0.1\n")
    reader = f'{sys.executable} -c \'import json, sys; print(json.load(sys.stdin)["metrics"]["status"])\''
    done = subprocess.run(
        f"{sys.executable} -m quadtrack simulate {CONFIG} --json - | {reader}",
        shell=True,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")},
    )
    assert done.returncode == 0 and done.stdout == "ok\n", done.stderr
