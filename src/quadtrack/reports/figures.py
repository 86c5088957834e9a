"""Figures of recorded runs, in one style, rendered by Agg (PNG) and, on request, the SVG backend.

Every figure function takes the runs of one scenario (``saved.RecordedRun``; one run, or several
controllers to compare), draws each run in its controller's line style (``style``: the same colour
and dash in every figure), and returns a ``matplotlib.figure.Figure``. A series that is the same in
every run (the reference, the true disturbance, a shared funnel) is drawn once, in black or grey; one
that differs (e.g. each controller's filtered attitude command) is dotted in each run's colour.
Legend entries name the controllers (``labels.label``) and, for a run that stopped early, its status and
time; a cross marks such a run's last recorded sample. A run with no recorded sample (one that stopped
at its first step) is named in the legend and draws nothing.

The funnel figure has three views per channel: the whole run, the late part zoomed to the funnel
(whose final width rhoinf is small against the initial error), and |e| against its bound on a log
scale, where the enclosure can be read at every scale. No pyplot: figures are plain ``Figure``
objects, so importing this module changes no global backend.
"""

import io
import math
import zlib
from contextlib import contextmanager
from functools import partial, wraps
from pathlib import Path

import matplotlib
import numpy as np
import PIL.Image
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import NullLocator

from ..control.controllers import CONTROLLERS, PAPER_TUNED, PROPOSED, REALISTIC, split_name
from ..control.presets import ABLATIONS
from ..core.layout import CHANNELS, FUNNEL_CLOSED
from ..results.output import atomic_path
from .labels import label

STYLE = {
    "font.family": "DejaVu Sans",
    "mathtext.fontset": "dejavusans",
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "legend.fontsize": 8.5,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "figure.titlesize": 11,
    "lines.linewidth": 1.2,
    "axes.grid": True,
    "grid.linewidth": 0.5,
    "grid.alpha": 0.35,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-3, 4),
    "axes.formatter.use_mathtext": True,  # a scale factor reads "x10^-3", not "1e-3"
    "savefig.dpi": 150,
    "svg.fonttype": "none",  # text stays text: smaller files, searchable labels
    "svg.hashsalt": "quadtrack",  # deterministic element ids, so the same data gives the same SVG
}
"""rcParams of every figure."""

COLOURS = {name: r.colour for name, r in CONTROLLERS.items()}
"""Colour of each base controller, its record's (Okabe-Ito, readable with colour-blindness)."""
VARIANT_COLOURS = {i: a.colour for i, a in ABLATIONS.items() if a.colour is not None}
"""Colour of an ablation ``<base>-<ingredient>`` by its ingredient (presets.ABLATIONS); ``<base>-observer``
is the base's colour dashed, ``<base>-papertuned`` (the paper-tuned gains) the base's colour dotted,
``<base>-realistic`` (the gains tuned on the realistic vehicle) the base's colour dash-dotted."""
_SPARE = ("#44AA99", "#AA4499", "#8C564B", "#CC6677", "#117733", "#6699CC", "#661100")
"""Colours for any other name, chosen by a stable hash of it (Tol's palettes, less those in use)."""
DASHED = (0, (5, 2))
DOTTED = (0, (1, 1.5))
DASH_DOTTED = (0, (5, 1.5, 1, 1.5))
TARGET = {"color": "black", "linestyle": (0, (4, 2)), "linewidth": 1.0, "zorder": 3}
"""Style of a series shared by every run: reference, command, true disturbance."""
BOUND = "#7A7A7A"
VARIES = "#4D4D4D"
"""Legend colour of a target series drawn dotted in each run's colour (the filtered attitude command)."""
STOPPED = "last sample of a run that stopped early"
"""Legend entry of the cross marking where a run that stopped early ends."""
TRANSIENT = 2.0
"""End (s) of the transient window of the tracking figure, at most a quarter of the run."""
LOG_FLOOR = 1e-9
"""Lower end of the log |e| axis (m, rad): below a nanometre the error is numerical noise."""

