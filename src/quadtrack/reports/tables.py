"""Terminal and Markdown tables of a study, the paper's figure beside each of ours."""

from rich.console import Console
from rich.table import Table

from ..control.presets import PAPER_TUNED_SUFFIX
from ..simulation.metrics import DEFINITIONS, TABLE_CHANNELS, worst_channel
from ..studies.paper import PAPER_TABLES
from .labels import label

PAPER_METHODS = ("eerl", "ifpprl", "ppstsmc")
"""The paper's rows, first in every table; the other controllers follow in the study's order."""

GAIN_SETS = (("", "the robust default gains"), (PAPER_TUNED_SUFFIX, "the paper-tuned gains"))
"""The gain sets the paper's claim is judged on: (suffix of the controllers' names, words)."""

COLUMNS = ("x", "y", "z", "psi", "min", "max")
HEADERS = ("avg |e_x| m", "avg |e_y| m", "avg |e_z| m", "avg |e_psi| rad", "min rise s", "max rise s")


def _fmt(v, digits=4):
    return "-" if v is None else f"{v:.{digits}f}"


def _seed_columns(m: dict) -> list:
    """One run's figures in the paper's columns (COLUMNS)."""
    return [m["mean_abs_error"][c] for c in TABLE_CHANNELS] + [m["rise_time"]["min"], m["rise_time"]["max"]]


def _paper_cells(values) -> list:
    """Figures in the paper's columns (COLUMNS): errors with 4 decimals, rise times with 2."""
    return [_fmt(v, 2 if col in ("min", "max") else 4) for col, v in zip(COLUMNS, values)]


def _order(results: dict) -> list:
    return [c for c in PAPER_METHODS if c in results] + [c for c in results if c not in PAPER_METHODS]


def _extra_cells(m: dict) -> list:
    """One run's figures in the fairness columns (EXTRA_HEADERS)."""
    return [
        _fmt(m["peak_rotor_thrust"], 2),
        _fmt(m["min_rotor_thrust"], 2),
        _fmt(m["peak_tilt"], 3),
        _fmt(m["chattering"]["U1"], 1),
        _fmt(worst_channel(m, "funnel_worst_late"), 3),
        str(m["funnel_exits"]),
        m["status"] if not m["diverged"] else f"{m['status']} at {_fmt(m['status_time'], 3)} s",
    ]


def _seed_figures(scenario: str, name: str):
    """The paper's published figures of ``name`` in ``scenario`` (COLUMNS), or None; those of its base
    for a paper-tuned variant."""
    seed = PAPER_TABLES.get(scenario, {}).get(name.removesuffix(PAPER_TUNED_SUFFIX))
    return None if seed is None else [seed[col] for col in COLUMNS]


def table_rows(scenario: str, results: dict):
    """Rows (label, cells) for one scenario: ours with the paper's in brackets, then the fairness columns."""
    rows = []
    for name in _order(results):
        m = results[name]
        ours = _paper_cells(_seed_columns(m))
        seed = _seed_figures(scenario, name)
        if seed is not None:
            ours = [f"{o} ({s})" for o, s in zip(ours, _paper_cells(seed))]
        rows.append((label(name), ours + _extra_cells(m)))
    return rows


EXTRA_HEADERS = ("peak F N", "min F N", "peak tilt rad", "TV U1 N/s", "late |e|/funnel", "funnel exits", "status")


def _words(text: str) -> int:
    """Length of the longest word of ``text``: the narrowest a column can be without breaking a word."""
    return max(map(len, text.split()), default=0)


