"""Batch throughput: N seed-scenario runs of 20 s at 1 kHz in one compiled call on 1 and on 2 threads,
against a loop of single runs, all in this invocation.

    python benchmarks/batch_throughput.py [--runs 1000] [--loop-runs 100] [--repeat 3]

The runs are the disturbed seed scenario flown by ppstsmc with the plant's mass and inertia drawn
within +-20 % (the Monte-Carlo study of the README). Targets (issue 5): at least 3 M controller steps/s
on 2 threads (1,000 runs in under 7 s) and at least 1.8 x the single-thread figure. Reference points:
RotorPy's batched engine, about 32,000 vehicle-steps/s on this kind of machine; a compiled prototype
of the seed's loop, 3.5 M steps/s on 2 threads. Quote figures measured with the machine otherwise idle.
"""

import argparse
import time

import numba
import numpy as np

ROTORPY_STEPS_PER_S = 32_000


def runs(n: int):
    from quadtrack.montecarlo import Plan, StudyConfig, draw, perturbed

    study = StudyConfig.model_validate({"disturbance": {"kind": "seed"},
                                        "uncertainty": {"mass_scale": [0.8, 1.2], "inertia_scale": [0.8, 1.2]}})
    plan = Plan({"ppstsmc": study.nominal()}, study.uncertainty, n, seed=1)
    spec, draws = plan.specs()["ppstsmc"], draw(plan.uncertainty, plan.seed, range(n))
    return [perturbed(spec, draws, j, plan.uncertainty.sigma()) for j in range(n)], plan.settings


def timed(f, repeat: int) -> float:
    """Median wall-clock seconds of ``repeat`` calls of f."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main():
    from quadtrack.simulation.run import simulate, simulate_batch

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=1000, help="runs per batch (default 1000)")
    p.add_argument("--loop-runs", type=int, default=100, help="single runs in the loop baseline (default 100)")
    p.add_argument("--repeat", type=int, default=3, help="timings per figure, the median is kept (default 3)")
    args = p.parse_args()
    specs, settings = runs(args.runs)
    steps = settings.n_steps * args.runs
    simulate_batch(specs[:2], settings)  # load or compile the kernel

    numba.set_num_threads(1)
    loop = timed(lambda: [simulate(s, settings, record=False) for s in specs[: args.loop_runs]], args.repeat)
    loop_rate = settings.n_steps * args.loop_runs / loop
    rates = {}
    for threads in (1, 2):
        numba.set_num_threads(threads)
        rates[threads] = steps / timed(lambda: simulate_batch(specs, settings), args.repeat)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)

    print(f"{args.runs} runs of {settings.duration:g} s at {1 / settings.dt:g} Hz ({steps / 1e6:g} M control "
          f"steps), median of {args.repeat}")
    print(f"loop of {args.loop_runs} single runs, 1 thread: {loop_rate / 1e6:6.2f} M steps/s "
          f"({1e3 * loop / args.loop_runs:.2f} ms a run)")
    for threads, rate in rates.items():
        print(f"batch, {threads} thread{'s' if threads > 1 else ' '}:               {rate / 1e6:6.2f} M steps/s "
              f"({steps / rate:.2f} s for the batch)")
    print(f"ratios: 2 threads / 1 thread {rates[2] / rates[1]:.2f} x (target >= 1.8); batch (2 threads) / loop "
          f"{rates[2] / loop_rate:.2f} x; vs RotorPy batched ({ROTORPY_STEPS_PER_S:,} vehicle-steps/s) "
          f"{rates[2] / ROTORPY_STEPS_PER_S:.0f} x")
    print(f"target >= 3 M steps/s on 2 threads: {'met' if rates[2] >= 3e6 else 'NOT met'}; "
          f">= 1.8 x one thread: {'met' if rates[2] / rates[1] >= 1.8 else 'NOT met'}")


if __name__ == "__main__":
    main()