UNITS = {"x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad"}
SYMBOL = {"x": "x", "y": "y", "z": "z", "phi": r"\phi", "theta": r"\theta", "psi": r"\psi"}
ACCEL = {"m": "m/s$^2$", "rad": "rad/s$^2$"}
RATE = {"m": "m/s", "rad": "rad/s"}


def base_name(controller: str) -> str:
    """``eerl`` of ``eerl-observer``: the controller a variant drops an ingredient of."""
    return split_name(controller)[0]


def style(controller: str) -> dict:
    """The controller's colour and dash, the same in every figure."""
    base, variant = split_name(controller)
    if controller in COLOURS:
        return {"color": COLOURS[controller], "linestyle": "-"}
    if variant == "observer" and base in COLOURS:
        return {"color": COLOURS[base], "linestyle": DASHED}
    if variant == PAPER_TUNED and base in COLOURS:
        return {"color": COLOURS[base], "linestyle": DOTTED}
    if variant == REALISTIC and base in COLOURS:
        return {"color": COLOURS[base], "linestyle": DASH_DOTTED}
    if variant in VARIANT_COLOURS:
        return {"color": VARIANT_COLOURS[variant], "linestyle": "-"}
    return {"color": _SPARE[zlib.crc32(controller.encode()) % len(_SPARE)], "linestyle": "-"}


def colour(controller: str) -> str:
    return style(controller)["color"]


def _legend_label(run) -> str:
    """The run's controller (``labels.label``) and, for a run that stopped early, how and when."""
    m = run.metadata.get("metrics") or {}
    text = label(run.controller)
    if m.get("diverged"):
        when = m.get("status_time")
        text += f" ({m['status'].replace('_', ' ')}" + (f" at {when:g} s" if when is not None else "")
        text += ", nothing recorded)" if len(run.series["t"]) == 0 else ")"
    elif len(run.series["t"]) == 0:
        text += " (nothing recorded)"
    return text


def _stopped(run) -> bool:
    m = run.metadata.get("metrics") or {}
    return bool(m.get("diverged")) and len(run.series["t"]) > 0


@contextmanager
def _style():
    """Matplotlib's defaults and STYLE, whatever the user's matplotlibrc: the same data gives the
    same figure everywhere."""
    with matplotlib.rc_context():
        matplotlib.rcdefaults()
        matplotlib.rcParams.update(STYLE)
        yield


def _styled(fn):
    """Build the figure in the style (axes read it when they are made)."""

    @wraps(fn)
    def wrapper(*args, **kwargs):
        with _style():
            return fn(*args, **kwargs)

    return wrapper


def _shared(runs, columns):
    """The longest run's arrays of ``columns`` when every run's are the same (or a prefix of them,
    for a run that stopped early), else None."""
    longest = max(runs, key=lambda r: len(r.series["t"]))
    for run in runs:
        n = len(run.series["t"])
        for c in ("t",) + tuple(columns):
            if not np.array_equal(run.series[c], longest.series[c][:n]):
                return None
    return longest


def _target(ax, runs, columns, name, t_from=None, t_to=None):
    """Draw a target series (reference, command, true value): once in black if shared, else dotted
    in each run's colour (one neutral dotted legend entry for them all). ``columns`` are plotted
    against t, or against each other in 3-D."""
    shared = _shared(runs, columns)
    if shared is not None:
        ax.plot(*_data(shared, columns, t_from, t_to), label=name, **TARGET)
        return
    for run in runs:
        ax.plot(*_data(run, columns, t_from, t_to), **{**TARGET, "color": colour(run.controller), "linestyle": DOTTED})
    empty = [[]] * max(len(columns), 2)  # no data: a legend entry only, which leaves the limits alone
    ax.plot(*empty, label=f"{name} (dotted, each run's colour)", **{**TARGET, "color": VARIES, "linestyle": DOTTED})


BINS = 100
"""Bins of a banded panel (``_runs(band=True)``): each draws its mean as the line, its range as a band."""
BAND_ALPHA = 0.18