def _print_fitted(console: Console, title: str, headers, rows) -> None:
    """A table of rows (label, cells, style) under ``title``, split into as many tables of consecutive
    columns as it takes for every column to fit the console's width with no word broken (headers wrap
    between words when a table is tight), each table repeating the label column."""
    first = max([len(r[0]) for r in rows] + [len(headers[0])])
    tight = [max([_words(h)] + [_words(r[1][j]) for r in rows]) for j, h in enumerate(headers[1:])]
    loose = [max([len(h)] + [len(r[1][j]) for r in rows]) for j, h in enumerate(headers[1:])]
    groups: list[list[int]] = [[]]
    for j in range(len(tight)):
        if groups[-1] and _width(first, [tight[i] for i in groups[-1] + [j]]) > console.width:
            groups.append([])
        groups[-1].append(j)
    for k, group in enumerate(groups):
        fits = _width(first, [loose[j] for j in group]) <= console.width
        t = Table(title=title + (f" ({k + 1}/{len(groups)})" if len(groups) > 1 else ""))
        t.add_column(headers[0], no_wrap=True)
        for j in group:
            t.add_column(headers[1 + j], justify="right", width=None if fits else tight[j])
        for name, cells, style in rows:
            t.add_row(name, *(cells[j] for j in group), style=style)
        console.print(t)


def _width(first: int, widths) -> int:
    """Characters of a rich table whose label column is ``first`` wide and the others ``widths``: each
    column adds a rule and a space either side."""
    return first + 4 + sum(w + 3 for w in widths)


PAPER_ROW = "  paper's figure"
"""Label of the row under a seed method that holds the paper's published figures, in the terminal."""


def _print_tables(title: str, scenario: str, results: dict, console: Console) -> None:
    """Two tables: the paper's columns (ours, with the paper's figures in a dimmed row below for a seed
    scenario), then budget, chattering and status, under ``title`` and "``title``: budget, chattering,
    status"; each split to fit the terminal (``_print_fitted``)."""
    paper_rows: list[tuple[str, list, str | None]] = []
    extra_rows: list[tuple[str, list, str | None]] = []
    for name in _order(results):
        paper_rows.append((label(name), _paper_cells(_seed_columns(results[name])), None))
        extra_rows.append((label(name), _extra_cells(results[name]), None))
        seed = _seed_figures(scenario, name)
        if seed is not None:
            paper_rows.append((PAPER_ROW, _paper_cells(seed), "dim"))
    below = " (the paper's figures in the row below ours)" if scenario in PAPER_TABLES else ""
    _print_fitted(console, title + below, ("Method",) + HEADERS, paper_rows)
    _print_fitted(console, f"{title}: budget, chattering, status", ("Method",) + EXTRA_HEADERS, extra_rows)


def paper_claim(results: dict) -> dict:
    """The paper's claim on one scenario's results {controller: metrics}, for each gain set (GAIN_SETS):
    for EERL and IFPRRL (``eerl``, ``eerl-papertuned``, ...), the ratio baseline / proposed of the same
    gain set in each seed column (> 1: the proposed controller is better; None when a figure is missing
    or the proposed one is 0) and whether the proposed controller is better in every column (every
    average error and both rise times) with a run that ended normally. A column the baseline has no
    figure for while the proposed controller has one (a channel of the baseline that never rises)
    counts for the proposed controller; ``baseline_diverged`` says when the baseline's run stopped (a
    win that is not one on tracking). Empty without ppstsmc (or ppstsmc-papertuned)."""
    out = {}
    for suffix, _ in GAIN_SETS:
        proposed = results.get(f"ppstsmc{suffix}")
        if proposed is None:
            continue
        ours = _seed_columns(proposed)
        for name in (f"eerl{suffix}", f"ifpprl{suffix}"):
            if name not in results:
                continue
            pairs = list(zip(COLUMNS, _seed_columns(results[name]), ours))
            ratios = {col: (b / p if b is not None and p else None) for col, b, p in pairs}
            better = [p is not None and (b is None or (p > 0 and b / p > 1.0)) for _, b, p in pairs]
            holds = not proposed["diverged"] and all(better)
            out[name] = {
                "ratios": ratios,
                "proposed_better_in_every_column": holds,
                "baseline_diverged": bool(results[name]["diverged"]),
            }
    return out


