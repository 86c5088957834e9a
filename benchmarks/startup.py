"""Start-up costs of a run: the first run of a process with an empty compilation cache (what a newcomer
waits for after ``pip install .``), the first run of a later process (the kernel loaded from numba's
cache) and the Python overhead of one short ``quadtrack.simulate`` call, on this tree and on a baseline
revision in the same invocation.

    python benchmarks/startup.py [--controller ppstsmc] [--repeat 200] [--rounds 3] [--cold-rounds 1]
                                 [--baseline REV]

The first run is ``quadtrack.simulate(CONTROLLER)`` (the paper's vehicle, 20 s at 1 kHz) in a fresh
process; a cold round gives that process a fresh, empty ``NUMBA_CACHE_DIR``. The overhead is the median
wall time of ``--repeat`` calls of a 10-step run (0.01 s at 1 kHz), whose compiled part is a few
microseconds. Targets: a cold first run under 20 s, an overhead under 1 ms.
"""

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import baseline  # benchmarks/baseline.py, beside this script

SHORT = {"simulation": {"duration": 0.01}}
"""The short run whose wall time is the overhead: 10 control steps."""


def measure(controller: str, repeat: int) -> dict:
    """Seconds: the import, the first run (compiling or loading the kernel), and the median short run."""
    t0 = time.perf_counter()
    import quadtrack
    from quadtrack.config import Config

    imported = time.perf_counter()
    quadtrack.simulate(controller, record=False)
    first = time.perf_counter()
    short = Config.model_validate({**SHORT, "controller": {"name": controller}})
    quadtrack.simulate(short)
    overhead = baseline.timed(lambda: quadtrack.simulate(short), repeat)
    return {"import": imported - t0, "first": first - imported, "overhead": overhead}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--controller", default="ppstsmc", help="the preset flown (default ppstsmc)")
    p.add_argument("--repeat", type=int, default=200, help="short runs timed per process (default 200)")
    p.add_argument("--rounds", type=int, default=3, help="alternate warm rounds of the two trees (default 3)")
    p.add_argument("--cold-rounds", type=int, default=1, help="alternate cold-cache rounds (default 1)")
    p.add_argument("--baseline", default="HEAD", help="revision to compare with (default HEAD)")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--cold", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--warmup-only", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        if args.cold:  # before numba is imported: it reads the variable once
            os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="quadtrack-cold-cache-")
        print(json.dumps(measure(args.controller, 1 if args.warmup_only else args.repeat)))
        return
    from baseline import REPO, child, compare, report, worktree

    common = ["--controller", args.controller, "--repeat", str(args.repeat)]
    print(f"{args.controller}, the paper's vehicle; baseline {args.baseline}")
    trees = REPO / "src", worktree(args.baseline) / "src"
    cold = [tuple(child(__file__, [*common, "--cold"], src) for src in trees) for _ in range(args.cold_rounds)]
    report(cold, "first", "first run, empty cache", "s", higher_is_better=False)
    warm = compare(__file__, common, args.baseline, args.rounds)
    report(warm, "first", "first run, cached kernel", "s", higher_is_better=False)
    report(warm, "import", "import quadtrack", "s", higher_is_better=False)
    ratio = report(warm, "overhead", f"simulate() of 10 steps, median of {args.repeat}", "ms", 1e3, False)
    first = baseline.median([a["first"] for a, _ in cold])
    overhead = baseline.median([a["overhead"] for a, _ in warm])
    print(
        f"targets: a cold first run < 20 s: {'met' if first < 20 else 'NOT met'} ({first:.0f} s); overhead "
        f"< 1 ms: {'met' if overhead < 1e-3 else 'NOT met'} ({overhead * 1e3:.2f} ms, {1 / ratio:.1f} x faster)"
    )


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