def _binned(t, y):
    """Per bin of BINS bins of consecutive samples (their sizes differ by one at most): the mean time,
    and the mean, least and largest y."""
    starts = np.linspace(0, len(t), BINS + 1).astype(int)[:-1]
    counts = np.diff(np.append(starts, len(t)))
    mean = np.add.reduceat(y, starts) / counts
    return np.add.reduceat(t, starts) / counts, mean, np.minimum.reduceat(y, starts), np.maximum.reduceat(y, starts)


def _runs(ax, runs, columns, t_from=None, transform=None, t_to=None, band=False):
    """Draw each run's ``columns`` (against t, or against each other in 3-D) in its style, the
    proposed controller on top, then the runs in their order. The last sample of a run that stopped
    early is marked with a cross; a run of one sample in the window is drawn as a dot. ``band`` (a
    series against t): each run's mean over short bins (``BINS``) as its line and the range of the
    bin as a light band under every line, so a chattering run does not hide the others."""
    for i, run in enumerate(runs):
        data = _data(run, columns, t_from, t_to)
        if transform is not None:
            data = (data[0], transform(run, data[1]))
        top = 2.95 if run.controller == PROPOSED else 2.9 - 0.9 * i / len(runs)
        line = style(run.controller)
        if len(data[0]) == 1:
            line = {**line, "marker": "o", "markersize": 3}
        shown = data
        if band and len(data[0]) > 2 * BINS:
            t, mean, lo, hi = _binned(*data)
            ax.fill_between(t, lo, hi, color=line["color"], alpha=BAND_ALPHA, linewidth=0, zorder=1.5)
            shown = (t, mean)
        ax.plot(*shown, label=_legend_label(run), zorder=top, **line)
        t = run.series["t"]
        if _stopped(run) and len(data[0]) and _inside(t[-1], t_from, t_to):
            ax.plot(
                *(np.asarray(d)[-1:] for d in data),
                color=line["color"],
                marker="x",
                markersize=6,
                markeredgewidth=1.4,
                linestyle="none",
                zorder=top + 0.01,
                label=STOPPED,
            )


def _inside(t, t_from, t_to):
    """Whether time(s) ``t`` lie in the window [t_from, t_to] (None: open); elementwise for an array."""
    inside = np.ones(np.shape(t), bool)
    if t_from is not None:
        inside &= np.asarray(t) >= t_from
    if t_to is not None:
        inside &= np.asarray(t) <= t_to
    return inside


def _data(run, columns, t_from=None, t_to=None):
    s = run.series
    keep = slice(None) if t_from is None and t_to is None else _inside(s["t"], t_from, t_to)
    if len(columns) == 1:
        return s["t"][keep], s[columns[0]][keep]
    return tuple(s[c][keep] for c in columns)


def _late_start(runs) -> float:
    """Start of the late window: when every funnel has closed, rho <= FUNNEL_CLOSED rhoinf (rounded up to
    half-second steps), at most three quarters into the shortest run (of those with samples)."""
    t = 0.0
    for run in runs:
        for c in CHANNELS:
            f = run.funnel(c)
            t = max(t, math.log((f["rho0"] - f["rhoinf"]) / ((FUNNEL_CLOSED - 1.0) * f["rhoinf"])) / f["kappa"])
    ends = [run.series["t"][-1] for run in runs if len(run.series["t"])]
    t_end = min(ends) if ends else 0.0
    return min(math.ceil(2.0 * t) / 2.0, 0.75 * t_end)


def _transient_end(runs) -> float:
    """End of the transient window: TRANSIENT, at most a quarter into the longest configured run."""
    durations = [run.metadata["config"]["simulation"]["duration"] for run in runs]
    return min(TRANSIENT, 0.25 * max(durations, default=0.0))


def _grid(runs, title, nrows, ncols, size):
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex="col", squeeze=False)
    fig.suptitle(_title(runs, title))
    return fig, axes


def _title(runs, title):
    """ "<scenario>: title", naming the controller of a single run, or the base of a base and its variants."""
    bases = {base_name(r.controller) for r in runs}
    who = ""
    if len(runs) == 1:
        who = f", {label(runs[0].controller)}"
    elif len(bases) == 1 and runs[0].controller in bases:
        who = f", {label(runs[0].controller)} and its variants"
    return f"{', '.join(sorted({r.scenario for r in runs}))}{who}: {title}"


