"""The disturbance pieces against their closed forms, the CSV time series (its interpolation, its
refusals), and a contract over every disturbance record: reachable from the configuration, finite,
bounded by its peak, documented, flown by the kernel."""

import math
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from quadtrack import config as C
from quadtrack.api import simulate
from quadtrack.core import layout as L
from quadtrack.scenario.disturbances import DISTURBANCES, channel_disturbance

DOC = Path(__file__).resolve().parents[1] / "docs" / "configuration.md"


def _rows(disturbance: dict) -> np.ndarray:
    """The six channel rows a ``[disturbance]`` table gives the kernel."""
    return C.build_spec(C.Config(disturbance=disturbance)).dist


def _values(code: int, row: np.ndarray, times) -> list:
    return [channel_disturbance(code, float(t), row) for t in times]


def _csv(tmp_path: Path, text: str, name: str = "series.csv") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_a_step_is_its_amplitude_from_t_on_until_t_off_on_each_channel():
    rows = _rows({"kind": "step", "amplitude": [0.7, -0.2, 0.0, 0.0, 0.0, 1.5], "t_on": 1.0, "t_off": 2.5})
    code = DISTURBANCES.by_name("step").code
    times = (0.0, 0.999, 1.0, 2.0, 2.499, 2.5, 4.0)
    assert _values(code, rows[0], times) == [0.0, 0.0, 0.7, 0.7, 0.7, 0.0, 0.0]
    assert _values(code, rows[1], times) == [0.0, 0.0, -0.2, -0.2, -0.2, 0.0, 0.0]
    assert _values(code, rows[5], times) == [0.0, 0.0, 1.5, 1.5, 1.5, 0.0, 0.0]
    endless = _rows({"kind": "step", "amplitude": 0.3, "t_on": 0.5, "channels": ["z"]})
    assert _values(code, endless[2], (0.4, 0.5, 100.0)) == [0.0, 0.3, 0.3]
    assert not endless[[0, 1, 3, 4, 5]].any()  # only the listed channel


def test_a_chirp_is_a_sine_whose_frequency_sweeps_linearly_from_f0_to_f1():
    # A sin(2 pi (f0 tau + (f1 - f0) tau^2 / (2 T))), tau = t - t_on, A = 0.5, f0 = 0.2, f1 = 1.4, T = 4, t_on = 1
    rows = _rows({"kind": "chirp", "amplitude": 0.5, "f0": 0.2, "f1": 1.4, "duration": 4.0, "t_on": 1.0})
    code = DISTURBANCES.by_name("chirp").code
    got = _values(code, rows[0], (0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 5.5))
    # phases 2 pi x (0.1375, 0.35, 1.0, 3.2) at tau = 0.5, 1, 2, 4
    want = [0.0, 0.0, 0.3802030, 0.4045085, 0.0, 0.4755283, 0.0]
    assert got == pytest.approx(want, abs=5e-8)
    h = 1e-6  # the instantaneous frequency: phase' / (2 pi) = f0 + (f1 - f0) tau / T
    for tau, f in ((1.0, 0.5), (3.0, 1.1)):
        phase = [math.asin(channel_disturbance(code, 1.0 + tau + s, rows[0]) / 0.5) for s in (-h, h)]
        assert abs(phase[1] - phase[0]) / (2 * h) / (2 * math.pi) == pytest.approx(f, rel=1e-5)


SERIES = "# a recorded test\nt,d_x,z\n0,0.25,1\n0.5,0.75,2\n2,-0.5,2\n3,0.125,-4\n"
"""Samples of dyadic values: linear interpolation is exact at the samples and the midpoints."""


def test_a_time_series_is_exact_at_its_samples_and_midpoints_and_held_outside(tmp_path):
    rows = _rows({"kind": "series", "file": _csv(tmp_path, SERIES), "scale": 2.0, "t_on": 1.0})
    code = DISTURBANCES.by_name("series").code
    samples, midpoints, outside = (1.0, 1.5, 3.0, 4.0), (1.25, 2.25, 3.5), (0.0, 0.5, 4.5, 60.0)
    assert _values(code, rows[0], samples) == [0.5, 1.5, -1.0, 0.25]
    assert _values(code, rows[0], midpoints) == [1.0, 0.25, -0.375]
    assert _values(code, rows[0], outside) == [0.5, 0.5, 0.25, 0.25]
    assert _values(code, rows[2], samples + midpoints) == [2.0, 4.0, 4.0, -8.0, 3.0, 4.0, -2.0]
    assert not rows[[1, 3, 4, 5]].any()  # the channels the file does not name
    t = np.random.default_rng(3).uniform(-1.0, 6.0, 500)
    xp, fp = np.array([0.0, 0.5, 2.0, 3.0]), np.array([0.25, 0.75, -0.5, 0.125])
    np.testing.assert_allclose(_values(code, rows[0], t), 2.0 * np.interp(t - 1.0, xp, fp), rtol=1e-15, atol=1e-16)


