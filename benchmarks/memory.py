"""Memory of a batch of 10,000 runs without time series: peak resident set of this process
(resource.getrusage) and peak Python allocations (tracemalloc), against the same process after one
run, in this invocation. Then the peak resident set of ``quadtrack montecarlo --runs N`` (without
--out; a study never records time series) for each N of --study-runs, each in a fresh subprocess,
as ratios to the first.

    python benchmarks/memory.py [--runs 10000] [--duration 20] [--study-runs 1000,10000,100000]

Targets: under 1 GiB for 10,000 runs; a study's peak flat in N (the chunks are
on disk and the summary reads the table a column at a time). Without time series a run keeps one
metrics row (layout.N_METRIC floats), so the batch needs little beyond its inputs; the duration
changes the time, not the memory.
"""

import argparse
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

STUDY = '[disturbance]\nkind = "seed"\n[simulation]\nduration = 0.05\n[uncertainty]\nmass_scale = [0.8, 1.2]\n'
"""The study of the --study-runs figures: short runs, since the duration changes the time, not the memory."""


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux reports KiB


def study_peak_mib(runs: int, config: Path) -> tuple:
    """(peak RSS in MiB, seconds) of ``quadtrack montecarlo`` of ``runs`` runs, in a fresh process whose
    only child is the command (RUSAGE_CHILDREN is then the command's own peak)."""
    command = [
        sys.executable,
        "-m",
        "quadtrack",
        "montecarlo",
        str(config),
        "--runs",
        str(runs),
        "--seed",
        "1",
        "--quiet",
    ]
    probe = (
        "import resource, subprocess, sys, time; t = time.perf_counter(); "
        "subprocess.run(sys.argv[1:], check=True); "
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, time.perf_counter() - t)"
    )
    out = subprocess.run([sys.executable, "-c", probe, *command], check=True, capture_output=True, text=True).stdout
    kib, seconds = out.split()
    return int(kib) / 1024, float(seconds)


def study_memory(counts) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        config = Path(tmp) / "study.toml"
        config.write_text(STUDY)
        first = None
        for n in counts:
            peak, seconds = study_peak_mib(n, config)
            first = first or peak
            print(
                f"montecarlo --runs {n:>7}: peak RSS {peak:7.1f} MiB, {peak / first:.2f} x the --runs {counts[0]} "
                f"figure ({seconds:.0f} s)"
            )


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=10_000)
    p.add_argument("--duration", type=float, default=20.0, help="seconds simulated per run (default 20)")
    p.add_argument(
        "--study-runs",
        default="1000,10000,100000",
        help="comma-separated run counts of the montecarlo figures (empty: none)",
    )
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
    print(
        f"{args.runs} runs of {args.duration:g} s without time series, drawn and simulated in {elapsed:.1f} s "
        f"({sum(result.status != 0)} diverged)"
    )
    print(f"peak RSS after one run: {base:8.1f} MiB")
    print(
        f"peak RSS after the batch: {peak:6.1f} MiB  (+{peak - base:.1f} MiB; target < 1024 MiB: "
        f"{'met' if peak < 1024 else 'NOT met'})"
    )
    print(
        f"peak Python allocations for the draws, the {len(specs)} run specifications and the batch "
        f"(tracemalloc): {py_peak / 2**20:.1f} MiB"
    )
    if args.study_runs:
        study_memory([int(n) for n in args.study_runs.split(",")])


if __name__ == "__main__":
    main()