def _finish(fig, runs, axes=None):
    """Time labels on the bottom row, one legend for the whole figure below the panels: the runs
    in their order, then the shared series (the stop cross last, in black)."""
    if axes is not None:
        for ax in axes[-1]:
            ax.set_xlabel("t (s)")
    entries = {}
    for ax in fig.axes:
        for handle, text in zip(*ax.get_legend_handles_labels()):
            entries.setdefault(text, handle)
    if STOPPED in entries:
        entries[STOPPED] = Line2D(
            [], [], color="black", marker="x", markersize=6, markeredgewidth=1.4, linestyle="none"
        )
    first = [_legend_label(r) for r in runs]
    last = len(first) + 1
    names = sorted(entries, key=lambda k: first.index(k) if k in first else last if k == STOPPED else len(first))
    fig.legend(
        [entries[k] for k in names],
        names,
        loc="outside lower center",
        ncol=_legend_columns(names, fig.get_figwidth()),
        frameon=False,
    )
    return fig


def _legend_columns(names, width_in) -> int:
    """Columns of the legend: as few rows as fit the figure's width (at most 7 columns), each row full
    but the last. The width is estimated from the entries' lengths (matplotlib splits the entries into
    columns as ``np.array_split`` does, each column as wide as its widest entry)."""
    char = 0.6 * matplotlib.rcParams["legend.fontsize"] / 72  # inches, an average glyph of DejaVu Sans
    ncol = 1
    for rows in range(1, len(names) + 1):
        ncol = min(math.ceil(len(names) / rows), 7)
        columns = np.array_split(np.array(names, dtype=object), ncol)
        if sum(0.55 + char * max(map(len, col)) for col in columns) <= 0.95 * width_in:
            break
    return ncol


def _ylabel(symbol, unit):
    return f"${symbol}$ ({unit})"


@_styled
def trajectory(runs) -> Figure:
    """3-D path of every run against the reference, with the start marked."""
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    _target(ax, runs, ("x_d", "y_d", "z_d"), "reference")
    _runs(ax, runs, ("x", "y", "z"))
    for run in runs:
        s = run.series
        if len(s["t"]):
            ax.scatter([s["x"][0]], [s["y"][0]], [s["z"][0]], color=colour(run.controller), s=18, marker="o")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_box_aspect(None, zoom=0.9)
    fig.suptitle(_title(runs, "3-D trajectory (start marked)"))
    return _finish(fig, runs)


@_styled
def tracking(runs) -> Figure:
    """x, y, z and psi against their references: the whole run, and the transient (where the runs
    differ: over the whole run they all lie on the reference)."""
    t_early = _transient_end(runs)
    fig, axes = _grid(runs, "position and yaw tracking", 4, 2, (10.0, 9.0))
    for row, c in zip(axes, ("x", "y", "z", "psi")):
        for ax, t_to in zip(row, (None, t_early)):
            _target(ax, runs, (f"{c}_d",), "reference", t_to=t_to)
            _runs(ax, runs, (c,), t_to=t_to)
            ax.set_ylabel(_ylabel(SYMBOL[c], UNITS[c]))
    axes[0, 0].set_title("whole run")
    axes[0, 1].set_title(f"transient, t $\\leq$ {t_early:g} s")
    return _finish(fig, runs, axes)


@_styled
def attitude(runs) -> Figure:
    """phi, theta against the filtered attitude commands, psi against its reference."""
    fig, axes = _grid(runs, "attitude against the commanded attitude", 3, 1, (8.0, 7.0))
    for ax, c in zip(axes[:, 0], ("phi", "theta", "psi")):
        _target(ax, runs, (f"{c}_d",), "reference" if c == "psi" else "filtered command")
        _runs(ax, runs, (c,))
        ax.set_ylabel(_ylabel(SYMBOL[c], UNITS[c]))
    return _finish(fig, runs, axes)


