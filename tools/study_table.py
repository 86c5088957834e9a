"""One table of the controllers of one or more Monte-Carlo studies of the same distribution: success with
its 95 % Wilson interval, diverged runs, runs inside the rotor and tilt budget, and the median (p5, p95)
of the worst late |e| / funnel over the runs that did not diverge.

    quadtrack montecarlo examples/montecarlo-realistic.toml --runs 1000 --seed 3 --controllers ... --out mc
    python tools/study_table.py mc [mc-other ...]
"""

import argparse
import math
from pathlib import Path

import pandas as pd

from quadtrack.reports.labels import label

Z95 = 1.959964
"""The normal quantile of a two-sided 95 % interval."""


def wilson(k: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of k successes in n runs."""
    p, z2 = k / n, Z95 * Z95
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def rows(runs: pd.DataFrame) -> list:
    """The table's rows, one per controller in the studies' order."""
    out = []
    for name, g in runs.groupby("controller", sort=False):
        n, k = len(g), int(g["success"].sum())
        lo, hi = wilson(k, n)
        late = g.loc[~g["diverged"], "funnel_worst_late_max"]
        q = late.quantile([0.5, 0.05, 0.95]) if len(late) else pd.Series([math.nan] * 3)
        out.append(
            f"| {label(str(name))} | {n} | {k / n:.1%} [{lo:.1%}, {hi:.1%}] | {int(g['diverged'].sum())} "
            f"| {g['within_budget'].mean():.1%} | {q.iloc[0]:.3f} ({q.iloc[1]:.3f}, {q.iloc[2]:.3f}) |"
        )
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("studies", nargs="+", type=Path)
    a = p.parse_args()
    runs = pd.concat([pd.read_parquet(s / "runs.parquet") for s in a.studies], ignore_index=True)
    print("| controller | runs | success [95 %] | diverged | in budget | late \\|e\\|/funnel, median (p5, p95) |")
    print("|---|---:|---:|---:|---:|---:|")
    print("\n".join(rows(runs)))


if __name__ == "__main__":
    main()
