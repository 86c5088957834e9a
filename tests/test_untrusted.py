"""Saved runs and study folders as untrusted input (files from elsewhere).

``FOREIGN`` lists tampered or foreign files, each refused with exit status 2 and one line that names the
file, before any simulation or drawing (``tests/test_cli.py::test_bad_inputs_table`` runs them and
writes them into docs/bad-inputs.md, section "Files from elsewhere"). The property tests mutate a saved
run and a study folder at random (truncate, flip bytes, swap chunks, replace by folders, remove) and
find only a refusal in one line or the correct result; the other tests show that a removed chunk is
computed again and that a second writer is refused while a study is written.
"""

import fcntl
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from quadtrack import montecarlo as mc
from quadtrack.api import simulate_grid
from quadtrack.cli import main
from quadtrack.config import with_overrides
from quadtrack.core.layout import REC_COLUMNS
from quadtrack.reports import bundle
from quadtrack.results import output, saved
from quadtrack.studies.paper import scenario_config

STUDY_TOML = '[disturbance]\nkind = "paper"\n[simulation]\nduration = 0.05\n[uncertainty]\nmass_scale = [0.9, 1.1]\n'
STUDY_RUNS = 3
RESUME = [
    "montecarlo",
    "study.toml",
    "--runs",
    str(STUDY_RUNS),
    "--seed",
    "0",
    "--controllers",
    "ppstsmc,pid",
    "--out",
    "mc",
    "--quiet",
]
PLOT = ["plot", "run.npz", "--out", "figures", "--quiet"]


@dataclass(frozen=True)
class Made:
    """Pristine material the cases tamper with: a saved run (its metadata and arrays) and two finished
    studies of ``STUDY_RUNS`` runs in chunks of one run, of seeds 0 and 1."""

    run_path: Path
    metadata: dict
    arrays: dict
    study: Path
    other_seed: Path


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    root = tmp_path_factory.mktemp("made")
    config = with_overrides(scenario_config("disturbed"), simulation={"duration": 0.05})
    outcome = simulate_grid({"disturbed": {"ppstsmc": config}}).runs["disturbed"]["ppstsmc"]
    run = saved.from_run("disturbed", "ppstsmc", outcome)
    run_path = saved.save(run, root / "run", ("npz",))[0]
    (root / "study.toml").write_text(STUDY_TOML)
    for seed in (0, 1):
        assert (
            main(
                [
                    "montecarlo",
                    str(root / "study.toml"),
                    "--runs",
                    str(STUDY_RUNS),
                    "--seed",
                    str(seed),
                    "--controllers",
                    "ppstsmc,pid",
                    "--out",
                    str(root / f"mc{seed}"),
                    "--chunk-size",
                    "1",
                    "--quiet",
                ]
            )
            == 0
        )
    return Made(run_path, run.metadata, run.series, root / "mc0", root / "mc1")


# --- the cases: (what, how it was made, make(case, made) -> object to keep during the command, argv,
# text the message must hold) -----------------------------------------------------------------------


def _run_with(change):
    """A maker of run.npz: the pristine saved run with ``change(metadata, arrays)`` applied."""

    def make(case, made):
        metadata, arrays = json.loads(json.dumps(made.metadata)), dict(made.arrays)
        change(metadata, arrays)
        with open(case / "run.npz", "wb") as f:
            np.savez(f, metadata=np.array(json.dumps(metadata)), **arrays)

    return make


def _raw_run(data: bytes):
    def make(case, made):
        (case / "run.npz").write_bytes(data)

    return make


def _raw_npz_metadata(text: str):
    def make(case, made):
        with open(case / "run.npz", "wb") as f:
            np.savez(f, metadata=np.array(text), **made.arrays)

    return make


def _study_with(change):
    """A maker of the folder mc (and study.toml): the pristine study of seed 0 with ``change(mc, made)``."""

    def make(case, made):
        (case / "study.toml").write_text(STUDY_TOML)
        shutil.copytree(made.study, case / "mc")
        return change(case / "mc", made)

    return make


def _chunk(folder, c: int) -> Path:
    return folder / "chunks" / f"chunk-{c:06d}.parquet"


def _set(path: str, value):
    """A metadata change: the key at the dotted ``path`` set to ``value``."""

    def change(metadata, arrays):
        *parents, last = path.split(".")
        for p in parents:
            metadata = metadata[p]
        metadata[last] = value

    return change


