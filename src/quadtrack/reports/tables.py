"""Terminal and Markdown tables of a study, the seed's figure beside each of ours."""

from rich.console import Console
from rich.table import Table

from ..metrics import DEFINITIONS, TABLE_CHANNELS, worst_channel
from ..scenarios import SEED_TABLES
from .labels import label

SEED_METHODS = ("eerl", "ifpprl", "ppstsmc")
"""The seed's rows, first in every table; the other controllers follow in the study's order."""

COLUMNS = ("x", "y", "z", "psi", "min", "max")
HEADERS = ("avg |e_x| m", "avg |e_y| m", "avg |e_z| m", "avg |e_psi| rad", "min rise s", "max rise s")


def _fmt(v, digits=4):
    return "-" if v is None else f"{v:.{digits}f}"


def _seed_columns(m: dict) -> list:
    """One run's figures in the seed's columns (COLUMNS)."""
    return [m["mean_abs_error"][c] for c in TABLE_CHANNELS] + [m["rise_time"]["min"], m["rise_time"]["max"]]


def table_rows(scenario: str, results: dict):
    """Rows (label, cells) for one scenario: ours with the seed's in brackets, then the fairness columns."""
    rows = []
    order = [c for c in SEED_METHODS if c in results] + [c for c in results if c not in SEED_METHODS]
    for name in order:
        m = results[name]
        seed = SEED_TABLES.get(scenario, {}).get(name)
        ours = _seed_columns(m)
        cells = []
        for col, v in zip(COLUMNS, ours):
            digits = 2 if col in ("min", "max") else 4
            cells.append(_fmt(v, digits) + (f" ({_fmt(seed[col], digits)})" if seed else ""))
        cells += [
            _fmt(m["peak_rotor_thrust"], 2),
            _fmt(m["min_rotor_thrust"], 2),
            _fmt(m["peak_tilt"], 3),
            _fmt(m["chattering"]["U1"], 1),
            _fmt(worst_channel(m, "funnel_worst_late"), 3),
            str(m["funnel_exits"]),
            m["status"] if not m["diverged"] else f"{m['status']} at {_fmt(m['status_time'], 3)} s",
        ]
        rows.append((label(name), cells))
    return rows


EXTRA_HEADERS = ("peak F N", "min F N", "peak tilt rad", "TV U1 N/s", "late |e|/funnel", "funnel exits", "status")


def _print_tables(title: str, scenario: str, results: dict, console: Console) -> None:
    """Two tables: the seed's columns (ours, with the seed's in brackets for a seed scenario), then
    budget, chattering and status, under ``title`` and "``title``: budget, chattering, status"."""
    rows = table_rows(scenario, results)
    n = len(HEADERS)
    seed = " (seed's figure in brackets)" if scenario in SEED_TABLES else ""
    for part, headers, cut in (
        (title + seed, HEADERS, slice(0, n)),
        (f"{title}: budget, chattering, status", EXTRA_HEADERS, slice(n, None)),
    ):
        t = Table(title=part)
        t.add_column("Method", no_wrap=True)
        for h in headers:
            t.add_column(h, justify="right", overflow="fold")  # a narrow terminal wraps a figure, never cuts it
        for name, cells in rows:
            t.add_row(name, *cells[cut])
        console.print(t)


def seed_claim(results: dict) -> dict:
    """The seed's claim on one scenario's results {controller: metrics}: for EERL and IFPRRL, the ratio
    baseline / proposed of each seed column (> 1: the proposed controller is better; None when a figure
    is missing or the proposed one is 0) and whether the proposed controller is better in every column
    (every average error and both rise times) with a run that ended normally. A column the baseline
    has no figure for while the proposed controller has one (a channel of the baseline that never
    rises) counts for the proposed controller. Empty without ppstsmc."""
    proposed = results.get("ppstsmc")
    if proposed is None:
        return {}
    ours = _seed_columns(proposed)
    out = {}
    for name in ("eerl", "ifpprl"):
        if name not in results:
            continue
        pairs = list(zip(COLUMNS, _seed_columns(results[name]), ours))
        ratios = {col: (b / p if b is not None and p else None) for col, b, p in pairs}
        better = [p is not None and (b is None or (p > 0 and b / p > 1.0)) for _, b, p in pairs]
        holds = not proposed["diverged"] and all(better)
        out[name] = {"ratios": ratios, "proposed_better_in_every_column": holds}
    return out


