"""Memory of a batch of 10,000 runs without time series: peak resident set of this process
(resource.getrusage) and peak Python allocations (tracemalloc), against the same process after one
run, in this invocation.

    python benchmarks/memory.py [--runs 10000] [--duration 20]

Target (issue 5): under 1 GiB for 10,000 runs. Without time series a run keeps one metrics row
(layout.N_METRIC floats), so the batch needs little beyond its inputs; the duration changes the time,
not the memory.
"""

import argparse
import resource
import time
import tracemalloc


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux reports KiB


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=10_000)
    p.add_argument("--duration", type=float, default=20.0, help="seconds simulated per run (default 20)")
    args = p.parse_args()
    from batch_throughput import runs

    from quadtrack.simulation.run import SimSettings, simulate_batch

    settings = SimSettings(duration=args.duration)
    simulate_batch(runs(1)[0], settings)  # load the kernel: the baseline is a process that has run once
    base = peak_rss_mib()
    tracemalloc.start()
    t0 = time.perf_counter()
    specs, _ = runs(args.runs)
    result = simulate_batch(specs, settings, record=())
    elapsed = time.perf_counter() - t0
    _, py_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    peak = peak_rss_mib()
    print(f"{args.runs} runs of {args.duration:g} s without time series, drawn and simulated in {elapsed:.1f} s "
          f"({sum(result.status != 0)} diverged)")
    print(f"peak RSS after one run: {base:8.1f} MiB")
    print(f"peak RSS after the batch: {peak:6.1f} MiB  (+{peak - base:.1f} MiB; target < 1024 MiB: "
          f"{'met' if peak < 1024 else 'NOT met'})")
    print(f"peak Python allocations for the draws, the {len(specs)} run specifications and the batch "
          f"(tracemalloc): {py_peak / 2**20:.1f} MiB")


if __name__ == "__main__":
    main()