def _drop(key: str):
    return lambda metadata, arrays: metadata.pop(key)


def _column(name, value):
    return lambda metadata, arrays: arrays.__setitem__(name, value(arrays[name]))


def _truncate(path_of, fraction=0.5):
    def change(folder, made):
        path = path_of(folder)
        path.write_bytes(path.read_bytes()[: int(path.stat().st_size * fraction)])

    return change


def _replace(path_of, data: bytes | None):
    """Replace a file of the study by ``data``, or by a folder when None."""

    def change(folder, made):
        path = path_of(folder)
        shutil.rmtree(path) if path.is_dir() else path.unlink()
        if data is None:
            path.mkdir()
        else:
            path.write_bytes(data)

    return change


def _swap(folder, made):
    a, b = _chunk(folder, 0), _chunk(folder, 1)
    tmp = a.with_suffix(".tmp")
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)


def _foreign_chunk(folder, made):
    shutil.copy(_chunk(made.other_seed, 1), _chunk(folder, 1))


def _without_identity(folder, made):
    path = _chunk(folder, 2)
    pq.write_table(pq.read_table(path).replace_schema_metadata(None), path)


def _edited_chunk(folder, made):
    """Chunk 0 rewritten by another tool with one figure changed and its metadata kept."""
    path = _chunk(folder, 0)
    t = pq.read_table(path)
    i = t.schema.get_field_index("peak_tilt")
    t = t.set_column(i, "peak_tilt", pa.array([0.0] * t.num_rows))
    pq.write_table(t, path)


def _flip_rows(folder, made):
    path = _chunk(folder, 0)
    column = pq.ParquetFile(path).metadata.row_group(0).column(0)
    data = bytearray(path.read_bytes())
    start = column.dictionary_page_offset if column.has_dictionary_page else column.data_page_offset
    data[start + column.total_compressed_size - 1] ^= 0xFF  # the chunk's last byte: page data, under its checksum
    path.write_bytes(bytes(data))


def _extra_chunk(folder, made):
    shutil.copy(_chunk(folder, 0), _chunk(folder, 7))


def _manifest(change):
    def edit(folder, made):
        path = folder / "study.json"
        data = json.loads(path.read_text())
        change(data)
        path.write_text(json.dumps(data))

    return edit


def _locked(folder, made):
    """Another process writing the study: its lock held through another open file (flock locks
    belong to the open file, so this process's own attempt is refused as a second process's is)."""
    f = open(folder / ".lock", "a")  # noqa: SIM115 - held until the case's command has run
    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    return f


def _fifo(case, made):
    os.mkfifo(case / "run.npz")


def _fifo_manifest(folder, made):
    _manifest_path(folder).unlink()
    os.mkfifo(_manifest_path(folder))


def _patched_members(offset: int, value: int):
    """A maker of run.npz: the pristine saved run with the 2-byte field at ``offset`` of every member's
    entry in the zip's central directory set to ``value`` (8: the flags, 10: the compression method)."""

    def make(case, made):
        with open(case / "run.npz", "wb") as f:
            np.savez(f, metadata=np.array(json.dumps(made.metadata)), **made.arrays)
        data = bytearray((case / "run.npz").read_bytes())
        at = data.find(b"PK\x01\x02")
        while at >= 0:
            data[at + offset : at + offset + 2] = value.to_bytes(2, "little")
            at = data.find(b"PK\x01\x02", at + 4)
        (case / "run.npz").write_bytes(bytes(data))

    return make


def _linked(name: str):
    """A study folder change: ``name`` replaced by a symbolic link to the folder ``elsewhere`` beside the
    study (holding victim.txt), so that following it would write outside the study."""

    def change(folder, made):
        elsewhere = folder.parent / "elsewhere"
        elsewhere.mkdir()
        (elsewhere / "victim.txt").write_text("precious\n")
        path = folder / name
        shutil.rmtree(path) if path.is_dir() else path.unlink(missing_ok=True)
        path.symlink_to(elsewhere / "victim.txt" if name == ".lock" else elsewhere)

    return change


def _manifest_path(folder):
    return folder / "study.json"


