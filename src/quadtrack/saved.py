"""Saved runs: one run's recorded time series with the metadata needed to read and plot it again.

The format (``docs/saved-runs.md``) is a NumPy ``.npz`` archive with one float64 array per recorded
column (names of ``layout.REC_COLUMNS``) and ``metadata``, a JSON string: format tag, controller,
scenario, the validated configuration, the funnel of every channel, the error transform of each loop,
the run's metrics, the number of recorded samples and the time of the last (``recorded_samples``,
``recorded_until``: a run that stopped inside a step ends one step before its metrics' ``valid_until``)
and the package version. ``np.load`` reads it without pickling. CSV (one header line of column names,
every value with 17 significant digits so it reads back exactly) and MATLAB ``.mat`` (one variable per
column, ``columns`` and ``metadata``) are exports of the same data.
"""

import json
import zipfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import scipy.io

from . import __version__
from .layout import CHANNELS, REC_COLUMNS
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


def from_outcome(scenario: str, controller: str, outcome) -> RecordedRun:
    """The RecordedRun of a study's Outcome (which must have been recorded)."""
    if outcome.series is None:
        raise ValueError(f"{scenario}/{controller} was run without recording its time series")
    design = outcome.config.controller.design()
    funnels = design.outer.funnels + design.inner.funnels
    metadata = {
        "format": FORMAT,
        "version": __version__,
        "controller": controller,
        "scenario": scenario,
        "columns": list(REC_COLUMNS),
        "config": outcome.config.model_dump(mode="json"),
        "funnel": {c: asdict(f) for c, f in zip(CHANNELS, funnels)},
        "transform": {"outer": design.outer.transform, "inner": design.inner.transform},
        "design": json.loads(json.dumps(asdict(design))),  # its tuples as the lists they reload as
        "metrics": outcome.metrics,
        **_recorded(outcome.series["t"]),
    }
    return RecordedRun({c: outcome.series[c] for c in REC_COLUMNS}, metadata)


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


def load(path) -> RecordedRun:
    """Read a saved run (``.npz``); the arrays are bit for bit those that were saved.

    Raises ValueError naming the file when it is not a saved run of this format."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as archive:
            metadata = json.loads(str(archive["metadata"]))
            series = {c: archive[c] for c in metadata["columns"]}
    except (FileNotFoundError, IsADirectoryError, PermissionError):
        raise  # the CLI says these in its own words
    except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile):
        raise ValueError(f"{path}: not a quadtrack saved run (the .npz that reproduce or simulate --out "
                         f"write)") from None
    found = metadata.get("format") if isinstance(metadata, dict) else None
    if found != FORMAT:
        raise ValueError(f"{path}: saved in format {found!r}; this version reads {FORMAT}")
    return RecordedRun(series, metadata)
