"""A run as Jupyter shows it (``Run._repr_html_``): its status, its headline metrics and, when its
series were recorded, a small figure of the tracking errors as an inline PNG."""

import base64
import html
import io

import matplotlib
from matplotlib.figure import Figure

from ..metrics import TABLE_CHANNELS
from .figures import STYLE

FIGURE_POINTS = 400
"""Most samples drawn per curve: enough for a 4-inch figure, and the page stays small."""
UNITS = {"x": "m", "y": "m", "z": "m", "psi": "rad"}


def _number(v, digits: str = ".4f") -> str:
    return "-" if v is None else format(v, digits)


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
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
    return base64.b64encode(buf.getvalue()).decode("ascii")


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
