"""One 20 s seed run at 1 kHz, compiled against the same run as plain Python (NUMBA_DISABLE_JIT=1, in a
subprocess of this invocation).

    python benchmarks/single_run.py [--repeat 21] [--plain-repeat 1]

Targets: at most 30 ms a run (median; issue 2) and 15 ms (issue 5), at least 50x the plain-Python run.
The compiled figure is one thread (numba.set_num_threads(1)): a single run uses one core anyway.
"""

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np


def seed_run():
    from quadtrack.config import build_spec
    from quadtrack.scenarios import scenario_config

    config = scenario_config("disturbed")
    return build_spec(config), config.simulation.settings()


def time_runs(repeat: int) -> list:
    """Wall-clock seconds of ``repeat`` runs after one warm-up run (which loads or compiles the kernel)."""
    from quadtrack.simulation.run import simulate

    spec, settings = seed_run()
    simulate(spec, settings, record=False)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        simulate(spec, settings, record=False)
        times.append(time.perf_counter() - t0)
    return times


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=21, help="compiled runs timed (default 21)")
    p.add_argument("--plain-repeat", type=int, default=1, help="plain-Python runs timed (default 1)")
    p.add_argument("--plain-child", type=int, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.plain_child:  # the subprocess: plain Python, report the times as JSON
        print(json.dumps(time_runs(args.plain_child)))
        return
    import numba

    numba.set_num_threads(1)
    compiled = np.array(time_runs(args.repeat))
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run([sys.executable, __file__, "--plain-child", str(args.plain_repeat)], env=env,
                         check=True, capture_output=True, text=True).stdout
    plain = np.array(json.loads(out.strip().splitlines()[-1]))
    med, med_plain = np.median(compiled), np.median(plain)
    steps = seed_run()[1].n_steps
    print(f"one 20 s seed run (disturbed scenario, ppstsmc) at 1 kHz: {steps} control steps")
    print(f"compiled     median {1e3 * med:7.2f} ms  (min {1e3 * compiled.min():.2f}, max "
          f"{1e3 * compiled.max():.2f}, {len(compiled)} runs, 1 thread)  {steps / med / 1e6:.2f} M steps/s")
    print(f"plain Python median {med_plain:7.2f} s   ({len(plain)} run{'s' if len(plain) > 1 else ''})")
    print(f"speed-up     {med_plain / med:7.0f} x   (target >= 50 x)")
    print(f"targets: median <= 30 ms (issue 2): {'met' if med <= 0.030 else 'NOT met'}; "
          f"<= 15 ms (issue 5): {'met' if med <= 0.015 else 'NOT met'}; "
          f">= 50 x: {'met' if med_plain / med >= 50 else 'NOT met'}")


if __name__ == "__main__":
    main()
