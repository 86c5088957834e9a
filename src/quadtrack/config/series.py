"""A disturbance time series read from a CSV file: a header naming the columns, ``t`` and any of the six
channels (``x`` .. ``psi``, or ``d_x`` .. ``d_psi`` as quadtrack's own recorded runs name them), then one
row of numbers per sample, t strictly increasing; blank lines and lines starting with ``#`` are skipped.
Every refusal is one line naming the field, the file, and the line and column at fault.
"""

import csv
import io
from pathlib import Path

import numpy as np

from ..core import layout as L
from .errors import _NO_VALUE, FieldError, closest

MAX_SERIES_BYTES = 1 << 20
"""Largest file read (1 MiB); N_KNOT samples of seven columns take far less."""
COLUMNS = ("t",) + L.CHANNELS
"""The columns a file may have (a channel also as ``d_<channel>``)."""
_REASONS = {
    FileNotFoundError: "no such file",
    IsADirectoryError: "is a folder, not a file",
    PermissionError: "not readable (permission denied)",
}


def _bad(field, path, problem: str, value=_NO_VALUE, allowed: str | None = None) -> FieldError:
    """A refusal of the file at ``path``, the file named first."""
    return FieldError(field, f"{path}: {problem}", value, allowed)


def read_series(path: str, field=("file",)) -> tuple[np.ndarray, dict]:
    """(t, {channel: values}) of the CSV file at ``path``; FieldError at ``field`` if it does not fit a
    channel's row: unreadable, not UTF-8, wrong columns, a cell that is not a finite number, t not strictly
    increasing, fewer than 2 or more than ``layout.N_KNOT`` samples."""
    lines = _text(path, field).splitlines()
    numbered = [(n, line) for n, line in enumerate(lines, 1) if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise _bad(field, path, "no header row", allowed=f"a first row naming the columns: {', '.join(COLUMNS)}")
    rows = list(csv.reader(io.StringIO("\n".join(line for _, line in numbered))))
    names = _header(numbered[0][0], rows[0], path, field)
    data = np.array([_numbers(n, row, names, path, field) for (n, _), row in zip(numbered[1:], rows[1:])]).reshape(
        -1, len(names)
    )
    if not 2 <= len(data) <= L.N_KNOT:
        raise _bad(field, path, f"{len(data)} sample rows", allowed=f"2 to {L.N_KNOT} rows below the header")
    t = data[:, names.index("t")]
    for k in range(1, len(t)):
        if not t[k] > t[k - 1]:
            raise _bad(
                field,
                path,
                f"line {numbered[k + 1][0]}, column t: not increasing ({t[k]:g} after {t[k - 1]:g})",
                allowed="t strictly increasing down the file",
            )
    return t, {c: data[:, i] for i, c in enumerate(names) if c != "t"}


def _text(path: str, field) -> str:
    try:
        with open(Path(path), "rb") as f:
            raw = f.read(MAX_SERIES_BYTES + 1)
    except OSError as exc:
        raise _bad(field, path, _REASONS.get(type(exc), f"cannot be read ({exc.strerror or exc})")) from None
    if len(raw) > MAX_SERIES_BYTES:
        raise _bad(field, path, "too large", allowed=f"at most {MAX_SERIES_BYTES} bytes")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise _bad(field, path, f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})") from None


def _header(line: int, cells, path: str, field) -> list:
    """The channel names of the header's cells (``d_x`` read as ``x``)."""
    names = [c.strip().removeprefix("d_") if c.strip() != "t" else "t" for c in cells]
    allowed = ", ".join(COLUMNS)
    for cell, name in zip(cells, names):
        if name not in COLUMNS:
            close = closest(cell.strip(), COLUMNS)
            hint = f"; did you mean {close!r}?" if close else ""
            raise _bad(field, path, f"line {line}: unknown column {cell.strip()!r}{hint}", allowed=allowed)
        if names.count(name) > 1:
            raise _bad(field, path, f"line {line}: column {name!r} given twice", allowed=allowed)
    if "t" not in names:
        raise _bad(field, path, f"line {line}: no column 't'", allowed=f"a column t and any of {', '.join(L.CHANNELS)}")
    if len(names) < 2:
        raise _bad(field, path, f"line {line}: no channel column", allowed=f"t and any of {', '.join(L.CHANNELS)}")
    return names


def _numbers(line: int, cells, names, path: str, field) -> list:
    """The finite numbers of one row."""
    if len(cells) != len(names):
        raise _bad(field, path, f"line {line}: {len(cells)} values for {len(names)} columns", allowed="one per column")
    values = []
    for cell, name in zip(cells, names):
        try:
            v = float(cell)
        except ValueError:
            raise _bad(
                field, path, f"line {line}, column {name}: not a number", cell.strip(), "a finite number"
            ) from None
        if not np.isfinite(v):
            raise _bad(field, path, f"line {line}, column {name}: not a finite number", v, "a finite number")
        values.append(v)
    return values
