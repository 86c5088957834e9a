"""Saved runs: one run's recorded time series with the metadata needed to read and plot it again.

The format (``docs/saved-runs.md``) is a NumPy ``.npz`` archive with one float64 array per recorded
column (names of ``layout.REC_COLUMNS``) and ``metadata``, a JSON string: format tag, controller,
scenario, the validated configuration, the funnel of every channel, the error transform of each loop,
the run's metrics, the number of recorded samples and the time of the last (``recorded_samples``,
``recorded_until``: a run that stopped inside a step ends one step before its metrics' ``valid_until``)
and the package version; ``decimation``, every how many recorded samples were kept (with the last one;
1: the full series; absent in runs saved before it, which are full). ``np.load`` reads it without
pickling. CSV (one header line of column names, every value with 17 significant digits so it reads back
exactly) and MATLAB ``.mat`` (one variable per column, ``columns`` and ``metadata``) are exports of the
same data.

A saved run is untrusted input: ``load`` validates all of it (``Metadata``, then the shape, dtype and
length of every column) before anything reads it, and its scenario and controller names, which
become folder and file names, must be plain file names.
"""

import json
import zipfile
import zlib
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import scipy.io
from numpy.lib import format as npy
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from .._version import __version__
from ..core.layout import CHANNELS, REC_COLUMNS
from ..core.validation import plain_name
from .output import atomic_path

FORMAT = "quadtrack-run/1"
"""Format tag stored in every saved run; the number changes when the layout does."""
EXPORTS = ("npz", "csv", "mat")
"""File kinds a run is saved as; ``load`` reads the first."""


@dataclass(frozen=True)
class RecordedRun:
    """A run's time series (column name -> array) and its metadata (see the module docstring)."""

    series: dict
    metadata: dict

    @property
    def controller(self) -> str:
        return self.metadata["controller"]

    @property
    def scenario(self) -> str:
        return self.metadata["scenario"]

    def funnel(self, channel: str) -> dict:
        """rho0, rhoinf, kappa, delta_plus, delta_minus of ``channel``'s funnel."""
        return self.metadata["funnel"][channel]

    def transform(self, channel: str) -> str:
        """The error transform ("funnel" or "raw") of ``channel``'s loop."""
        return self.metadata["transform"]["outer" if CHANNELS.index(channel) < 3 else "inner"]

    def to_json(self) -> str:
        return json.dumps(self.metadata, allow_nan=False, sort_keys=True)


SAVED_POINTS = 2000
"""Samples a run keeps when decimated (``decimation``): a 20 s run at 1 kHz is kept at 100 Hz, which
is what a figure can show (its width is about 1500 pixels at 150 dpi)."""


