"""Batch throughput of the realistic vehicle against the seed plant, in one process.

    python benchmarks/realistic_plant.py [--runs 400] [--repeat 3] [--threads 2]

The disturbed seed scenario flown by PID (the controller that completes it on every plant, so every run
lasts its 20 s) at 1 kHz control with 2 plant sub-steps per period, the plant's mass and inertia drawn
within +-20 %, on: the seed plant; the rigid body of the realistic seed vehicle (rotor lag, speed limits,
aerodynamics, sensor noise: ``scenarios.REALISTIC_PLANT``); the same with Dryden wind and a weakened rotor
(``examples/montecarlo-realistic.toml``'s plant); and the seed plant with the realistic vehicle's sensor
noise, which separates the plant's cost from the noise's. Each figure is the median of ``--repeat`` timings of one
compiled batch call; the ratios to the seed plant are measured in the same process, so the machine's load
cancels in them. Floor: 1.5 M control steps/s on 2 threads for the realistic vehicle.
"""

import argparse
import time
from dataclasses import replace

import numpy as np

FLOOR = 1.5e6


def plants() -> dict:
    from quadtrack.scenarios import REALISTIC_PLANT

    windy = {
        **REALISTIC_PLANT,
        "rotors": {"efficiency": [0.8, 1.0, 1.0, 1.0]},
        "wind": {"mean": [2.0, 0.0, 0.0], "w20": 7.7, "altitude": 10.0, "airspeed": 5.0},
    }
    return {
        "seed plant": {},
        "seed plant + the sensor noise": {"sensors": REALISTIC_PLANT["sensors"]},
        "realistic vehicle": REALISTIC_PLANT,
        "realistic + Dryden, weak rotor": windy,
    }


def specs(plant: dict, n: int):
    """``n`` runs of the disturbed seed scenario by PID on ``plant``, 2 sub-steps, mass and inertia drawn."""
    from quadtrack import layout as L
    from quadtrack.config import Config, build_spec
    from quadtrack.scenarios import scenario_config

    base = Config.model_validate({"plant": plant, "simulation": {"substeps": 2}})
    config = scenario_config("disturbed", "pid", base)
    spec = build_spec(config)
    rng = np.random.default_rng(1)
    out = []
    for i, (mass, inertia) in enumerate(rng.uniform(0.8, 1.2, size=(n, 2))):
        p = spec.plant.copy()
        p[L.P_MASS] *= mass
        p[[L.P_IX, L.P_IY, L.P_IZ]] *= inertia
        out.append(replace(spec, plant=p, seed=i + 1))
    return out, config.simulation.settings()


def main():
    import numba

    from quadtrack.simulation.run import simulate_batch

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=400, help="runs per batch (default 400)")
    p.add_argument("--repeat", type=int, default=3, help="timings per figure, the median is kept (default 3)")
    p.add_argument("--threads", type=int, default=2, help="numba threads (default 2)")
    args = p.parse_args()
    numba.set_num_threads(args.threads)
    rates, statuses = {}, {}
    for name, plant in plants().items():
        batch, settings = specs(plant, args.runs)
        simulate_batch(batch[:2], settings)  # load or compile the kernel
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            result = simulate_batch(batch, settings)
            times.append(time.perf_counter() - t0)
        rates[name] = settings.n_steps * args.runs / float(np.median(times))
        statuses[name] = sorted({result.status_name(i) for i in range(args.runs)})
    seed = rates["seed plant"]
    print(f"{args.runs} runs x 20 s at 1 kHz, 2 plant sub-steps, {args.threads} threads:")
    for name, rate in rates.items():
        realistic = name.startswith("realistic")
        floor = f" (floor 1.5 M: {'met' if rate >= FLOOR else 'NOT met'})" if realistic else ""
        print(
            f"  {name:32s} {rate / 1e6:6.2f} M control steps/s, {rate / seed:5.2f} x the seed plant, "
            f"statuses {', '.join(statuses[name])}{floor}"
        )


if __name__ == "__main__":
    main()