SAVED_RUNS = [
    (
        "scenario that climbs out of the folder",
        "metadata scenario = '../../escaped'",
        _run_with(_set("scenario", "../../escaped")),
        PLOT,
        "metadata scenario: '../../escaped' would choose where",
    ),
    ("saved run a FIFO", "run.npz a named pipe (a reader would wait forever)", _fifo, PLOT, "not a regular file"),
    (
        "saved run with an encrypted member",
        "the encryption flag set on every member",
        _patched_members(8, 1),
        PLOT,
        "run.npz: not a quadtrack saved run",
    ),
    (
        "saved run with an unknown compression",
        "compression method 99 on every member",
        _patched_members(10, 99),
        PLOT,
        "run.npz: not a quadtrack saved run",
    ),
    (
        "scenario an absolute path",
        "metadata scenario = '/tmp/escaped'",
        _run_with(_set("scenario", "/tmp/escaped")),
        PLOT,
        "metadata scenario: '/tmp/escaped' would choose where files go",
    ),
    (
        "controller with a folder in its name",
        "metadata controller = 'x/../../y'",
        _run_with(_set("controller", "x/../../y")),
        PLOT,
        "metadata controller: 'x/../../y' would choose where",
    ),
    (
        "hidden scenario name",
        "metadata scenario = '.hidden'",
        _run_with(_set("scenario", ".hidden")),
        PLOT,
        "metadata scenario: '.hidden' would choose where files go",
    ),
    ("empty saved run", "a 0-byte run.npz", _raw_run(b""), PLOT, "run.npz: not a quadtrack saved run"),
    ("saved run not a zip", "run.npz holds text", _raw_run(b"hello\n"), PLOT, "run.npz: not a quadtrack saved run"),
    ("funnel removed", "metadata without funnel", _run_with(_drop("funnel")), PLOT, "metadata funnel: missing"),
    ("config removed", "metadata without config", _run_with(_drop("config")), PLOT, "metadata config: missing"),
    (
        "funnel entry not a table",
        "metadata funnel.x = 3",
        _run_with(_set("funnel.x", 3)),
        PLOT,
        "metadata funnel.x: not a table",
    ),
    (
        "funnel width not finite",
        "metadata funnel.z.rho0 = NaN",
        _run_with(_set("funnel.z.rho0", float("nan"))),
        PLOT,
        "metadata funnel.z.rho0: not a finite number",
    ),
    (
        "duration a string",
        "metadata config.simulation.duration = '20'",
        _run_with(_set("config.simulation.duration", "20")),
        PLOT,
        "metadata config.simulation.duration: not a number",
    ),
    (
        "controller a number",
        "metadata controller = 3",
        _run_with(_set("controller", 3)),
        PLOT,
        "metadata controller: not a string",
    ),
    (
        "columns a string",
        "metadata columns = 't,x'",
        _run_with(_set("columns", "t,x")),
        PLOT,
        "metadata columns: not a list",
    ),
    (
        "columns not the recorded ones",
        "metadata columns without 'z'",
        _run_with(_set("columns", [c for c in REC_COLUMNS if c != "z"])),
        PLOT,
        "metadata columns: not the recorded columns",
    ),
    (
        "unknown error transform",
        "metadata transform.outer = 'log'",
        _run_with(_set("transform.outer", "log")),
        PLOT,
        "metadata transform.outer: input should be 'funnel' or 'raw' (got 'log')",
    ),
    (
        "negative sample count",
        "metadata recorded_samples = -1",
        _run_with(_set("recorded_samples", -1)),
        PLOT,
        "metadata recorded_samples: input should be greater than or equal to 0 (got -1)",
    ),
    ("metadata not JSON", "metadata = '{'", _raw_npz_metadata("{"), PLOT, "run.npz: not a quadtrack saved run"),
    (
        "columns of unequal length",
        "column x one sample short",
        _run_with(_column("x", lambda v: v[:-1])),
        PLOT,
        "column x is float64 of shape (50,), not float64 of shape (51,)",
    ),
    (
        "a column far longer than its samples",
        "column y 1000 times as long",
        _run_with(_column("y", lambda v: np.tile(v, 1000))),
        PLOT,
        "column y is float64 of shape (51000,), not float64",
    ),
    (
        "a string column",
        "column t of strings",
        _run_with(_column("t", lambda v: v.astype(str))),
        PLOT,
        "column t is <U32 of shape (51,), not float64",
    ),
    (
        "a 2-D column",
        "column z of shape (51, 1)",
        _run_with(_column("z", lambda v: v[:, None])),
        PLOT,
        "column z is float64 of shape (51, 1)",
    ),
    ("a column missing", "no column psi", _run_with(lambda m, a: a.pop("psi")), PLOT, "column psi is missing"),
]