def test_a_time_series_of_the_most_samples_is_read_and_one_more_is_refused(tmp_path):
    t = [k * 0.01 for k in range(L.N_KNOT)]
    text = "t,psi\n" + "".join(f"{a!r},{math.sin(a)!r}\n" for a in t)
    rows = _rows({"kind": "series", "file": _csv(tmp_path, text)})
    code = DISTURBANCES.by_name("series").code
    assert _values(code, rows[5], t) == [math.sin(a) for a in t]
    with pytest.raises(ValidationError, match=f"257 sample rows \\(allowed 2 to {L.N_KNOT} rows below the header\\)"):
        C.Config(disturbance={"kind": "series", "file": _csv(tmp_path, text + "9,0\n", "long.csv")})


BAD_CSV = [
    ("t,x\n0,1\n1,abc\n", "line 3, column x: not a number (got 'abc'; allowed a finite number)"),
    ("t,x\n0,1\n1,nan\n", "line 3, column x: not a finite number (got nan; allowed a finite number)"),
    ("t,x\n0,1\n0,2\n", "line 3, column t: not increasing (0 after 0) (allowed t strictly increasing down the file)"),
    ("t,x\n0,1\n1\n", "line 3: 1 values for 2 columns (allowed one per column)"),
    ("t,q\n0,1\n1,2\n", "line 1: unknown column 'q' (allowed t, x, y, z, phi, theta, psi)"),
    ("t,x,d_x\n0,1,1\n1,2,2\n", "line 1: column 'x' given twice (allowed t, x, y, z, phi, theta, psi)"),
    ("# no time\nx,y\n0,1\n1,2\n", "line 2: no column 't' (allowed a column t and any of x, y, z, phi, theta, psi)"),
    ("t\n0\n1\n", "line 1: no channel column (allowed t and any of x, y, z, phi, theta, psi)"),
    ("t,x\n0,1\n", "1 sample rows (allowed 2 to 256 rows below the header)"),
    ("\n# only a comment\n", "no header row (allowed a first row naming the columns: t, x, y, z, phi, theta, psi)"),
]


@pytest.mark.parametrize(("text", "problem"), BAD_CSV, ids=[p.split(":")[0] for _, p in BAD_CSV])
def test_a_bad_csv_is_refused_in_one_line_naming_the_file_and_the_place(tmp_path, text, problem):
    path = _csv(tmp_path, text)
    with pytest.raises(ValidationError) as exc:
        C.Config(disturbance={"kind": "series", "file": path})
    assert C.explain(exc.value) == f"disturbance.file: {path}: {problem}"


def test_an_unreadable_csv_is_refused_in_one_line(tmp_path):
    missing, binary = str(tmp_path / "missing.csv"), tmp_path / "binary.csv"
    binary.write_bytes(b"t,x\n\xff\n")
    for path, problem in ((missing, "no such file"), (str(tmp_path), "is a folder, not a file")):
        with pytest.raises(ValidationError) as exc:
            C.Config(disturbance={"kind": "series", "file": path})
        assert C.explain(exc.value) == f"disturbance.file: {path}: {problem}"
    with pytest.raises(ValidationError) as exc:
        C.Config(disturbance={"kind": "series", "file": str(binary)})
    assert C.explain(exc.value) == f"disturbance.file: {binary}: not UTF-8 text (byte 0xff at offset 4)"


def test_a_relative_csv_path_is_taken_from_the_configuration_file_s_folder(tmp_path):
    (tmp_path / "runs").mkdir()
    _csv(tmp_path / "runs", SERIES, "gust.csv")
    (tmp_path / "runs" / "run.toml").write_text('[disturbance]\nkind = "series"\nfile = "gust.csv"\n')
    config = C.load(tmp_path / "runs" / "run.toml")
    assert Path(config.disturbance.file) == tmp_path / "runs" / "gust.csv"
    assert config.disturbance.array()[0, :3].tolist() == [1.0, 0.0, 4.0]  # scale, t_on, 4 samples


