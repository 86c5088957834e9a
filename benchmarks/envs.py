"""Steps per second of the Gymnasium environments: ``TrackingEnv`` (one vehicle, one compiled call per
unit, stepped from Python) against ``TrackingVectorEnv`` (N vehicles in one compiled call), measured in
the same process, and both against real time.

    python benchmarks/envs.py [--vehicles 1,16,256] [--steps 2000] [--repeat 5]

The configuration is the paper's disturbed scenario at 1 kHz with the plant's mass and inertia drawn within
+-20 % at every reset; every vehicle holds the nominal hover thrust (the figure is the environment's cost,
not a policy's). A vehicle-step is one control period of one vehicle: 1000 vehicle-steps/s is 1 x real
time for one vehicle at dt = 1 ms. Each figure is the median of ``--repeat`` timings after a warm-up
(which loads or compiles the compiled units).
"""

import argparse
import time

import baseline  # benchmarks/baseline.py, beside this script
import numpy as np

CONFIG = {
    "disturbance": {"kind": baseline.paper_kind()},
    "uncertainty": {"mass_scale": [0.8, 1.2], "inertia_scale": [0.8, 1.2]},
}


def time_steps(env, action, steps: int, repeat: int) -> float:
    """Median seconds of ``steps`` steps of ``env`` with ``action``, after a reset and a warm-up."""
    env.reset(seed=0)
    env.step(action)
    times = []
    for _ in range(repeat):
        env.reset(seed=0)
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(action)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vehicles", default="1,16,256", help="vector sizes N, comma-separated (default 1,16,256)")
    p.add_argument("--steps", type=int, default=2000, help="steps per timing (default 2000)")
    p.add_argument("--repeat", type=int, default=5, help="timings per figure (default 5)")
    args = p.parse_args()
    from quadtrack.envs import TrackingEnv, TrackingVectorEnv

    single = TrackingEnv(CONFIG)
    hover = single.action_of(np.full(4, single.config.plant.mass * single.config.plant.gravity / 4))
    real_time = 1.0 / single.config.simulation.dt  # vehicle-steps/s of one vehicle flying in real time
    rate = args.steps / time_steps(single, hover, args.steps, args.repeat)
    print(
        f"paper's disturbed scenario, dt = {single.config.simulation.dt:g} s, mass and inertia drawn +-20 % a reset; "
        f"median of {args.repeat} x {args.steps} steps"
    )
    print(f"{'environment':28} {'vehicle-steps/s':>16} {'x single env':>13} {'x real time':>12}")
    print(f"{'TrackingEnv':28} {rate:16,.0f} {1.0:13.2f} {rate / real_time:12.1f}")
    for n in (int(v) for v in args.vehicles.split(",")):
        vector = TrackingVectorEnv(n, CONFIG)
        v_rate = n * args.steps / time_steps(vector, np.tile(hover, (n, 1)), args.steps, args.repeat)
        print(f"{f'TrackingVectorEnv N = {n}':28} {v_rate:16,.0f} {v_rate / rate:13.2f} {v_rate / real_time:12.1f}")


if __name__ == "__main__":
    main()
