"""The study's table: one row per run and controller (the draws, the flattened metrics, the flags), as
Arrow tables (the chunks, runs.parquet and, through Arrow's CSV writer, runs.csv) and as the CSV text a
chunk's digest is taken of."""

import csv
import io

import numpy as np
import pyarrow as pa

from ..control.presets import budget_breach
from ..simulation.metrics import run_metrics, worst_channel


def flatten(d: dict, prefix: str = "") -> dict:
    """Nested metrics as one level, ``{"a": {"x": 1}}`` -> ``{"a_x": 1}``; a list of names (such as
    the channels that never rose) as one comma-separated string, a table cell."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flatten(v, f"{prefix}{k}_"))
        else:
            out[f"{prefix}{k}"] = ",".join(v) if isinstance(v, list) else v
    return out


def run_row(metrics: dict) -> dict:
    """The table columns of one run's metrics: flattened (with the success flag, ``metrics.succeeded``),
    the worst funnel use and the budget flag."""
    row = flatten({k: v for k, v in metrics.items() if k != "status_text"})
    for key in ("funnel_worst", "funnel_worst_late"):
        row[f"{key}_max"] = worst_channel(metrics, key)
    row["within_budget"] = not metrics["diverged"] and not budget_breach(metrics)
    return row


def chunk_rows(controllers, dt: float, runs: range, draws: dict, metrics: np.ndarray, status: np.ndarray) -> list:
    """Table rows of a simulated chunk (``controllers`` in batch order, control period ``dt``), ordered
    by run then controller."""
    n = len(runs)
    rows = []
    for j, i in enumerate(runs):
        for c, name in enumerate(controllers):
            b = c * n + j
            row = {"run": i, "controller": name}
            row.update({col: draws[col][j].item() for col in draws})
            row.update(run_row(run_metrics(metrics[b], int(status[b]), dt)))
            rows.append(row)
    return rows


def _arrow_type(value):
    if isinstance(value, bool):
        return pa.bool_()
    if isinstance(value, int):
        return pa.int64()
    if isinstance(value, str):
        return pa.string()
    return pa.float64()  # a float, or None for a figure that does not exist in this run


def table(rows: list) -> pa.Table:
    """The Arrow table of ``rows``, each column typed by its first row."""
    schema = pa.schema([(n, _arrow_type(v)) for n, v in rows[0].items()])
    return pa.Table.from_pylist(rows, schema=schema)


def csv_text(rows: list, header: bool) -> str:
    """CSV lines of ``rows`` (with the header line first when ``header``), the text a chunk's digest is
    taken of; floats with repr (17 significant digits, read back exactly), a missing figure as an empty
    field, flags as true/false."""

    def cell(v):
        if v is None:
            return ""
        if isinstance(v, bool):
            return "true" if v else "false"
        return repr(v) if isinstance(v, float) else str(v)

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    if header:
        writer.writerow(rows[0])
    writer.writerows([cell(v) for v in r.values()] for r in rows)
    return buf.getvalue()