def decimation(samples: int, points: int | None = SAVED_POINTS) -> int:
    """Every how many recorded samples a run of ``samples`` keeps to keep about ``points`` (None: all)."""
    return 1 if points is None else max(1, -(-(samples - 1) // points))


def from_run(scenario: str, controller: str, run, points: int | None = None) -> RecordedRun:
    """The RecordedRun of a ``quadtrack.Run`` (which must have been recorded), decimated to about
    ``points`` samples (every ``decimation``-th and the last one; None: the full series). The metrics
    are the full run's whatever is kept: the kernel measured every step."""
    if run.series is None:
        raise ValueError(f"{scenario}/{controller} was run without recording its time series")
    n = len(run.series["t"])
    every = decimation(n, points)
    kept = np.unique(np.r_[np.arange(0, n, every), n - 1]) if n and every > 1 else slice(None)
    design = run.config.controller.design()
    funnels = design.outer.funnels + design.inner.funnels
    metadata = {
        "format": FORMAT,
        "version": __version__,
        "controller": controller,
        "scenario": scenario,
        "columns": list(REC_COLUMNS),
        "config": run.config.model_dump(mode="json"),
        "funnel": {c: asdict(f) for c, f in zip(CHANNELS, funnels)},
        "transform": {"outer": design.outer.transform, "inner": design.inner.transform},
        "design": json.loads(json.dumps(asdict(design))),  # its tuples as the lists they reload as
        "metrics": run.metrics,
        "decimation": every,
        **_recorded(run.series["t"][kept]),
    }
    return RecordedRun({c: np.ascontiguousarray(run.series[c][kept]) for c in REC_COLUMNS}, metadata)


def _recorded(t) -> dict:
    """How many samples were recorded and the time of the last (None: none). The metrics' valid_until
    is the last sample the metrics fold in, which is not always recorded: when a run stops inside a
    step (a law gives up, or its inputs become non-finite), that step's sample is measured but has no
    inputs, so the series ends one control period (or, with record_every > 1, up to record_every
    periods) before valid_until."""
    return {"recorded_samples": len(t), "recorded_until": float(t[-1]) if len(t) else None}


def save(run: RecordedRun, stem, kinds=EXPORTS, force: bool = False) -> list:
    """Write ``run`` as ``stem.npz`` (and ``.csv``, ``.mat`` as listed in ``kinds``); returns the paths."""
    stem = Path(stem)
    writers = {"npz": _write_npz, "csv": _write_csv, "mat": _write_mat}
    unknown = [kind for kind in kinds if kind not in writers]
    if isinstance(kinds, str) or unknown:
        raise ValueError(f"kinds must be a sequence of {', '.join(EXPORTS)}, got {kinds!r}")
    paths = []
    for kind in kinds:
        path = stem.with_name(f"{stem.name}.{kind}")
        with atomic_path(path, force) as tmp, open(tmp, "wb") as f:
            writers[kind](run, f)
        paths.append(path)
    return paths


def _columns(run):
    return run.metadata["columns"]


def _write_npz(run, f):
    np.savez_compressed(f, metadata=np.array(run.to_json()), **{c: run.series[c] for c in _columns(run)})


def _write_csv(run, f):
    data = np.column_stack([run.series[c] for c in _columns(run)])
    np.savetxt(f, data, fmt="%.17g", delimiter=",", header=",".join(_columns(run)), comments="")


def _write_mat(run, f):
    variables = {c: run.series[c] for c in _columns(run)}
    variables["columns"] = np.array(_columns(run), dtype=object)  # a cell array of names in MATLAB
    variables["metadata"] = run.to_json()
    scipy.io.savemat(f, variables, do_compression=True, oned_as="column")


Finite = Annotated[float, Field(allow_inf_nan=False)]


class _Table(BaseModel):
    model_config = ConfigDict(strict=True, extra="allow")


class _Funnel(_Table):
    model_config = ConfigDict(strict=True, extra="forbid")
    rho0: Finite
    rhoinf: Finite
    kappa: Finite
    delta_plus: Finite
    delta_minus: Finite


class _Simulation(_Table):
    duration: Finite = Field(gt=0)


class _Plant(_Table):
    rotor_min: Finite | None = None  # the paper's plant's instant rotors; other plants set theirs elsewhere
    rotor_max: Finite | None = None


class _Config(_Table):
    simulation: _Simulation
    plant: _Plant


class _Transforms(_Table):
    model_config = ConfigDict(strict=True, extra="forbid")
    outer: Literal["funnel", "raw"]
    inner: Literal["funnel", "raw"]


class _Metrics(_Table):
    diverged: bool
    status: str
    status_time: Finite | None = None


class Metadata(_Table):
    """What of a saved run's metadata is read again (the figures, ``plot``): checked whole by ``load``."""

    format: Literal[FORMAT]  # type: ignore[valid-type]
    version: str
    controller: str
    scenario: str
    columns: list[str]
    config: _Config
    funnel: dict[Literal[CHANNELS], _Funnel]  # type: ignore[valid-type]
    transform: _Transforms
    design: dict
    metrics: _Metrics
    decimation: int = Field(default=1, ge=1)
    recorded_samples: int = Field(ge=0)
    recorded_until: Finite | None

    @field_validator("controller", "scenario")
    @classmethod
    def _plain(cls, name: str) -> str:
        return plain_name(name)

    @field_validator("columns")
    @classmethod
    def _recorded(cls, columns: list) -> list:
        if columns != list(REC_COLUMNS):
            raise ValueError(f"not the recorded columns of {FORMAT} (layout.REC_COLUMNS)")
        return columns

    @field_validator("funnel")
    @classmethod
    def _every_channel(cls, funnel: dict) -> dict:
        if sorted(funnel) != sorted(CHANNELS):
            raise ValueError(f"needs the funnel of each of {', '.join(CHANNELS)}")
        return funnel


def load(path) -> RecordedRun:
    """Read a saved run (``.npz``), validated whole; the arrays are bit for bit those that were saved.

    Raises ValueError naming the file when it is not a saved run of this format, in one line that
    says what is wrong."""
    path = Path(path)
    if path.exists() and not path.is_file() and not path.is_dir():  # reading a FIFO would wait for a writer
        raise ValueError(f"{path}: not a regular file (a FIFO, device or socket is not a saved run)")
    try:
        with np.load(path, allow_pickle=False) as archive:
            text = archive["metadata"]
            if text.shape != () or text.dtype.kind != "U":
                raise ValueError("metadata is not a string")
            metadata = json.loads(str(text))
            found = metadata.get("format") if isinstance(metadata, dict) else None
            if found != FORMAT:
                raise _OtherFormat(found)
            checked = _validated(metadata)
            series = {c: _column(archive, c, checked.recorded_samples) for c in checked.columns}
    except (FileNotFoundError, IsADirectoryError, PermissionError):
        raise  # the CLI says these in its own words
    except _OtherFormat as exc:
        raise ValueError(f"{path}: saved in format {exc.args[0]!r}; this version reads {FORMAT}") from None
    except _Refused as exc:
        raise ValueError(f"{path}: not a valid saved run: {exc}") from None
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile, zlib.error, *ZIP_REFUSALS):
        raise ValueError(
            f"{path}: not a quadtrack saved run (the .npz that reproduce or simulate --out write)"
        ) from None
    return RecordedRun(series, metadata)


ZIP_REFUSALS = (RuntimeError, NotImplementedError)
"""What ``zipfile`` raises for an encrypted member and for a compression method it lacks."""


class _OtherFormat(Exception):
    """A saved run of another format (its tag)."""


class _Refused(Exception):
    """A saved run of this format with a part that is not as the format says."""


def _validated(metadata: dict) -> Metadata:
    try:
        return Metadata.model_validate(metadata)
    except ValidationError as exc:
        error = exc.errors()[0]
        where = ".".join(str(part) for part in error["loc"])
        problem = PROBLEMS.get(error["type"]) or _lower_first(error["msg"].removeprefix("Value error, "))
        got = error.get("input")
        shown = f" (got {got!r})" if isinstance(got, (str, int, float)) and error["type"] != "value_error" else ""
        raise _Refused(f"metadata {where}: {problem}{shown}") from None


def _lower_first(text: str) -> str:
    return text[:1].lower() + text[1:]


PROBLEMS = {
    "missing": "missing",
    "model_type": "not a table",
    "dict_type": "not a table",
    "model_attributes_type": "not a table",
    "list_type": "not a list",
    "string_type": "not a string",
    "float_type": "not a number",
    "int_type": "not a whole number",
    "bool_type": "not true or false",
    "finite_number": "not a finite number",
    "extra_forbidden": "unknown key",
}
"""pydantic's error types in the words of a saved run's metadata (its messages name internal classes)."""


def _column(archive, name: str, samples: int) -> np.ndarray:
    """Column ``name``, once the header of its ``.npy`` says it holds ``samples`` float64 values (read
    before the values are decompressed, so a column cannot make the reader allocate what it claims)."""
    if name not in archive.files:
        raise _Refused(f"column {name} is missing")
    with archive.zip.open(f"{name}.npy") as f:
        read_header = NPY_HEADERS.get(npy.read_magic(f))
        if read_header is None:
            raise _Refused(f"column {name} is not a NumPy array of a known version")
        shape, _, dtype = read_header(f)
    if dtype != np.float64 or shape != (samples,):
        raise _Refused(
            f"column {name} is {dtype} of shape {shape}, not float64 of shape ({samples},) (recorded_samples)"
        )
    return archive[name]


NPY_HEADERS = {(1, 0): npy.read_array_header_1_0, (2, 0): npy.read_array_header_2_0}
"""Header readers of the .npy versions numpy writes."""