STUDIES = [
    (
        "chunk of a study with another seed",
        "chunk 1 copied from the same study with --seed 1",
        _study_with(_foreign_chunk),
        [*RESUME, "--resume"],
        "chunk-000001.parquet: belongs to another study",
    ),
    (
        "chunks swapped",
        "chunk 0 and chunk 1 exchanged",
        _study_with(_swap),
        [*RESUME, "--resume"],
        "chunk-000000.parquet: holds the runs [1, 2] and chunk 0 holds [0, 1)",
    ),
    (
        "chunk without the study's identity",
        "chunk 2 rewritten without its metadata",
        _study_with(_without_identity),
        [*RESUME, "--resume"],
        "chunk-000002.parquet: belongs to another study",
    ),
    (
        "chunk edited by another tool",
        "chunk 0 rewritten with peak_tilt = 0",
        _study_with(_edited_chunk),
        [*RESUME, "--resume"],
        "chunk-000000.parquet: damaged (its rows do not match their digest)",
    ),
    (
        "chunk beyond the study's runs",
        "chunk 7 in a study of 3 chunks",
        _study_with(_extra_chunk),
        [*RESUME, "--resume"],
        "chunk-000007.parquet: not a chunk of this study of 3 chunks",
    ),
    (
        "chunk replaced by a folder",
        "chunk 1 a folder",
        _study_with(_replace(lambda f: _chunk(f, 1), None)),
        [*RESUME, "--resume"],
        "chunk-000001.parquet: not a file",
    ),
    (
        "chunk truncated",
        "chunk 2 cut to half its bytes",
        _study_with(_truncate(lambda f: _chunk(f, 2))),
        [*RESUME, "--resume"],
        "chunk-000002.parquet: not a readable chunk",
    ),
    (
        "chunk empty",
        "chunk 0 of 0 bytes",
        _study_with(_replace(lambda f: _chunk(f, 0), b"")),
        [*RESUME, "--resume"],
        "chunk-000000.parquet: not a readable chunk",
    ),
    (
        "chunk garbage",
        "chunk 1 holds random bytes",
        _study_with(_replace(lambda f: _chunk(f, 1), bytes(range(256)))),
        [*RESUME, "--resume"],
        "chunk-000001.parquet: not a readable chunk",
    ),
    (
        "chunk with a flipped byte",
        "one byte of chunk 0's rows inverted",
        _study_with(_flip_rows),
        [*RESUME, "--resume"],
        "chunk-000000.parquet: not a readable chunk",
    ),
    (
        "chunks folder a file",
        "mc/chunks replaced by a file",
        _study_with(_replace(lambda f: f / "chunks", b"x")),
        [*RESUME, "--resume"],
        "chunks: not a folder",
    ),
    (
        "manifest truncated",
        "study.json cut to half",
        _study_with(_truncate(_manifest_path)),
        [*RESUME, "--resume"],
        "study.json: not JSON",
    ),
    (
        "manifest empty",
        "study.json of 0 bytes",
        _study_with(_replace(_manifest_path, b"")),
        [*RESUME, "--resume"],
        "study.json: not JSON",
    ),
    (
        "manifest garbage",
        "study.json holds random bytes",
        _study_with(_replace(_manifest_path, bytes(range(256)))),
        [*RESUME, "--resume"],
        "study.json: not JSON",
    ),
    (
        "manifest a folder",
        "study.json a folder",
        _study_with(_replace(_manifest_path, None)),
        [*RESUME, "--resume"],
        "study.json: a folder",
    ),
    (
        "manifest of something else",
        "study.json = []",
        _study_with(_replace(_manifest_path, b"[]")),
        [*RESUME, "--resume"],
        "study.json: not a quadtrack-montecarlo/1 manifest",
    ),
    (
        "manifest chunk size zero",
        "study.json chunk_size = 0",
        _study_with(_manifest(lambda m: m.update(chunk_size=0))),
        [*RESUME, "--resume"],
        "study.json: its chunk_size is not a whole number >= 1",
    ),
    (
        "manifest of another study",
        "study.json with seed 9",
        _study_with(_manifest(lambda m: m.update(seed=9))),
        [*RESUME, "--resume"],
        "holds a different study (it differs in seed)",
    ),
    (
        "resuming a study another process writes",
        "mc/.lock held by another process",
        _study_with(_locked),
        [*RESUME, "--resume"],
        "another process is writing this study",
    ),
    (
        "manifest a FIFO",
        "study.json a named pipe (a reader would wait forever)",
        _study_with(_fifo_manifest),
        [*RESUME, "--resume"],
        "study.json: not a regular file",
    ),
    (
        "chunks folder a planted link",
        "mc/chunks a symbolic link to a folder outside the study",
        _study_with(_linked("chunks")),
        [*RESUME, "--resume"],
        "mc/chunks is a symbolic link",
    ),
    (
        "lock a planted link",
        "mc/.lock a symbolic link to a file outside the study",
        _study_with(_linked(".lock")),
        [*RESUME, "--force"],
        "mc/.lock is a symbolic link",
    ),
    (
        "--force over a study another process writes",
        "mc/.lock held by another process",
        _study_with(_locked),
        [*RESUME, "--force"],
        "another process is writing this study",
    ),
]

