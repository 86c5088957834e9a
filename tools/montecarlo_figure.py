"""The Monte-Carlo page's figure: the distribution over a study's runs of each controller's mean
tracking error per channel, read from the study's ``runs.parquet``.

    quadtrack montecarlo examples/montecarlo.toml --runs 1000 --seed 1 --controllers ppstsmc,eerl --out mc
    python tools/montecarlo_figure.py mc [--out docs/img/montecarlo-mass-inertia.png]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from quadtrack.reports.figures import colour  # noqa: E402
from quadtrack.reports.labels import label  # noqa: E402

CHANNELS = (("x", "m"), ("y", "m"), ("z", "m"), ("psi", "rad"))


def figure(runs: pd.DataFrame, title: str) -> plt.Figure:
    """One histogram panel per channel of ``mean_abs_error_<channel>``, a step outline per controller.

    Parameters
    ----------
    runs : pandas.DataFrame
        A study's table (``runs.parquet``): one row per run and controller.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, len(CHANNELS), figsize=(11.0, 2.9), layout="constrained")
    finished = runs[runs["status"] == "ok"]
    for ax, (channel, unit) in zip(axes, CHANNELS, strict=True):
        column = f"mean_abs_error_{channel}"
        lo, hi = finished[column].min(), finished[column].max()
        for name, group in finished.groupby("controller", sort=False):
            ax.hist(
                group[column],
                bins=40,
                range=(lo, hi),
                histtype="step",
                linewidth=1.3,
                color=colour(name),
                label=label(name),
            )
        ax.set_xlabel(f"mean |e_{channel}| ({unit})")
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-2, 2))
    axes[0].set_ylabel("runs")
    axes[0].legend(frameon=False)
    fig.suptitle(title, fontsize=10)
    return fig


def main() -> None:
    """Read the study and write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path, help="the --out folder of a finished quadtrack montecarlo")
    parser.add_argument("--out", type=Path, default=Path("docs/img/montecarlo-mass-inertia.png"))
    parser.add_argument("--title", default="mass and inertia drawn within +-20 %")
    args = parser.parse_args()
    runs = pd.read_parquet(args.study / "runs.parquet")
    n = runs["run"].nunique() if "run" in runs else len(runs) // runs["controller"].nunique()
    figure(runs, f"{n} runs, {args.title}: mean errors per run").savefig(args.out, dpi=110)
    print(f"{args.out}: {n} runs, controllers {', '.join(runs['controller'].unique())}")


if __name__ == "__main__":
    main()
