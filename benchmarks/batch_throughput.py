"""Batch throughput: N seed-scenario runs of 20 s at 1 kHz in one compiled call on 1 and on 2 threads,
against a loop of single runs, on this tree and on a baseline revision in the same invocation.

    python benchmarks/batch_throughput.py [--runs 1000] [--loop-runs 100] [--repeat 3] [--rounds 3]
                                          [--baseline REV]

The runs are the paper's disturbed scenario flown by ppstsmc with the plant's mass and inertia drawn
within +-20 % (a mismatch study: the controller's belief stays nominal). Each figure is the median of
``--repeat`` timings in a child process; the two trees run alternately for ``--rounds`` rounds, and the
ratio this tree / baseline is printed per round (the machine's drift cancels in a ratio). Targets: at
least 3 M controller steps/s on 2 threads, 1.8 x one thread, and a change to the core at least 0.95 x
the baseline. Reference point: RotorPy's batched engine, about 32,000 vehicle-steps/s on this kind of
machine.
"""

import argparse
import json
from dataclasses import replace

import baseline  # benchmarks/baseline.py, beside this script
import numpy as np

ROTORPY_STEPS_PER_S = 32_000


def runs(n: int):
    """``n`` run specs of the paper's disturbed scenario with the plant's mass and inertia scaled by draws
    in [0.8, 1.2] (seeded), and their simulation settings (only API every revision has)."""
    from quadtrack.config import build_spec

    L = baseline.layout()
    scenario_config = baseline.paper().scenario_config

    config = scenario_config("disturbed")
    spec = build_spec(config)
    rng = np.random.default_rng(1)
    specs = []
    for mass, inertia in rng.uniform(0.8, 1.2, size=(n, 2)):
        plant = spec.plant.copy()
        plant[L.P_MASS] *= mass
        plant[[L.P_IX, L.P_IY, L.P_IZ]] *= inertia
        specs.append(replace(spec, plant=plant))
    return specs, config.simulation.settings()


def measure(n: int, loop_runs: int, repeat: int) -> dict:
    """Control steps per second: a loop of single runs on one thread, the batch on 1 and 2 threads."""
    import numba

    from quadtrack.simulation.run import simulate, simulate_batch

    specs, settings = runs(n)
    simulate_batch(specs[:2], settings)  # load or compile the kernel
    numba.set_num_threads(1)
    loop = baseline.timed(lambda: [simulate(s, settings, record=False) for s in specs[:loop_runs]], repeat)
    rates = {"loop": settings.n_steps * loop_runs / loop}
    for threads in (1, 2):
        numba.set_num_threads(threads)
        rates[f"batch{threads}"] = (
            settings.n_steps * n / baseline.timed(lambda: simulate_batch(specs, settings), repeat)
        )
    return rates


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=1000, help="runs per batch (default 1000)")
    p.add_argument("--loop-runs", type=int, default=100, help="single runs in the loop baseline (default 100)")
    p.add_argument("--repeat", type=int, default=3, help="timings per figure, the median is kept (default 3)")
    p.add_argument("--rounds", type=int, default=3, help="alternate rounds of the two trees (default 3)")
    p.add_argument("--baseline", default="HEAD", help="revision to compare with (default HEAD)")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--warmup-only", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        print(json.dumps(measure(2, 1, 1) if args.warmup_only else measure(args.runs, args.loop_runs, args.repeat)))
        return
    from baseline import compare, report

    pairs = compare(
        __file__,
        ["--runs", str(args.runs), "--loop-runs", str(args.loop_runs), "--repeat", str(args.repeat)],
        args.baseline,
        args.rounds,
    )
    print(
        f"{args.runs} runs of 20 s at 1 kHz per batch, baseline {args.baseline}, {args.rounds} rounds, "
        f"each figure the median of {args.repeat}"
    )
    ratio = report(pairs, "batch2", "batch, 2 threads", "M steps/s", 1e-6)
    report(pairs, "batch1", "batch, 1 thread ", "M steps/s", 1e-6)
    report(pairs, "loop", "loop of single runs, 1 thread", "M steps/s", 1e-6)
    here = pairs[len(pairs) // 2][0]
    print(
        f"this tree: 2 threads / 1 thread {here['batch2'] / here['batch1']:.2f} x (target >= 1.8); batch / "
        f"loop {here['batch2'] / here['loop']:.2f} x; vs RotorPy batched ({ROTORPY_STEPS_PER_S:,} "
        f"vehicle-steps/s) {here['batch2'] / ROTORPY_STEPS_PER_S:.0f} x"
    )
    print(
        f"targets: >= 3 M steps/s on 2 threads: {'met' if here['batch2'] >= 3e6 else 'NOT met'}; "
        f">= 0.95 x the baseline: {'met' if ratio >= 0.95 else 'NOT met'}"
    )


if __name__ == "__main__":
    main()
