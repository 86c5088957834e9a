"""Terminal and Markdown tables of a study, the seed's figure beside each of ours."""

from rich.console import Console
from rich.table import Table

from ..metrics import DEFINITIONS, TABLE_CHANNELS
from ..scenarios import SEED_TABLES

DISPLAY_NAMES = {"ppstsmc": "Proposed", "eerl": "EERL", "ifpprl": "IFPRRL"}
"""Row labels of the seed's methods; other controllers show their key."""

COLUMNS = ("x", "y", "z", "psi", "min", "max")
HEADERS = ("avg |e_x| m", "avg |e_y| m", "avg |e_z| m", "avg |e_psi| rad", "min rise s", "max rise s")


def _fmt(v, digits=4):
    return "-" if v is None else f"{v:.{digits}f}"


def table_rows(scenario: str, results: dict):
    """Rows (label, cells) for one scenario: ours with the seed's in brackets, then the fairness columns."""
    rows = []
    order = [c for c in ("eerl", "ifpprl", "ppstsmc") if c in results] + sorted(
        c for c in results if c not in ("eerl", "ifpprl", "ppstsmc"))
    for name in order:
        m = results[name]
        seed = SEED_TABLES.get(scenario, {}).get(name)
        ours = [m["mean_abs_error"][c] for c in TABLE_CHANNELS] + [m["rise_time"]["min"], m["rise_time"]["max"]]
        cells = []
        for col, v in zip(COLUMNS, ours):
            digits = 2 if col in ("min", "max") else 4
            cells.append(_fmt(v, digits) + (f" ({_fmt(seed[col], digits)})" if seed else ""))
        cells += [
            _fmt(m["peak_rotor_thrust"], 2), _fmt(m["min_rotor_thrust"], 2), _fmt(m["peak_tilt"], 3),
            _fmt(m["chattering"]["U1"], 1), str(m["funnel_exits"]),
            m["status"] if not m["diverged"] else f"{m['status']} at {_fmt(m['status_time'], 3)} s",
        ]
        rows.append((DISPLAY_NAMES.get(name, name), cells))
    return rows


EXTRA_HEADERS = ("peak F N", "min F N", "peak tilt rad", "TV U1 N/s", "funnel exits", "status")


def _print_tables(title: str, scenario: str, results: dict, console: Console) -> None:
    """Two tables: the seed's columns (ours, the seed's in brackets), then budget and chattering."""
    rows = table_rows(scenario, results)
    n = len(HEADERS)
    for part, headers, cut in ((title, HEADERS, slice(0, n)),
                               (f"{title}: budget, chattering, status", EXTRA_HEADERS, slice(n, None))):
        t = Table(title=part)
        t.add_column("Method")
        for h in headers:
            t.add_column(h, justify="right")
        for label, cells in rows:
            t.add_row(label, *cells[cut])
        console.print(t)


def print_study(study, console: Console | None = None) -> None:
    console = console or Console()
    for scenario, ctrls in study.runs.items():
        _print_tables(f"{scenario}: ours (seed's figure in brackets)", scenario,
                      {c: o.metrics for c, o in ctrls.items()}, console)
    console.print("Definitions: " + "; ".join(f"{k}: {v}" for k, v in DEFINITIONS.items()))


def print_run(name: str, metrics: dict, console: Console | None = None) -> None:
    _print_tables(f"{name}: {metrics['status_text']}", "", {name: metrics}, console or Console())


def markdown_table(scenario: str, results: dict) -> str:
    """The scenario's table in Markdown, ours with the seed's figure in brackets."""
    lines = ["| Method | " + " | ".join(HEADERS + EXTRA_HEADERS) + " |",
             "|---|" + "---:|" * (len(HEADERS) + len(EXTRA_HEADERS))]
    for label, cells in table_rows(scenario, results):
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
