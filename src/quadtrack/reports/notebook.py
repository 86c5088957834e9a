"""What Jupyter shows: a run (``Run._repr_html_``): its status, its headline metrics and, when its series
were recorded, a small figure of the tracking errors as an inline PNG; a Monte-Carlo summary
(``montecarlo.Summary._repr_html_``): the outcomes and headline figures per controller and a small figure
of their spread."""

import base64
import html
import io

import matplotlib
from matplotlib.figure import Figure

from ..results.output import counted
from ..simulation.metrics import TABLE_CHANNELS
from .figures import STYLE, colour
from .labels import label
from .montecarlo import FIGURES, OUTCOME_HEADERS, outcome_rows

FIGURE_POINTS = 400
"""Most samples drawn per curve: enough for a 4-inch figure, and the page stays small."""
UNITS = {"x": "m", "y": "m", "z": "m", "psi": "rad"}


def _number(v, digits: str = ".4f") -> str:
    return "-" if v is None else format(v, digits)


def _png(fig: Figure) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def error_figure(series: dict) -> str:
    """The tracking errors x, y, z (m) and psi (rad) of ``series`` against t, as a base64 PNG."""
    every = max(1, len(series["t"]) // FIGURE_POINTS)
    t = series["t"][::every]
    with matplotlib.rc_context(STYLE):  # type: ignore[arg-type]
        fig = Figure(figsize=(4.8, 1.9), dpi=90, layout="constrained")
        ax = fig.add_subplot()
        for c in TABLE_CHANNELS:
            ax.plot(t, (series[c] - series[f"{c}_d"])[::every], label=f"e_{c}", linewidth=1.0)
        ax.axhline(0.0, color="0.6", linewidth=0.5)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("error (m, rad)")
        ax.legend(ncols=4, loc="upper right", frameon=False)
        return _png(fig)


def run_html(controller: str, metrics: dict, series) -> str:
    """A run's HTML: controller and status, the mean |e| per channel, rotor thrust and tilt extremes, the
    funnel exits, and the error figure when ``series`` (recorded) is given."""
    status = metrics["status"]
    if metrics["diverged"]:
        status += f" at t = {_number(metrics['status_time'], '.3f')} s: {metrics['status_text']}"
    errors = metrics["mean_abs_error"]
    rows = [(f"mean |e_{c}| ({UNITS[c]})", _number(errors[c])) for c in TABLE_CHANNELS]
    thrust = f"{_number(metrics['min_rotor_thrust'], '.2f')} .. {_number(metrics['peak_rotor_thrust'], '.2f')}"
    rows += [
        ("rotor thrust (N)", thrust),
        ("peak tilt (rad)", _number(metrics["peak_tilt"], ".3f")),
        ("funnel exits", str(metrics["funnel_exits"])),
        ("valid until (s)", _number(metrics["valid_until"], ".3f")),
    ]
    cells = "".join(
        f"<tr><td>{html.escape(k)}</td><td style='text-align:right'>{html.escape(v)}</td></tr>" for k, v in rows
    )
    figure = (
        ""
        if series is None or len(series["t"]) < 2
        else (f"<img alt='tracking errors' src='data:image/png;base64,{error_figure(series)}'>")
    )
    return (
        f"<div><b>Run</b> of <code>{html.escape(controller)}</code>: status <b>{html.escape(status)}</b>"
        f"<div style='display:flex;gap:1em;align-items:flex-start'><table>{cells}</table>{figure}</div></div>"
    )


HEADLINE = FIGURES[:5]
"""The summary figures shown in a notebook: the mean |e| per channel and the max rise time."""


def spread_figure(summary: dict) -> str:
    """Per controller, the median (dot) and 5-95 % range (bar) of the mean |e| of x, y, z (m) and psi
    (rad) over the runs that did not diverge, one panel per channel (log scale), as a base64 PNG."""
    names = list(summary["controllers"])
    with matplotlib.rc_context(STYLE):  # type: ignore[arg-type]
        fig = Figure(figsize=(7.2, 0.6 + 0.28 * len(names)), dpi=90, layout="constrained")
        axes = fig.subplots(1, len(TABLE_CHANNELS), sharey=True)
        for ax, c in zip(axes, TABLE_CHANNELS):
            for k, name in enumerate(names):
                s = summary["controllers"][name]["metrics"].get(f"mean_abs_error_{c}", {})
                if s.get("median") is None:
                    continue
                ax.plot([s["p5"], s["p95"]], [k, k], color=colour(name), linewidth=3, alpha=0.5)
                ax.plot([s["median"]], [k], "o", color=colour(name), markersize=4)
            ax.set_xscale("log")
            ax.set_title(f"mean |e_{c}| ({UNITS[c]})")
        axes[0].set_yticks(range(len(names)), [label(n) for n in names])
        axes[0].invert_yaxis()
        return _png(fig)


def _table(headers, rows) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def summary_html(summary: dict) -> str:
    """A Monte-Carlo summary's HTML: runs and seed, per controller the runs, success and in-budget
    rates, divergences and statuses, the median (5-95 %) of the headline figures, and ``spread_figure``."""
    figures = [
        (
            label(name),
            *(
                "-"
                if (s := c["metrics"].get(col, {})).get("median") is None
                else f"{s['median']:.{digits}f} ({s['p5']:.{digits}f}..{s['p95']:.{digits}f})"
                for col, _, digits in HEADLINE
            ),
        )
        for name, c in summary["controllers"].items()
    ]
    return (
        f"<div><b>Monte-Carlo study</b>: {html.escape(counted(summary['runs'], 'run'))} of "
        f"{html.escape(counted(len(summary['controllers']), 'controller'))}, seed {summary['seed']}"
        + _table(OUTCOME_HEADERS, outcome_rows(summary))
        + "<p>median (5th..95th percentile) over the runs that did not diverge</p>"
        + _table(("Controller",) + tuple(h for _, h, _ in HEADLINE), figures)
        + f"<img alt='spread of the mean errors' src='data:image/png;base64,{spread_figure(summary)}'></div>"
    )
