"""The same measurement on this tree and on an earlier revision, in one invocation.

A benchmark that imports this module runs its measurement in child processes, alternately on this
tree's sources and on a git worktree of the baseline revision (``--baseline REV``, default HEAD: the
committed tree against the working tree), and prints both figures with their ratio per round and the
median ratio. The measurement code must therefore use only the API both revisions have.
"""

import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def worktree(rev: str) -> Path:
    """A detached git worktree of ``rev`` in a temporary folder, removed at exit."""
    folder = Path(tempfile.mkdtemp(prefix="quadtrack-baseline-"))
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(folder), rev], check=True)

    def remove():
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(folder)], check=False)
        shutil.rmtree(folder, ignore_errors=True)

    atexit.register(remove)
    return folder


def child(script: str, args: list, src: Path, env=None) -> dict:
    """Run ``script --child ARGS`` with ``src`` first on the path; returns the JSON of its last line."""
    env = {**os.environ, **(env or {}), "PYTHONPATH": str(src)}
    out = subprocess.run(
        [sys.executable, script, "--child", *args], env=env, check=True, capture_output=True, text=True
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def compare(script: str, args: list, baseline: str, rounds: int) -> list:
    """[(this tree's result, the baseline's result)] for ``rounds`` rounds, the two run alternately."""
    base = worktree(baseline) / "src"
    here = REPO / "src"
    child(script, args + ["--warmup-only"], base)  # compile (or load) both kernels before timing
    child(script, args + ["--warmup-only"], here)
    pairs = []
    for i in range(rounds):
        order = (here, base) if i % 2 == 0 else (base, here)
        results = {src: child(script, args, src) for src in order}
        pairs.append((results[here], results[base]))
    return pairs


def timed(f, repeat: int) -> float:
    """Median wall-clock seconds of ``repeat`` calls of f."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return median(times)


def median(values):
    values = sorted(values)
    n = len(values)
    return values[n // 2] if n % 2 else 0.5 * (values[n // 2 - 1] + values[n // 2])


def report(pairs, key: str, label: str, unit: str, scale: float = 1.0, higher_is_better: bool = True):
    """Print one figure of every round for both trees, and the ratio this tree / baseline."""
    ratios = [a[key] / b[key] for a, b in pairs]
    here = median([a[key] for a, _ in pairs]) * scale
    base = median([b[key] for _, b in pairs]) * scale
    better = "higher" if higher_is_better else "lower"
    print(
        f"{label}: this tree {here:.3g} {unit}, baseline {base:.3g} {unit}; ratio this/baseline median "
        f"{median(ratios):.3f} (rounds: {', '.join(f'{r:.3f}' for r in ratios)}; {better} is better)"
    )
    return median(ratios)


def paper():
    """The module of the paper's scenarios in the revision being measured (``quadtrack.studies.paper``, or
    ``quadtrack.scenarios`` in a revision laid out before the layers)."""
    try:
        from quadtrack.studies import paper as module
    except ImportError:
        from quadtrack import scenarios as module  # type: ignore[no-redef]
    return module


def layout():
    """The revision's ``layout`` module (``quadtrack.core.layout``, or the older ``quadtrack.layout``)."""
    try:
        from quadtrack.core import layout as module
    except ImportError:
        from quadtrack import layout as module  # type: ignore[no-redef]
    return module


def paper_kind() -> str:
    """The revision's name of the paper's plant, reference and disturbance: "paper", or the older "seed"."""
    import importlib.util

    return "paper" if importlib.util.find_spec("quadtrack.config.renamed") else "seed"
