"""Vehicle-steps per second beside a peer simulator: crazyflow (JAX) and quadtrack on the same cores, the
same number of vehicles and the same simulated time, in one invocation.

    python benchmarks/peers.py [--vehicles 1000 10000] [--seconds 2] [--repeat 3]
                               [--crazyflow-python PATH]

crazyflow runs in a child process of the Python given (default: this one; crazyflow is not a dependency
of quadtrack: ``pip install crazyflow`` in an environment of its own and pass its ``python``), with
``XLA_FLAGS=--xla_force_host_platform_device_count=<cores>`` and its worlds sharded over those devices:
its defaults otherwise (float32, 500 Hz dynamics, the Mellinger state controller at 100 Hz, no observer,
no metrics), with its Euler step and with RK4, every vehicle asked to hover 0.5 m up. quadtrack flies the
paper's vehicle and disturbed scenario (float64, RK4, 1 kHz, the controller's observer, every metric and
the funnel monitor) with PID and with ``ppstsmc``, as one batch on every core. A figure is the median of
``--repeat`` timed calls after one untimed call (crazyflow's compilation, quadtrack's kernel load);
vehicle-steps/s = vehicles x simulation steps / wall time. Without crazyflow the script says so and
prints quadtrack's figures alone.
"""

import argparse
import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import baseline  # benchmarks/baseline.py, beside this script
import numpy as np


def _median_time(call, repeat: int) -> float:
    call()  # untimed: crazyflow's compilation, quadtrack's kernel load
    return baseline.timed(call, repeat)


def crazyflow_rate(vehicles: int, seconds: float, integrator: str, repeat: int) -> float:
    """crazyflow's vehicle-steps/s (in a child whose XLA_FLAGS give one CPU device per core)."""
    import jax
    from crazyflow.sim import Sim
    from crazyflow.sim.sharding import world_mesh

    devices = jax.devices("cpu")
    mesh = world_mesh(devices) if len(devices) > 1 and vehicles % len(devices) == 0 else None
    sim = Sim(n_worlds=vehicles, control="state", integrator=integrator, mesh=mesh)
    steps = int(round(seconds * sim.freq))
    target = np.zeros((vehicles, 1, 16), dtype=np.float32)
    target[..., 2] = 0.5

    def flight():
        sim.reset()
        sim.state_control(target)
        sim.step(steps)
        jax.block_until_ready(sim.data.states.pos)

    return vehicles * steps / _median_time(flight, repeat)


def quadtrack_rate(vehicles: int, seconds: float, controller: str, repeat: int) -> float:
    """quadtrack's vehicle-steps/s: ``vehicles`` runs of the disturbed scenario as one batch."""
    from quadtrack.config import build_spec
    from quadtrack.simulation.run import simulate_batch
    from quadtrack.studies.paper import scenario_config

    config = scenario_config("disturbed", controller)
    settings = replace(config.simulation.settings(), duration=seconds)
    specs = [build_spec(config)] * vehicles
    return vehicles * settings.n_steps / _median_time(lambda: simulate_batch(specs, settings), repeat)


def _crazyflow_child(python: str, vehicles: int, seconds: float, integrator: str, repeat: int) -> float | None:
    """crazyflow's rate from a child of ``python``, or None when crazyflow does not import there."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    env = {**os.environ, "XLA_FLAGS": f"--xla_force_host_platform_device_count={cores}", "JAX_PLATFORMS": "cpu"}
    args = [python, __file__, "--child", integrator, str(vehicles), str(seconds), str(repeat)]
    done = subprocess.run(args, env=env, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        if "ModuleNotFoundError" not in done.stderr:
            raise RuntimeError(f"crazyflow's child failed:\n{done.stderr[-2000:]}")
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])["rate"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vehicles", type=int, nargs="+", default=[1000, 10000], help="vehicles (default 1000 10000)")
    p.add_argument("--seconds", type=float, default=2.0, help="simulated time per flight (default 2)")
    p.add_argument("--repeat", type=int, default=3, help="timed flights per figure (default 3)")
    p.add_argument("--crazyflow-python", default=sys.executable, help="a Python with crazyflow (default: this)")
    p.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        integrator, vehicles, seconds, repeat = args.child
        print(json.dumps({"rate": crazyflow_rate(int(vehicles), float(seconds), integrator, int(repeat))}))
        return
    print(f"vehicle-steps/s (M), {args.seconds:g} s flights, median of {args.repeat}")
    for n in args.vehicles:
        ours = {c: quadtrack_rate(n, args.seconds, c, args.repeat) for c in ("pid", "ppstsmc")}
        peers = {i: _crazyflow_child(args.crazyflow_python, n, args.seconds, i, args.repeat) for i in ("euler", "rk4")}
        line = ", ".join(f"quadtrack {c} {r / 1e6:.2f}" for c, r in ours.items())
        if peers["euler"] is None:
            print(f"{n} vehicles: {line}; crazyflow is not installed for {args.crazyflow_python}: no comparison")
            continue
        line += ", " + ", ".join(f"crazyflow {i} {r / 1e6:.2f}" for i, r in peers.items())
        ratios = ", ".join(f"{c}/crazyflow {i} {ours[c] / peers[i]:.2f}x" for c in ours for i in peers)
        print(f"{n} vehicles: {line}; ratios {ratios}")


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
