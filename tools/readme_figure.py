"""The README's figure: the proposed controller on the paper's disturbed scenario (rotors of [0, 15] N),
its flown path against the reference and its position errors inside their prescribed funnels.

    python tools/readme_figure.py [--out docs/img/tracked-funnel.png]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import quadtrack  # noqa: E402

CONFIG = {"plant": {"rotor_min": 0.0, "rotor_max": 15.0}, "disturbance": {"kind": "paper"}}
FLOWN, REFERENCE, BOUND = "#d95f02", "#222222", "#7f7f7f"


def path_panel(ax, frame) -> None:
    """The flown path and the reference in 3-D (m).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        The panel.
    frame : pandas.DataFrame
        The run's time series (``Run.to_pandas``).
    """
    ax.plot(frame["x_d"], frame["y_d"], frame["z_d"], color=REFERENCE, linestyle="--", linewidth=1, label="reference")
    ax.plot(frame["x"], frame["y"], frame["z"], color=FLOWN, linewidth=1.4, label="flown (Proposed)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.locator_params(nbins=4)
    ax.legend(loc="upper left", frameon=False)


def error_panels(axes, frame, funnel) -> None:
    """Each position error e and its prescribed funnel -delta+ rho < e < delta- rho, the first 6 s.

    Parameters
    ----------
    axes : sequence of matplotlib.axes.Axes
        One panel per channel x, y, z.
    frame : pandas.DataFrame
        The run's time series (``Run.to_pandas``).
    funnel : callable
        A saved run's ``funnel``: a channel's funnel parameters (``delta_plus``, ``delta_minus``).
    """
    early = frame[frame.index <= 6.0]
    t = early.index.to_numpy()
    for ax, channel in zip(axes, "xyz", strict=True):
        f, rho = funnel(channel), early[f"rho_{channel}"].to_numpy()
        lower, upper = -f["delta_plus"] * rho, f["delta_minus"] * rho
        ax.fill_between(t, lower, upper, color=BOUND, alpha=0.15, linewidth=0)
        ax.plot(t, upper, color=BOUND, linewidth=0.9, label="funnel bound")
        ax.plot(t, lower, color=BOUND, linewidth=0.9)
        ax.plot(t, early[f"e_{channel}"], color=FLOWN, linewidth=1.4, label="error")
        ax.set_ylabel(f"$e_{channel}$ (m)")
        ax.axhline(0.0, color=REFERENCE, linewidth=0.5)
    axes[0].legend(loc="upper right", frameon=False)
    axes[-1].set_xlabel("t (s)")


def figure(run) -> plt.Figure:
    """The README's figure of ``run``: the path on the left, the three errors in their funnels right.

    Parameters
    ----------
    run : quadtrack.api.Run
        A recorded run.

    Returns
    -------
    matplotlib.figure.Figure
    """
    frame = run.to_pandas()
    fig = plt.figure(figsize=(10.0, 4.2), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=[1.0, 1.1])
    path_panel(left.add_subplot(projection="3d"), frame)
    error_panels(right.subplots(3, 1, sharex=True), frame, run.recorded("disturbed").funnel)
    m = run.metrics["mean_abs_error"]
    fig.suptitle(
        "Proposed controller, paper's disturbed scenario, rotors of [0, 15] N: "
        f"mean |e| x {m['x'] * 1e3:.1f}, y {m['y'] * 1e3:.1f}, z {m['z'] * 1e3:.1f} mm over 20 s",
        fontsize=10,
    )
    return fig


def main() -> None:
    """Fly the run and write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/img/tracked-funnel.png"))
    args = parser.parse_args()
    run = quadtrack.simulate(CONFIG)
    assert run.status == "ok" and np.isfinite(run.metrics["mean_abs_error"]["z"]), run.status
    figure(run).savefig(args.out, dpi=110)
    print(f"{args.out}: {run.status}, mean |e_z| {run.metrics['mean_abs_error']['z']:.4f} m")


if __name__ == "__main__":
    main()