FOREIGN = SAVED_RUNS + STUDIES
"""Files from elsewhere: (what, how it was made, make(case, made), command line, text of the message)."""


def run_case(case: Path, made: Made, make, argv, cli):
    """Make the files of a case in the folder ``case`` (the working directory) and run ``argv`` there
    with ``cli``; returns what ``cli`` returns. What ``make`` returns (a held lock) is kept meanwhile."""
    kept = make(case, made)
    try:
        return cli(*argv)
    finally:
        if kept is not None:
            kept.close()


# --- a damaged chunk removed is computed again; a study is written by one process at a time -------


def _leftovers(folder) -> list:
    return sorted(str(p) for p in Path(folder).rglob("*") if ".part" in p.name)


def _same_results(a: Path, b: Path) -> None:
    for name in ("runs.csv", "summary.json", "summary.md"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert pq.read_table(a / "runs.parquet").equals(pq.read_table(b / "runs.parquet"))


def test_a_removed_chunk_is_computed_again(made, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    _study_with(_truncate(lambda f: _chunk(f, 1)))(tmp_path, made)
    assert main([*RESUME, "--resume"]) == 2
    assert "chunk-000001.parquet: not a readable chunk" in capsys.readouterr().err
    _chunk(tmp_path / "mc", 1).unlink()  # as the message says
    (tmp_path / "mc" / "chunks" / ".chunk-000001.parquet.x1y2.part").write_bytes(b"left by a killed writer")
    assert main([*RESUME, "--resume"]) == 0
    _same_results(tmp_path / "mc", made.study)
    assert _leftovers(tmp_path) == []


def test_a_second_writer_is_refused_while_a_study_is_written(made, tmp_path, monkeypatch, capsys):
    """While the first chunk is simulated, a second process (here: a second lock on another open file)
    that tries to write the same study is refused, whatever its options; the first one finishes."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "study.toml").write_text(STUDY_TOML)
    real, answers = mc.execution.simulate_chunk, []

    def meanwhile(*args):
        if not answers:
            for options in (["--resume"], ["--force"], []):
                monkeypatch.setattr(output, "_written", [])
                answers.append((main([*RESUME, *options]), capsys.readouterr().err))
        return real(*args)

    monkeypatch.setattr(mc.execution, "simulate_chunk", meanwhile)
    assert main([*RESUME, "--chunk-size", "1"]) == 0
    assert [status for status, _ in answers] == [2, 2, 2]
    assert all(err.count("\n") == 1 and "another process is writing this study" in err for _, err in answers)
    _same_results(tmp_path / "mc", made.study)


# --- property tests: random damage finds a refusal in one line, or the correct result ---------------

MUTATIONS = ("truncate", "flip", "swap", "folder", "remove")


@st.composite
def damage(draw, names):
    """One to three mutations of the files ``names``: (kind, name, a fraction of its size, a byte mask)."""
    return draw(
        st.lists(
            st.tuples(st.sampled_from(MUTATIONS), st.sampled_from(names), st.floats(0.0, 1.0), st.integers(1, 255)),
            min_size=1,
            max_size=3,
        )
    )


def _mutate(folder: Path, mutations, names) -> None:
    for kind, name, fraction, mask in mutations:
        path = folder / name
        if not path.is_file():
            continue  # already replaced by a folder or removed
        data = path.read_bytes()
        at = min(int(fraction * len(data)), max(len(data) - 1, 0))
        if kind == "truncate":
            path.write_bytes(data[:at])
        elif kind == "flip" and data:
            path.write_bytes(data[:at] + bytes([data[at] ^ mask]) + data[at + 1 :])
        elif kind == "swap":
            other = folder / names[(names.index(name) + 1) % len(names)]
            if other.is_file() and other != path:
                path.write_bytes(other.read_bytes())
                other.write_bytes(data)
        elif kind == "folder":
            path.unlink()
            path.mkdir()
        elif kind == "remove":
            path.unlink()


def _one_line_refusal(status, err) -> bool:
    return status == 2 and err.count("\n") == 1 and err.startswith("quadtrack: ") and "Traceback" not in err


STUDY_FILES = (
    "study.json",
    "chunks/chunk-000000.parquet",
    "chunks/chunk-000001.parquet",
    "chunks/chunk-000002.parquet",
    "runs.csv",
    "summary.json",
)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(mutations=damage(STUDY_FILES))
def test_a_damaged_study_is_refused_or_resumed_correctly(made, tmp_path_factory, monkeypatch, capsys, mutations):
    case = tmp_path_factory.mktemp("study")
    monkeypatch.chdir(case)
    monkeypatch.setattr(output, "_written", [])
    _study_with(lambda folder, m: _mutate(folder, mutations, list(STUDY_FILES)))(case, made)
    status = main([*RESUME, "--resume"])
    err = capsys.readouterr().err
    event(f"exit {status}")
    assert _one_line_refusal(status, err) or status == 0, (mutations, status, err)
    if status == 0:
        _same_results(case / "mc", made.study)
    assert _leftovers(case) == []


RUN_FILE = ("run.npz",)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(mutations=damage(RUN_FILE))
def test_a_damaged_saved_run_is_refused_or_read_correctly(made, tmp_path_factory, monkeypatch, capsys, mutations):
    """``plot`` on a damaged run.npz: refused in one line, or it reaches the drawing (replaced here by a
    check: the figures of a valid run are tested elsewhere) with the run exactly as saved."""
    case = tmp_path_factory.mktemp("run")
    monkeypatch.chdir(case)
    monkeypatch.setattr(output, "_written", [])
    shutil.copy(made.run_path, case / "run.npz")
    _mutate(case, mutations, list(RUN_FILE))
    drawn = []

    def check(stage, groups, files, step, workers, formats):
        (run,) = [r for group in groups.values() for r in group]
        assert run.metadata == made.metadata
        assert all(run.series[c].tobytes() == made.arrays[c].tobytes() for c in REC_COLUMNS)
        drawn.append(run)

    monkeypatch.setattr(bundle, "draw", check)
    status = main(PLOT)
    err = capsys.readouterr().err
    event(f"exit {status}")
    assert _one_line_refusal(status, err) or (status == 0 and drawn), (mutations, status, err)
    assert (status == 0 or not (case / "figures").exists()) and _leftovers(case) == []


def test_force_over_a_study_another_process_writes(tmp_path, monkeypatch, capsys):
    """The reproduction of issue 12: ``--force`` while another ``quadtrack montecarlo`` writes the study
    (it made the running one fail with a chunk's path). The second is refused, the first finishes."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "study.toml").write_text(STUDY_TOML)
    argv = ["montecarlo", "study.toml", "--runs", "1000", "--seed", "0", "--out", "mc", "--chunk-size", "5", "--quiet"]
    first = subprocess.Popen(
        [sys.executable, "-m", "quadtrack", *argv], cwd=tmp_path, stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 120
    while not any((tmp_path / "mc" / "chunks").glob("chunk-*.parquet")):
        assert first.poll() is None and time.monotonic() < deadline, first.communicate()
        time.sleep(0.05)
    assert main([*argv, "--force"]) == 2
    assert capsys.readouterr().err == (
        f"quadtrack: mc: another process is writing this study (it holds "
        f"mc/{mc.storage.LOCK}); wait for it to end, or stop it first\n"
    )
    assert first.wait(timeout=300) == 0, first.stderr.read()
    assert (tmp_path / "mc" / "runs.csv").read_text().count("\n") == 1 + 1000
