"""The success map over two plant fields (``studies/plant_grid.py``): every cell is the study with both
fields fixed, flown on the study's own draws, its rates those of that study's runs."""

import numpy as np
import pytest

from quadtrack.config import FieldError, build_spec
from quadtrack.core import layout as L
from quadtrack.montecarlo import StudyConfig, draw, perturbed
from quadtrack.simulation.metrics import run_metrics
from quadtrack.simulation.run import simulate_batch
from quadtrack.studies.plant_grid import PlantGrid, _cell, plant_grid

STUDY = StudyConfig.model_validate(
    {
        "plant": {"kind": "rigid_body", "vehicle": "paper"},
        "disturbance": {"kind": "paper"},
        "simulation": {"duration": 1.5},
        "uncertainty": {"mass_scale": [0.9, 1.1], "plant": {"wind.w20": [0.0, 5.0]}},
    }
)
FIELDS = {"rotors.tau_m": [0.0, 0.06], "sensors.delay": [0, 8]}


def test_a_cell_fixes_both_fields_and_keeps_every_other_draw():
    cell = _cell(STUDY, tuple(FIELDS), (0.06, 8))
    d, base = draw(cell.uncertainty, 4, range(5)), draw(STUDY.uncertainty, 4, range(5))
    assert all(np.array_equal(d[c], base[c]) for c in base)
    spec = build_spec(cell.nominal("pid"))
    for j in range(5):
        run = perturbed(spec, d, j, cell.uncertainty.sigma(), cell.plant)
        assert (run.plant[L.P_TAU_M], run.plant[L.P_DELAY]) == (0.06, 8.0)


def test_the_grid_rates_are_those_of_each_cells_runs():
    grid = plant_grid(STUDY, ["ppstsmc-lag", "pid"], FIELDS, 3, 4)
    assert isinstance(grid, PlantGrid) and grid.success["pid"].shape == (2, 2)
    cell = _cell(STUDY, tuple(FIELDS), (0.06, 0))
    d, settings = draw(cell.uncertainty, 4, range(3)), cell.simulation.settings()
    spec = build_spec(cell.nominal("pid"))
    result = simulate_batch([perturbed(spec, d, j, cell.uncertainty.sigma(), cell.plant) for j in range(3)], settings)
    m = [run_metrics(result.metrics[j], int(result.status[j]), settings.dt) for j in range(3)]
    assert grid.success["pid"][0, 1] == np.mean([x["success"] for x in m])
    assert grid.diverged["pid"][0, 1] == np.mean([x["diverged"] for x in m])


def test_the_critical_value_is_the_least_from_which_every_cell_fails():
    grid = PlantGrid(("c",), ("a", "b"), ((1.0, 2.0, 3.0, 4.0), (0,)), 1, {"c": np.array([[1.0, 0.0, 1.0, 0.0]])}, {})
    assert grid.critical("c") == [4.0]
    grid.success["c"] = np.array([[1.0, 1.0, 0.0, 0.0]])
    assert grid.critical("c") == [3.0]
    grid.success["c"] = np.array([[1.0, 1.0, 1.0, 1.0]])
    assert grid.critical("c") == [None]


def test_a_grid_is_two_fields_of_bounded_size():
    with pytest.raises(FieldError, match="two plant fields"):
        plant_grid(STUDY, ["pid"], {"rotors.tau_m": [0.0]}, 1, 0)
    with pytest.raises(FieldError, match="too many runs"):
        plant_grid(STUDY, ["pid"], {"rotors.tau_m": [0.0] * 100, "sensors.delay": list(range(100))}, 100, 0)