@pytest.mark.parametrize(
    ("disturbance", "message"),
    [
        (
            {"kind": "step", "amplitude": [1, 2, 3]},
            "disturbance.amplitude: wrong number of elements (got [1, 2, 3]; "
            "allowed one number for every listed channel, or six: x, y, z, phi, theta, psi)",
        ),
        (
            {"kind": "step", "t_on": [0, 0, 0, 0, 0, -1]},
            "disturbance.t_on[5]: out of range (got -1; allowed t_on[5] >= 0)",
        ),
        (
            {"kind": "step", "t_on": 2, "t_off": 1},
            "disturbance.t_off: must be after t_on (got 1.0; allowed t_off > t_on = 2, or 0: no end)",
        ),
        ({"kind": "chirp", "duration": 0}, "disturbance.duration: out of range (got 0; allowed duration > 0)"),
        (
            {"kind": "paper", "a": 2},
            "disturbance.a: is not used by kind = 'paper' (got 2.0; allowed only with kind = 'harmonic')",
        ),
        ({"kind": "step", "f0": 1}, "disturbance.f0: unknown key (allowed kind, channels, amplitude, t_on, t_off)"),
    ],
)
def test_a_bad_disturbance_is_refused_in_one_line(disturbance, message):
    with pytest.raises(ValidationError) as exc:
        C.Config(disturbance=disturbance)
    assert C.explain(exc.value) == message


def _inside(piece) -> dict:
    """Values inside every parameter's range, none at its default (a section that ignored one would show)."""
    out = {}
    for k, p in enumerate(piece.parameters):
        low = p.gt if p.gt is not None else p.ge if p.ge is not None else -1.0
        out[p.name] = low + 0.25 + 0.125 * k
    return out


def _section_data(piece, tmp_path) -> dict:
    data = {"kind": piece.name, **_inside(piece)}
    if piece.name == "series":
        data["file"] = _csv(tmp_path, SERIES)
    return data


@pytest.mark.parametrize("piece", DISTURBANCES.pieces, ids=lambda p: p.name)
def test_every_disturbance_record_is_reachable_finite_bounded_documented_and_flown(piece, tmp_path):
    kinds = [k for k, s in C.DISTURBANCE_SECTIONS.items() if s.piece is piece]
    assert piece.name in kinds  # reachable by its own name
    config = C.Config(disturbance=_section_data(piece, tmp_path), simulation={"duration": 2.0})
    spec = C.build_spec(config)
    assert spec.structure.disturbance == piece.code
    t = np.linspace(0.0, 6.0, 1201)
    on = 0
    for row in spec.dist:
        values = np.array(_values(piece.code, row, t))
        assert np.isfinite(values).all()
        assert np.max(np.abs(values)) <= piece.peak(row)
        on += bool(np.any(values != 0.0))
    assert on >= 1  # the values given reach the kernel
    doc = DOC.read_text(encoding="utf-8")
    section = doc[doc.index(f'`kind = "{piece.name}"`') :]
    section = section[: section.index("\n### ") if "\n### " in section else None]
    assert piece.doc in section and all(f"| `{name}` |" in section for name in piece.names)
    run = simulate(config)
    d = np.column_stack([run.series[f"d_{c}"] for c in L.CHANNELS])
    times = run.series["t"]
    want = np.array([[channel_disturbance(piece.code, float(s), row) for row in spec.dist] for s in times])
    assert np.isfinite(d).all() and np.max(np.abs(d - want)) <= 1e-12 * max(1.0, np.max(np.abs(want)))


def test_the_disturbance_draws_of_a_study_vary_the_harmonic_kinds_only():
    from quadtrack.montecarlo import StudyConfig

    study = {"uncertainty": {"disturbance_amplitude_scale": [0.5, 1.5]}}
    assert StudyConfig.model_validate({**study, "disturbance": {"kind": "paper"}}).disturbance.kind == "paper"
    with pytest.raises(ValidationError) as exc:
        StudyConfig.model_validate({**study, "disturbance": {"kind": "step", "amplitude": 1.0}})
    assert C.explain(exc.value) == (
        "uncertainty.disturbance_amplitude_scale: varies the harmonic disturbance, not kind = 'step' "
        "(got (0.5, 1.5); allowed only with [disturbance] kind = 'paper' or 'harmonic')"
    )
