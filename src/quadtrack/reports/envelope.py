"""Heat maps of an envelope (quadtrack.studies.envelope): one row per controller, one column per start offset,
the mass scale up and the offset across; success in one figure, the error E of the successful runs in
another (log scale, one colour scale for all). A cell not flown (a start outside a funnel) is blank."""

import matplotlib
import numpy as np
from matplotlib.colors import ListedColormap, LogNorm
from matplotlib.figure import Figure

from .figures import DEFAULT_FORMATS, STYLE, save
from .labels import label

SUCCESS_COLOURS = ListedColormap(["#d62728", "#2ca02c"])
"""Failure red, success green."""


def heat_maps(env, which: str) -> Figure:
    """The ``which`` ("success" or "error") heat maps of the Envelope ``env``."""
    data = env.success if which == "success" else env.error
    finite = np.concatenate([v[np.isfinite(v)].ravel() for d in env.error.values() for v in d.values()])
    norm = None
    if which == "error" and finite.size:
        norm = LogNorm(vmin=float(finite.min()), vmax=max(float(finite.max()), float(finite.min()) * 1.01))
    rows, cols = len(env.controllers), len(env.axes)
    with matplotlib.rc_context():
        matplotlib.rcParams.update(STYLE)  # type: ignore[arg-type]  # values of several types
        fig = Figure(figsize=(2.2 * cols + 1.2, 1.5 * rows + 0.8), layout="constrained")
        axes = fig.subplots(rows, cols, squeeze=False, sharey=True)
        image = None
        for r, name in enumerate(env.controllers):
            for c, axis in enumerate(env.axes):
                ax = axes[r, c]
                x = env.offsets[axis.name]
                ext = (x[0], x[-1], env.masses[0], env.masses[-1])
                kwargs = {"cmap": SUCCESS_COLOURS, "vmin": 0, "vmax": 1} if which == "success" else {"norm": norm}
                image = ax.imshow(
                    np.ma.masked_invalid(data[name][axis.name]),
                    origin="lower",
                    aspect="auto",
                    extent=ext,
                    interpolation="nearest",
                    **kwargs,
                )
                ax.grid(False)
                if r == 0:
                    ax.set_title(f"{axis.name} offset ({axis.unit})")
                if c == 0:
                    ax.set_ylabel(f"{label(name)}\nmass scale")
                rate = env.rate(name, axis.name)
                ax.text(0.02, 0.95, f"{100 * rate:.0f} %", transform=ax.transAxes, va="top", fontsize=7)
        title = "success (green) and failure (red)" if which == "success" else "error E of the successful runs"
        fig.suptitle(f"Envelope: {title}")
        if which == "error" and image is not None and norm is not None:
            fig.colorbar(image, ax=axes, shrink=0.6, label="E = sum of mean |e| of x, y, z (m), psi (rad)")
    return fig


def write(env, folder, force: bool = False, formats=DEFAULT_FORMATS) -> list:
    """Write the heat maps ``success.<format>`` and ``error.<format>`` into ``folder``; returns the paths."""
    return [p for which in ("success", "error") for p in save(heat_maps(env, which), folder / which, force, formats)]
