"""Success over a grid of plant fields: the study's Monte-Carlo runs flown at every cell of a grid of two
fields of its ``[plant]`` section (say the rotor lag and the sensor delay), each cell fixing both fields
for all its runs (``[uncertainty.plant]`` with a range of one value), every other draw as the study
draws it, so every cell flies the same draws and only the two fields differ."""

from dataclasses import dataclass

import numpy as np

from ..config import FieldError, build_spec
from ..montecarlo import StudyConfig, draw, perturbed
from ..simulation.metrics import run_metrics
from ..simulation.run import simulate_batch

MAX_RUNS = 200_000
"""Most runs of one grid (cells x controllers x runs)."""
FAILED = 0.5
"""The success rate below which a cell counts as failed (``PlantGrid.critical``)."""


@dataclass
class PlantGrid:
    """Per controller, the success rate and the diverged share of each cell: arrays (len(y values),
    len(x values)) over ``fields`` (x path, y path) and their ``values``."""

    controllers: tuple
    fields: tuple
    values: tuple
    runs: int
    success: dict
    diverged: dict

    def critical(self, name: str) -> list:
        """Per y value, the least x value whose cell and every larger x's fail (success below ``FAILED``) for
        ``name``, or None where the largest x still succeeds."""
        out = []
        for row in self.success[name]:
            failed = row < FAILED
            first = next((i for i in range(len(row)) if failed[i:].all()), None)
            out.append(None if first is None else float(self.values[0][first]))
        return out


def _cell(study: StudyConfig, fields: tuple, values: tuple) -> StudyConfig:
    data = study.model_dump()
    fixed = {path: [v, v] for path, v in zip(fields, values)}
    data["uncertainty"]["plant"] = {**data["uncertainty"]["plant"], **fixed}
    return StudyConfig.model_validate(data)


def _rates(study: StudyConfig, controllers, runs: int, seed: int) -> tuple[list, list]:
    """Success rate and diverged share of each controller over the study's ``runs`` runs."""
    draws, sigma = draw(study.uncertainty, seed, range(runs)), study.uncertainty.sigma()
    nominal = [build_spec(study.nominal(c)) for c in controllers]
    specs = [perturbed(spec, draws, j, sigma, study.plant) for spec in nominal for j in range(runs)]
    settings = study.simulation.settings()
    result = simulate_batch(specs, settings)
    metrics = [run_metrics(result.metrics[b], int(result.status[b]), settings.dt) for b in range(len(specs))]
    ok = [float(np.mean([m["success"] for m in metrics[k * runs : (k + 1) * runs]])) for k in range(len(nominal))]
    div = [float(np.mean([m["diverged"] for m in metrics[k * runs : (k + 1) * runs]])) for k in range(len(nominal))]
    return ok, div


def plant_grid(study: StudyConfig, controllers, fields: dict, runs: int, seed: int, progress=None) -> PlantGrid:
    """Fly ``runs`` runs of ``study`` (seed ``seed``) for every controller at every cell of the grid.

    Parameters
    ----------
    study : StudyConfig
        The study whose runs every cell flies.
    controllers : sequence of str
        Presets.
    fields : dict
        Two ``[plant]`` paths -> their values (x first, then y).
    runs, seed : int
        Runs per cell and controller, and the study's seed.
    progress : callable, optional
        Called with the number of runs of each cell once it is flown.

    Returns
    -------
    PlantGrid

    Raises
    ------
    FieldError
        When ``fields`` is not two paths, or the grid has more than ``MAX_RUNS`` runs.
    """
    if len(fields) != 2:
        raise FieldError(("fields",), "a grid of two plant fields", list(fields), "two paths")
    (xp, xs), (yp, ys) = fields.items()
    total = len(xs) * len(ys) * len(controllers) * runs
    if total > MAX_RUNS:
        raise FieldError(("runs",), "too many runs for one grid", total, f"cells x controllers x runs <= {MAX_RUNS:,}")
    success = {c: np.zeros((len(ys), len(xs))) for c in controllers}
    diverged = {c: np.zeros((len(ys), len(xs))) for c in controllers}
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            ok, div = _rates(_cell(study, (xp, yp), (x, y)), controllers, runs, seed)
            for k, c in enumerate(controllers):
                success[c][i, j], diverged[c][i, j] = ok[k], div[k]
            if progress is not None:
                progress(len(controllers) * runs)
    return PlantGrid(tuple(controllers), (xp, yp), (tuple(xs), tuple(ys)), runs, success, diverged)