def _print_claims(claims: dict, console: Console) -> None:
    """Per scenario, the ratios baseline / proposed, then whether the seed's claim holds overall."""
    for scenario, claim in claims.items():
        t = Table(title=f"{scenario}: baseline / proposed (> 1: proposed better)")
        t.add_column("Baseline", no_wrap=True)
        for h in HEADERS:
            t.add_column(h, justify="right", overflow="fold")
        t.add_column("proposed better in all", justify="right", overflow="fold")
        for name, c in claim.items():
            t.add_row(
                label(name),
                *(_fmt(c["ratios"][col], 2) for col in COLUMNS),
                "yes" if c["proposed_better_in_every_column"] else "no",
            )
        console.print(t)
    if verdict := claim_verdict(claims):
        console.print(verdict)


def claim_verdict(claims: dict) -> str:
    """One sentence: whether the seed's claim holds on ``claims`` ({scenario: seed_claim(...)}), and
    against which baselines it fails; "" without claims."""
    verdicts = [c["proposed_better_in_every_column"] for claim in claims.values() for c in claim.values()]
    if not verdicts:
        return ""
    failed = [
        f"{label(n)} ({s})"
        for s, claim in claims.items()
        for n, c in claim.items()
        if not c["proposed_better_in_every_column"]
    ]
    return (
        "Seed's claim (proposed better than EERL and IFPRRL in every average error and rise time, in "
        "both scenarios): "
        + ("HOLDS" if all(verdicts) else "DOES NOT HOLD; not better in all columns against " + ", ".join(failed))
    )


def study_claims(results: dict) -> dict:
    """``seed_claim`` of each seed scenario in ``results`` ({scenario: {controller: metrics}})."""
    claims = {s: seed_claim(r) for s, r in results.items() if s in SEED_TABLES}
    return {s: c for s, c in claims.items() if c}


def print_study(study, console: Console | None = None) -> None:
    console = console or Console()
    results = study.results()
    for scenario, r in results.items():
        _print_tables(scenario, scenario, r, console)
    _print_claims(study_claims(results), console)
    console.print("Definitions: " + "; ".join(f"{k}: {v}" for k, v in DEFINITIONS.items()))


def print_run(name: str, metrics: dict, console: Console | None = None) -> None:
    console = console or Console()
    _print_tables(label(name), "", {name: metrics}, console)
    console.print(f"Status: {metrics['status_text']}")


def _md(cells) -> str:
    return "| " + " | ".join(c.replace("|", r"\|") for c in cells) + " |"  # "|e_x|" would split a cell


def markdown_claims(claims: dict) -> str:
    """Per scenario, the ratios baseline / proposed in Markdown, then the verdict."""
    lines = [
        _md(("Scenario", "Baseline") + HEADERS + ("proposed better in all",)),
        "|---|---|" + "---:|" * (len(HEADERS) + 1),
    ]
    for scenario, claim in claims.items():
        for name, c in claim.items():
            lines.append(
                _md(
                    (
                        scenario,
                        label(name),
                        *(_fmt(c["ratios"][col], 2) for col in COLUMNS),
                        "yes" if c["proposed_better_in_every_column"] else "no",
                    )
                )
            )
    return "\n".join(lines + ["", claim_verdict(claims)])


def markdown_table(scenario: str, results: dict) -> str:
    """The scenario's table in Markdown, ours with the seed's figure in brackets."""
    lines = [_md(("Method",) + HEADERS + EXTRA_HEADERS), "|---|" + "---:|" * (len(HEADERS) + len(EXTRA_HEADERS))]
    for name, cells in table_rows(scenario, results):
        lines.append(_md([name, *cells]))
    return "\n".join(lines)
