"""quadtrack from Python: a configuration, a run, its table and files, and the controller stepped by hand.

    python examples/python_api.py [OUT_FOLDER]

1. ``load_config`` takes a dict of sections (or a TOML path, or a preset's name); ``simulate`` runs it in
   the compiled kernel and returns a ``Run`` with metrics, series, ``to_pandas()``, ``save()``, ``plot()``.
2. ``simulate_many`` runs several configurations as one parallel batch.
3. ``Controller``, ``Plant`` and ``Reference`` are the same compiled units stepped one control period at
   a time from Python; the loop below reproduces ``simulate`` bit for bit.
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import quadtrack


def main(out: Path):
    sections = {"disturbance": {"kind": "paper"}, "simulation": {"duration": 5.0}}
    config = quadtrack.load_config(sections)
    run = quadtrack.simulate(config)
    print(
        f"ppstsmc, the paper's disturbed scenario, 5 s: {run.status}; "
        f"mean |e_z| = {run.metrics['mean_abs_error']['z']:.4f} m"
    )
    frame = run.to_pandas()
    print(f"series: {frame.shape[0]} samples x {frame.shape[1]} columns; z at t = 1 s: {frame.loc[1.0, 'z']:.4f} m")
    print("saved:", ", ".join(p.name for p in run.save(out / "ppstsmc", kinds=("npz", "csv"), force=True)))

    runs = quadtrack.simulate_many([{**sections, "controller": {"name": name}} for name in ("eerl", "pid", "se3")])
    for r in runs:
        print(f"{r.controller:8} {r.status}: mean |e_x| = {r.metrics['mean_abs_error']['x']:.4f} m")

    # the same run, stepped by hand: plant, reference and controller of the configuration
    plant, reference, controller = quadtrack.Plant(config), quadtrack.Reference(config), quadtrack.Controller(config)
    measurement = plant.reset()
    controller.reset(measurement, t=0.0)
    z = [measurement[2]]
    for _ in range(round(config.simulation.duration / config.simulation.dt)):
        thrusts = controller.step(plant.t, measurement, reference(plant.t))
        measurement = plant.step(thrusts)
        z.append(measurement[2])
    same = np.array_equal(np.array(z), run.series["z"])
    print(f"stepped by hand: z equal to simulate's bit for bit: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="quadtrack-"))
    sys.exit(main(folder))
