"""One 20 s seed run at 1 kHz, compiled, on this tree and on a baseline revision in the same invocation,
and this tree's run as plain Python (NUMBA_DISABLE_JIT=1).

    python benchmarks/single_run.py [--repeat 21] [--rounds 3] [--plain-repeat 1] [--baseline REV]
                                    [--controller ppstsmc]

Targets: at most 15 ms a run (median), at least 50x the plain-Python run, and a change to the core at
least 0.95 x the baseline's speed. The compiled figure is one thread (numba.set_num_threads(1)) and
thread CPU time (time.thread_time), which other processes on the machine disturb less than wall time.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import baseline  # benchmarks/baseline.py, beside this script
import numpy as np


def seed_run(controller: str = "ppstsmc"):
    from quadtrack.config import build_spec

    scenario_config = baseline.paper().scenario_config

    config = scenario_config("disturbed", controller)
    return build_spec(config), config.simulation.settings()


def time_runs(repeat: int, controller: str, clock=time.thread_time) -> list:
    """Seconds of ``repeat`` runs after one warm-up run (which loads or compiles the kernel)."""
    import numba

    from quadtrack.simulation.run import simulate

    numba.set_num_threads(1)
    spec, settings = seed_run(controller)
    simulate(spec, settings, record=False)
    times = []
    for _ in range(repeat):
        t0 = clock()
        simulate(spec, settings, record=False)
        times.append(clock() - t0)
    return times


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=21, help="compiled runs timed per round (default 21)")
    p.add_argument("--rounds", type=int, default=3, help="alternate rounds of the two trees (default 3)")
    p.add_argument("--plain-repeat", type=int, default=1, help="plain-Python runs timed (default 1)")
    p.add_argument("--baseline", default="HEAD", help="revision to compare with (default HEAD)")
    p.add_argument("--controller", default="ppstsmc", help="the preset that flies the run (default ppstsmc)")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--warmup-only", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--plain", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        repeat = 1 if args.warmup_only else (args.plain_repeat if args.plain else args.repeat)
        times = time_runs(repeat, args.controller)
        print(json.dumps({"median": float(np.median(times))}))
        return
    from baseline import REPO, child, compare, report

    timed = ["--repeat", str(args.repeat), "--controller", args.controller]
    pairs = compare(__file__, timed, args.baseline, args.rounds)
    plain = child(
        __file__,
        ["--plain", "--plain-repeat", str(args.plain_repeat), "--controller", args.controller],
        REPO / "src",
        env={"NUMBA_DISABLE_JIT": "1"},
    )["median"]
    steps = seed_run()[1].n_steps
    print(
        f"one 20 s seed run (disturbed scenario, {args.controller}) at 1 kHz: {steps} control steps, 1 thread, "
        f"median of {args.repeat} per round, baseline {args.baseline}"
    )
    ratio = report(pairs, "median", "compiled run", "ms", 1e3, higher_is_better=False)
    here = float(np.median([a["median"] for a, _ in pairs]))
    print(f"this tree: {steps / here / 1e6:.2f} M steps/s; plain Python {plain:.2f} s, so {plain / here:.0f} x")
    print(
        f"targets: median <= 15 ms: {'met' if here <= 0.015 else 'NOT met'}; >= 50 x plain Python: "
        f"{'met' if plain / here >= 50 else 'NOT met'}; speed >= 0.95 x the baseline (time ratio <= 1.053): "
        f"{'met' if ratio <= 1 / 0.95 else 'NOT met'}"
    )


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
