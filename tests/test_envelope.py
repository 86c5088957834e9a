"""The envelope study (issue 11 item 8): each grid cell is the run a configuration with that start and
mass makes; starts outside a funnel are not flown; the command writes the heat maps and the table."""

import json

import numpy as np
import pytest

from quadtrack.cli import main
from quadtrack.config import Config, build_spec
from quadtrack.control.controllers import CONTROLLERS
from quadtrack.simulation.metrics import run_metrics
from quadtrack.simulation.run import simulate
from quadtrack.studies.envelope import AXES, Axis, envelope, markdown
from quadtrack.studies.tuning import error

SHORT = {"simulation": {"duration": 0.5}, "plant": {"rotor_max": 15.0}, "disturbance": {"kind": "paper"}}


def _config(name, **changes):
    data = {**SHORT, "controller": {"name": name}}
    for section, values in changes.items():
        data[section] = {**data.get(section, {}), **values}
    return Config(**data)


@pytest.mark.parametrize("name", tuple(CONTROLLERS))
def test_a_cell_is_the_run_of_its_start_and_mass(name):
    axes = (Axis("x", ("dx0",), 0.95, "m"), Axis("tilt", ("dphi0", "dtheta0"), 0.2, "rad"))
    env = envelope({name: _config(name)}, axes, points=3, masses=(0.8, 1.2), mass_points=2)
    ok = env.success[name]
    assert np.isfinite(ok["x"]).all()  # every base preset flies any start (a funnel opened or monitored)
    plant = _config(name).plant.model_dump()
    for i, mass in enumerate((0.8, 1.2)):
        for j, offset in enumerate((-0.2, 0.0, 0.2)):
            config = _config(
                name,
                plant={**plant, "mass": plant["mass"] * mass},
                model={"mass": plant["mass"]},  # the controller keeps its nominal model
                initial={"attitude": (offset, offset, 0.2)},
            )
            spec = build_spec(config)
            run = simulate(spec, config.simulation.settings(), record=False)
            m = run_metrics(run.metrics[0], int(run.status[0]), 1e-3)
            assert ok["tilt"][i, j] == float(m["success"])
            e = env.error[name]["tilt"][i, j]
            assert e == error(m) if m["success"] else np.isnan(e)
    assert env.rate(name, "x") == np.nanmean(ok["x"])


def test_the_envelope_command_writes_heat_maps_and_a_table(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text('[simulation]\nduration = 0.5\n[plant]\nrotor_max = 15.0\n[disturbance]\nkind = "paper"\n')
    out = tmp_path / "env"
    argv = [
        "envelope",
        str(path),
        "--controllers",
        "pid,ppstsmc",
        "--points",
        "3",
        "--mass-points",
        "2",
        "--formats",
        "png,svg",
    ]
    assert main([*argv, "--out", str(out), "--quiet"]) == 0
    data = json.loads((out / "envelope.json").read_text())
    assert [a["name"] for a in data["axes"]] == [a.name for a in AXES] and data["mass_scales"] == [0.75, 1.25]
    assert np.array(data["success"]["pid"]["x"]).shape == (2, 3)
    for name in ("success.png", "success.svg", "error.png", "error.svg"):
        assert (out / name).stat().st_size > 0
    table = (out / "envelope.md").read_text()
    assert "| pid | " in table and "| ppstsmc | " in table
    assert main([*argv, "--out", str(out), "--quiet"]) == 2  # the files are there: --force overwrites
    assert main([*argv, "--out", str(out), "--quiet", "--force"]) == 0


def test_starts_outside_a_funnel_the_law_needs_are_not_flown_nor_counted():
    name = "ppstsmc-robust"  # the paper's funnel: x0 = 0.2 -+ 0.95 starts outside rho0 = 0.7
    env = envelope({name: _config(name)}, (Axis("x", ("dx0",), 0.95, "m"),), points=3, mass_points=2)
    ok = env.success[name]["x"]
    assert np.isnan(ok[:, [0, 2]]).all() and np.isfinite(ok[:, 1]).all()
    rate = env.rate(name)
    assert rate == ok[:, 1].mean()
    assert markdown(env).splitlines()[2].startswith(f"| {name} | {100 * rate:.0f} % | {100 * rate:.0f} % |")