def claim_rows(claims: dict) -> list:
    """(scenario, baseline's label, cells) per scenario and baseline: the ratios baseline / proposed
    of each seed column (COLUMNS), then "yes" or "no" for better in every column, with "(baseline
    diverged)" when the baseline's run stopped."""
    return [
        (
            scenario,
            label(name),
            [_fmt(c["ratios"][col], 2) for col in COLUMNS]
            + [
                ("yes" if c["proposed_better_in_every_column"] else "no")
                + (" (baseline diverged)" if c.get("baseline_diverged") else "")
            ],
        )
        for scenario, claim in claims.items()
        for name, c in claim.items()
    ]


CLAIM_HEADERS = HEADERS + ("proposed better in all",)
CLAIM_NOTE = (
    "Ratio baseline / proposed per column, both with the same gain set (> 1: the proposed controller is better)."
)


def _print_claims(claims: dict, console: Console) -> None:
    """Per scenario, the ratios baseline / proposed, then whether the paper's claim holds overall."""
    for scenario in claims:
        rows = [(name, cells, None) for s, name, cells in claim_rows(claims) if s == scenario]
        title = f"{scenario}: baseline / proposed (> 1: proposed better)"
        _print_fitted(console, title, ("Baseline",) + CLAIM_HEADERS, rows)
    if verdict := claim_verdict(claims):
        console.print(verdict)


def _verdict(claims: dict, suffix: str) -> str:
    """ "HOLDS" or "DOES NOT HOLD; ..." on the baselines of ``claims`` of one gain set; "" without any."""
    verdicts = {
        (s, n): c["proposed_better_in_every_column"]
        for s, claim in claims.items()
        for n, c in claim.items()
        if n.endswith(PAPER_TUNED_SUFFIX) == bool(suffix)
    }
    if not verdicts:
        return ""
    if all(verdicts.values()):
        return "HOLDS"
    failed = [f"{label(n)} in {s}" for (s, n), holds in verdicts.items() if not holds]
    return "DOES NOT HOLD; not better in all columns against " + ", ".join(failed)


def claim_verdict(claims: dict) -> str:
    """One sentence: whether the paper's claim holds on ``claims`` ({scenario: paper_claim(...)}) with each
    gain set flown (GAIN_SETS), and against which baselines it fails; "" without claims."""
    parts = [f"with {words}, {v}" for suffix, words in GAIN_SETS if (v := _verdict(claims, suffix))]
    if not parts:
        return ""
    return (
        "Paper's claim (proposed better than EERL and IFPRRL in every average error and rise time, in "
        "both scenarios): " + "; ".join(parts)
    )


def study_claims(results: dict) -> dict:
    """``paper_claim`` of each paper scenario in ``results`` ({scenario: {controller: metrics}})."""
    claims = {s: paper_claim(r) for s, r in results.items() if s in PAPER_TABLES}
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


def markdown_claim_table(claims: dict) -> str:
    """Per scenario and baseline, the ratios baseline / proposed as a Markdown table."""
    lines = [_md(("Scenario", "Baseline") + CLAIM_HEADERS), "|---|---|" + "---:|" * len(CLAIM_HEADERS)]
    return "\n".join(lines + [_md((scenario, name, *cells)) for scenario, name, cells in claim_rows(claims)])


def markdown_claims(claims: dict) -> str:
    """Per scenario, the ratios baseline / proposed in Markdown, then the verdict."""
    return f"{markdown_claim_table(claims)}\n\n{claim_verdict(claims)}"


def markdown_table(scenario: str, results: dict) -> str:
    """The scenario's table in Markdown, ours with the paper's figure in brackets."""
    lines = [_md(("Method",) + HEADERS + EXTRA_HEADERS), "|---|" + "---:|" * (len(HEADERS) + len(EXTRA_HEADERS))]
    for name, cells in table_rows(scenario, results):
        lines.append(_md([name, *cells]))
    return "\n".join(lines)
