"""The lag x delay success map: every controller's success rate over a study's runs at every rotor lag and
sensor delay of a grid (``quadtrack.studies.plant_grid``), as a table with each controller's critical lag
per delay and a heat map per controller.

    python tools/lag_map.py examples/montecarlo-realistic.toml --runs 50 --seed 3 \
        --controllers ppstsmc-lag,ppstsmc-realistic,pid-realistic,se3-realistic \
        [--json lag-map.json] [--figure docs/img/lag-map.png]
"""

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from quadtrack.config.files import read  # noqa: E402
from quadtrack.montecarlo import StudyConfig  # noqa: E402
from quadtrack.reports.labels import label  # noqa: E402
from quadtrack.studies.plant_grid import FAILED, PlantGrid, plant_grid  # noqa: E402

LAGS_MS = (0, 2, 5, 10, 15, 20, 30)
DELAYS = (0, 2, 5, 10)
"""The grid: rotor lag tau_m (ms) and sensor delay (control periods of 1 ms)."""
COLUMNS = 4
"""Heat maps per row of the figure."""


def table(grid: PlantGrid) -> str:
    """Markdown: per controller, the success rate of each cell, then its critical lag per delay."""
    lags, delays = grid.values
    head = "| controller | delay (ms) | " + " | ".join(f"{1e3 * t:g} ms" for t in lags) + " | critical lag |"
    lines = [head, "|---|---:|" + "---:|" * (len(lags) + 1)]
    for name in grid.controllers:
        for i, d in enumerate(delays):
            cells = " | ".join(f"{v:.0%}" for v in grid.success[name][i])
            crit = grid.critical(name)[i]
            shown = "none in the grid" if crit is None else f"{1e3 * crit:g} ms"
            lines.append(f"| {label(name) if i == 0 else ''} | {d} | {cells} | {shown} |")
    return "\n".join(lines)


def figure(grid: PlantGrid) -> plt.Figure:
    """One heat map of the success rate per controller, lag across and delay up."""
    lags, delays = grid.values
    n = len(grid.controllers)
    rows, cols = -(-n // COLUMNS), min(n, COLUMNS)
    fig, axes = plt.subplots(rows, cols, figsize=(2.7 * cols + 0.8, 2.4 * rows), layout="constrained", squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, grid.controllers):
        image = ax.imshow(grid.success[name], origin="lower", vmin=0.0, vmax=1.0, cmap="viridis", aspect="auto")
        ax.set_xticks(range(len(lags)), [f"{1e3 * t:g}" for t in lags])
        ax.set_yticks(range(len(delays)), [str(d) for d in delays])
        ax.set_xlabel("rotor lag (ms)")
        ax.set_title(label(name), fontsize=9)
        for i in range(len(delays)):
            for j in range(len(lags)):
                v = grid.success[name][i, j]
                ax.text(j, i, f"{100 * v:.0f}", ha="center", va="center", fontsize=6, color="w" if v < 0.6 else "k")
    for row in axes:
        row[0].set_ylabel("sensor delay (ms)")
    fig.colorbar(image, ax=axes.ravel().tolist(), label="success", shrink=0.6)
    return fig


def from_json(path: Path) -> PlantGrid:
    """The grid a ``--json`` file of this tool holds."""
    data = json.loads(path.read_text())
    names = [k for k in data if k not in ("lags", "delays", "runs")]
    values = (tuple(t / 1e3 for t in data["lags"]), tuple(data["delays"]))
    success = {c: np.array(data[c]["success"]) for c in names}
    diverged = {c: np.array(data[c]["diverged"]) for c in names}
    return PlantGrid(tuple(names), ("rotors.tau_m", "sensors.delay"), values, data["runs"], success, diverged)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study", help="the study file, or with --from-json the JSON of an earlier run")
    p.add_argument("--from-json", action="store_true", help="draw and print the grid of a --json file")
    p.add_argument("--runs", type=int, default=50)
    p.add_argument("--seed", type=int, default=3)
    p.add_argument("--controllers", default="")
    p.add_argument("--json", type=Path)
    p.add_argument("--figure", type=Path)
    a = p.parse_args()
    if a.from_json:
        grid = from_json(Path(a.study))
    else:
        study = StudyConfig.model_validate(read(a.study))
        fields = {"rotors.tau_m": [t / 1e3 for t in LAGS_MS], "sensors.delay": list(DELAYS)}
        grid = plant_grid(study, a.controllers.split(","), fields, a.runs, a.seed)
    print(f"{a.study}, {grid.runs} runs a cell, seed {a.seed}; a cell fails below {FAILED:.0%} success")
    print(table(grid))
    if a.json:
        data = {
            c: {"success": grid.success[c].tolist(), "diverged": grid.diverged[c].tolist()} for c in grid.controllers
        }
        a.json.write_text(json.dumps({"lags": LAGS_MS, "delays": DELAYS, "runs": a.runs, **data}, indent=1))
    if a.figure:
        figure(grid).savefig(a.figure, dpi=130)


if __name__ == "__main__":
    main()