@_styled
def errors(runs) -> Figure:
    """Each tracking error in its funnel (-delta+ rho, delta- rho): whole run, the late part zoomed to
    the funnel, and |e| against the bound on a log scale. The zoomed panel names the runs whose error
    leaves its view (the other two panels show all of it)."""
    t_late = _late_start(runs)
    fig, axes = _grid(runs, "tracking errors in their prescribed-performance funnels", 6, 3, (13.0, 13.5))
    for row, c in zip(axes, CHANNELS):
        unit = UNITS[c]
        for ax, t_from in zip(row[:2], (None, t_late)):
            lo, hi = _funnel(ax, runs, c, t_from)
            _runs(ax, runs, (f"e_{c}",), t_from)
            ax.set_ylabel(_ylabel(f"e_{{{SYMBOL[c]}}}", unit))
            if t_from is not None and hi > lo:
                ax.set_ylim(1.2 * lo, 1.2 * hi)
                _note_off_scale(ax, runs, f"e_{c}", t_from, 1.2 * lo, 1.2 * hi)
        ax = row[2]
        _funnel(ax, runs, c, None, magnitude=True)
        _runs(ax, runs, (f"e_{c}",), transform=lambda run, e: np.abs(e))
        ax.set_yscale("log")
        ax.yaxis.set_minor_locator(NullLocator())  # nine decades: minor ticks would only clutter
        ax.set_ylim(bottom=max(ax.get_ylim()[0], LOG_FLOOR))
        ax.set_ylabel(_ylabel(f"|e_{{{SYMBOL[c]}}}|", unit))
    axes[0, 0].set_title("whole run")
    axes[0, 1].set_title(f"t $\\geq$ {t_late:g} s, zoomed to the funnel")
    axes[0, 2].set_title("|e| against its bound, log scale (floor $10^{-9}$)")
    return _finish(fig, runs, axes)


def _note_off_scale(ax, runs, column, t_from, lo, hi):
    """Name, in the panel's corner, the runs whose ``column`` leaves the view [lo, hi] after t_from."""
    out = [
        label(r.controller) for r in runs if len(e := _data(r, (column,), t_from)[1]) and (e.min() < lo or e.max() > hi)
    ]
    if out:
        ax.text(
            0.99,
            0.97,
            "beyond this view: " + ", ".join(out),
            transform=ax.transAxes,
            ha="right",
            va="top",
            fontsize=7,
            zorder=4,
            bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": "none", "alpha": 0.8},
        )


