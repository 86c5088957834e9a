"""Terminal and Markdown tables of a Monte-Carlo summary, the controllers side by side."""

from rich.console import Console
from rich.table import Table

from ..results.output import counted
from .labels import label

FIGURES = (
    ("mean_abs_error_x", "avg |e_x| m", 4),
    ("mean_abs_error_y", "avg |e_y| m", 4),
    ("mean_abs_error_z", "avg |e_z| m", 4),
    ("mean_abs_error_psi", "avg |e_psi| rad", 4),
    ("rise_time_max", "max rise s", 2),
    ("funnel_worst_late_max", "late |e|/funnel", 3),
    ("peak_rotor_thrust", "peak F N", 2),
    ("min_rotor_thrust", "min F N", 2),
    ("peak_tilt", "peak tilt rad", 3),
    ("chattering_U1", "TV U1 N/s", 1),
)
"""Summary figures shown in the tables: column, label, decimals (summary.json has every column)."""
STATISTICS = ("mean", "median", "p5", "p95")


def _fmt(v, digits):
    return "-" if v is None else f"{v:.{digits}f}"


def outcome_rows(summary: dict) -> list:
    """(controller, runs, success rate, within-budget rate, diverged, statuses) per controller."""
    rows = []
    for name, c in summary["controllers"].items():
        statuses = ", ".join(f"{k} {v}" for k, v in sorted(c["statuses"].items()))
        rows.append(
            (
                label(name),
                str(c["runs"]),
                f"{100 * c['success_rate']:.1f} %",
                f"{100 * c['within_budget_rate']:.1f} %",
                str(c["diverged"]),
                statuses,
            )
        )
    return rows


OUTCOME_HEADERS = ("Controller", "runs", "success", "in budget", "diverged", "statuses")


def figure_rows(summary: dict) -> list:
    """Per figure and controller (the controllers of a figure next to each other): the figure's label,
    the controller, then mean, median, p5, p95."""
    rows = []
    for col, figure, digits in FIGURES:
        for name, c in summary["controllers"].items():
            stats = c["metrics"].get(col, {})
            rows.append((figure, label(name), *(_fmt(stats.get(s), digits) for s in STATISTICS)))
    return rows


FIGURE_HEADERS = ("Figure", "Controller") + STATISTICS


def _title(summary: dict) -> str:
    return f"Monte-Carlo: {counted(summary['runs'], 'run')}, seed {summary['seed']}"


def print_summary(summary: dict, console: Console | None = None) -> None:
    console = console or Console()
    t = Table(title=_title(summary))
    for h in OUTCOME_HEADERS:
        t.add_column(h, justify="left" if h in ("Controller", "statuses") else "right")
    for row in outcome_rows(summary):
        t.add_row(*row)
    console.print(t)
    t = Table(title="Figures over the runs that did not diverge")
    for h in FIGURE_HEADERS:
        t.add_column(h, justify="left" if h in ("Figure", "Controller") else "right")
    for row in figure_rows(summary):
        t.add_row(*row)
    console.print(t)
    console.print(_notes(summary))


def _notes(summary: dict) -> str:
    """The definitions under the tables, as one paragraph."""
    d = summary["definitions"]
    return (
        f"Success: {d['success_rate']}; the same definition for every controller, with or without a funnel. "
        f"In budget: {d['within_budget_rate']}. "
        f"Figures: {d['statistics']} (p5, p95: 5th and 95th percentile). Late |e|/funnel: "
        f"{d['funnel_worst_late_max']}. Uncertainty: {_uncertainty_text(summary['uncertainty'])}."
    )


def markdown_summary(summary: dict) -> str:
    """The two tables in Markdown, with the definitions below them."""
    lines = [
        f"### {_title(summary)}",
        "",
        "| " + " | ".join(OUTCOME_HEADERS) + " |",
        "|---|" + "---:|" * (len(OUTCOME_HEADERS) - 2) + "---|",
    ]
    lines += ["| " + " | ".join(r) + " |" for r in outcome_rows(summary)]
    lines += ["", "| " + " | ".join(FIGURE_HEADERS) + " |", "|---|---|" + "---:|" * len(STATISTICS)]
    lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in figure_rows(summary)]
    lines += ["", _notes(summary).replace("|", "\\|"), ""]
    return "\n".join(lines)


def _ranges(spec) -> str:
    if spec and isinstance(spec[0], (list, tuple)):
        return "(" + ", ".join(_ranges(r) for r in spec) + ")"
    return f"[{spec[0]:g}, {spec[1]:g}]"


def _uncertainty_text(u: dict) -> str:
    parts = []
    for name, v in u.items():
        nominal = (1.0, 1.0) if name.endswith("_scale") or name == "weak_rotor" else (0.0, 0.0)
        if isinstance(v, dict):  # the plant's fields
            parts += [f"plant.{path} {_ranges(spec)}" for path, spec in v.items()]
        elif isinstance(v, (list, tuple)) and tuple(v) != nominal:
            parts.append(f"{name} [{v[0]:g}, {v[1]:g}]")
        elif not isinstance(v, (list, tuple)) and v:
            parts.append(f"{name} {v:g}")
    return ", ".join(parts) or "none"