def _funnel(ax, runs, channel, t_from, magnitude=False):
    """Shade the funnel of ``channel`` (once if shared, else each run's bounds dotted in its colour);
    returns the most negative lower and the largest upper bound drawn. ``magnitude`` draws the bounds
    delta+ rho and delta- rho of |e| instead."""
    shared = _shared(runs, (f"rho_{channel}",))
    if shared is not None and len({tuple(r.funnel(channel).values()) for r in runs}) > 1:
        shared = None
    lo = hi = 0.0
    for run in [shared] if shared is not None else runs:
        f = run.funnel(channel)
        t, rho = _data(run, (f"rho_{channel}",), t_from)
        lower, upper = -f["delta_plus"] * rho, f["delta_minus"] * rho
        if len(t):
            lo, hi = min(lo, lower.min()), max(hi, upper.max())
        line = {"color": BOUND if shared is not None else colour(run.controller), "linewidth": 0.9}
        if shared is None:
            line["linestyle"] = DOTTED
        if magnitude:
            ax.plot(t, upper, label="funnel bound", **line)
            if f["delta_plus"] != f["delta_minus"]:
                ax.plot(t, -lower, **{**line, "linestyle": (0, (1, 2))})
            continue
        if shared is not None and len(t):  # rho is smooth: ~500 vertices draw the band (a polygon is not simplified)
            k = slice(None, None, max(1, len(t) // 500))
            ax.fill_between(
                np.append(t[k], t[-1]),
                np.append(lower[k], lower[-1]),
                np.append(upper[k], upper[-1]),
                color=BOUND,
                alpha=0.12,
                linewidth=0,
            )
        ax.plot(t, lower, label="funnel bound", **line)
        ax.plot(t, upper, **line)
    return lo, hi


@_styled
def inputs(runs) -> Figure:
    """U1..U4 and the four rotor thrusts as produced, with the rotor limits when set."""
    fig, axes = _grid(runs, "control inputs and rotor thrusts", 4, 2, (11.0, 8.5))
    for i in range(4):
        ax = axes[i, 0]
        _runs(ax, runs, (f"U{i + 1}",), band=True)
        ax.set_ylabel(_ylabel(f"U_{i + 1}", "N" if i == 0 else "N m"))
        ax = axes[i, 1]
        _runs(ax, runs, (f"F{i + 1}",), band=True)
        ax.set_ylabel(_ylabel(f"F_{i + 1}", "N"))
        for key in ("rotor_min", "rotor_max"):
            limits = {r.metadata["config"]["plant"].get(key) for r in runs}
            if len(limits) == 1 and None not in limits:
                ax.axhline(limits.pop(), color=BOUND, linestyle=":", linewidth=0.9, label="rotor limit")
    axes[0, 0].set_title("inputs $U_i$")
    axes[0, 1].set_title("rotor thrusts $F_i$ (as produced)")
    return _finish(fig, runs, axes)


@_styled
def observer(runs) -> Figure:
    """Each observer estimate d_hat against the true disturbance d, and the estimation error."""
    fig, axes = _grid(runs, "disturbance observer, estimate against the true disturbance", 6, 2, (11.0, 12.0))
    for row, c in zip(axes, CHANNELS):
        unit = ACCEL[UNITS[c]]
        _target(row[0], runs, (f"d_{c}",), "true disturbance")
        _runs(row[0], runs, (f"d_hat_{c}",), band=True)
        row[0].set_ylabel(_ylabel(f"d_{{{SYMBOL[c]}}},\\ \\hat{{d}}_{{{SYMBOL[c]}}}", unit))
        _runs(row[1], runs, (f"d_{c}",), transform=lambda run, d, c=c: d - run.series[f"d_hat_{c}"], band=True)
        row[1].set_ylabel(_ylabel(f"d_{{{SYMBOL[c]}}} - \\hat{{d}}_{{{SYMBOL[c]}}}", unit))
    axes[0, 0].set_title("estimate $\\hat{d}$ (each run) and true disturbance $d$")
    axes[0, 1].set_title("estimation error $d - \\hat{d}$")
    return _finish(fig, runs, axes)


@_styled
def sliding(runs) -> Figure:
    """The sliding variables s, whole run and late part. s is in 1/s for a funnel-transformed error
    (lambda has no unit) and in m/s or rad/s for the raw error: when both are among the runs, the
    runs on the raw error and those on the funnel-transformed one get columns of their own."""
    t_late = _late_start(runs)
    kinds = sorted({r.transform(c) for r in runs for c in CHANNELS}, key=lambda k: (k != "raw", k))
    kinds = kinds if len(kinds) > 1 else [None]
    fig, axes = _grid(runs, "sliding variables", 6, 2 * len(kinds), (11.0 if len(kinds) == 1 else 16.0, 12.0))
    for row, c in zip(axes, CHANNELS):
        for j, kind in enumerate(kinds):
            group = [r for r in runs if kind is None or r.transform(c) == kind]
            units = sorted({"1/s" if r.transform(c) == "funnel" else RATE[UNITS[c]] for r in group})
            for ax, t_from in zip(row[2 * j : 2 * j + 2], (None, t_late)):
                _runs(ax, group, (f"s_{c}",), t_from)
                ax.set_ylabel(_ylabel(f"s_{{{SYMBOL[c]}}}", "; ".join(units) or "-"))
                if not group:
                    ax.text(
                        0.5,
                        0.5,
                        f"no run on the {kind} error",
                        transform=ax.transAxes,
                        ha="center",
                        va="center",
                        color=VARIES,
                    )
    for j, kind in enumerate(kinds):
        what = "" if kind is None else f"{'funnel-transformed' if kind == 'funnel' else kind} error, "
        axes[0, 2 * j].set_title(f"{what}whole run")
        axes[0, 2 * j + 1].set_title(f"{what}t $\\geq$ {t_late:g} s")
    return _finish(fig, runs, axes)


FIGURES = {
    "trajectory": (trajectory, "3-D trajectory against the reference."),
    "tracking": (tracking, "x, y, z and yaw against the reference: whole run and transient."),
    "errors": (
        errors,
        "Tracking errors in the prescribed-performance funnel (-delta+ rho, delta- rho): "
        "whole run, late part zoomed to the funnel, |e| against the bound (log scale).",
    ),
    "attitude": (attitude, "Roll and pitch against the filtered attitude command, yaw against its reference."),
    "inputs": (
        inputs,
        "Control inputs U1..U4 and the rotor thrusts F1..F4 the rotors produced: each line is the mean "
        f"over 1/{BINS} of the run, the light band of its colour the range within it (where a controller chatters).",
    ),
    "observer": (
        observer,
        "Disturbance observer: estimate against the true disturbance, and the estimation error; each line "
        f"is the mean over 1/{BINS} of the run, the light band the range within it.",
    ),
    "sliding": (
        sliding,
        "Sliding variables, whole run and late part (loops on the raw error, in m/s or "
        "rad/s, and on the funnel-transformed error, in 1/s, in columns of their own).",
    ),
}
"""Figure name -> (function, caption)."""


def plan(runs):
    """The figures of one scenario's runs: [(name, caption, build)] with build() -> Figure.

    A variant ``<base>-<ingredient>`` (its base with one ingredient dropped) whose base is among the
    runs is compared with its base in one funnel figure, ``errors_<base>-variants``. The other runs
    are overlaid in every figure. When there are several, a run without variants, and the proposed
    controller always, also get their own funnel figure ``errors_<controller>``: overlaid errors hide
    each other."""
    names = {r.controller for r in runs}
    variant = {
        r.controller for r in runs if base_name(r.controller) != r.controller and base_name(r.controller) in names
    }
    main = [r for r in runs if r.controller not in variant]
    variants = {
        m.controller: [v for v in runs if v.controller in variant and base_name(v.controller) == m.controller]
        for m in main
    }
    items = [(name, caption, partial(fn, main)) for name, (fn, caption) in FIGURES.items()]
    fn, caption = FIGURES["errors"]
    for r in main if len(main) > 1 else ():
        if r.controller == PROPOSED or not variants[r.controller]:
            items.append((f"errors_{r.controller}", f"{label(r.controller)}. {caption}", partial(fn, [r])))
    for r in main:
        if variants[r.controller]:
            which = ", ".join(label(v.controller) for v in variants[r.controller])
            items.append(
                (
                    f"errors_{r.controller}-variants",
                    f"{label(r.controller)} against its variants without one ingredient ({which}). {caption}",
                    partial(fn, [r, *variants[r.controller]]),
                )
            )
    return items


FORMATS = ("png", "svg")
"""File formats a figure can be saved as."""
DEFAULT_FORMATS = ("png",)
"""What the commands write unless asked (``--formats``): the PNG the report shows."""


def save(fig: Figure, stem, force: bool = False, formats=DEFAULT_FORMATS) -> list:
    """Write ``stem.<format>`` for each of ``formats`` (``FORMATS``) atomically; returns the paths."""
    stem = Path(stem)
    paths = []
    with _style():
        for fmt in formats:
            path = stem.with_name(f"{stem.name}.{fmt}")
            with atomic_path(path, force) as tmp:
                if fmt == "png":
                    _save_png(fig, tmp)
                else:
                    fig.savefig(tmp, format=fmt, metadata={"Date": None})
            paths.append(path)
            fig.set_layout_engine("none")  # keep the layout just computed: the next format is laid out alike, faster
    return paths


PNG_COLOURS = 256
"""Colours of a saved PNG: a figure's few colours and their antialiasing fit in a palette, which makes
the file (and the report that embeds it) two to three times smaller than matplotlib's RGBA."""


def _save_png(fig: Figure, path) -> None:
    """The figure as a palette PNG (``PNG_COLOURS``): rendered by Agg, quantized by Pillow (median cut,
    deterministic: the same figure gives the same bytes)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    with PIL.Image.open(buf) as image:
        image.convert("RGB").quantize(PNG_COLOURS).save(path, format="png")
