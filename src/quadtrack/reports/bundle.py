"""A results folder: saved runs, figures, tables, results.json and the HTML and Markdown report.

Layout (every path relative to the folder)::

    results.json                      metrics, settings, definitions, version
    tables.md                         the tables of every scenario
    report.html, report.md            the report (``report.py``)
    figures/<scenario>/<name>.png     the figures of ``figures.plan`` (and .svg on request)
    runs/<scenario>/<controller>.npz  the saved runs (``results/saved.py``), decimated unless asked, with .csv and
                                      .mat on request

``write`` fills a folder that the caller stages with ``staged(path, force)``, so a failed command
leaves nothing half-written and an existing result is not overwritten without ``force``.

The figures are drawn from the saved ``.npz`` files, so what ``quadtrack plot`` draws from the same
files is the same figure, byte for byte. The commands draw them in ``cpus()`` worker processes; a
library call draws in the calling process unless given ``workers`` (worker processes are started
by spawning, which re-imports the calling script: it needs an ``if __name__ == "__main__"`` guard).
"""

import ctypes
import multiprocessing
import os
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import nullcontext
from functools import lru_cache
from pathlib import Path

from ..results import saved
from ..results.output import atomic_folder, write_json, write_text
from ..simulation.metrics import DEFINITIONS
from . import figures, report
from .tables import CLAIM_NOTE, markdown_claims, markdown_table, study_claims

ENTRIES = ("results.json", "tables.md", "report.html", "report.md", "figures", "runs")
"""Top-level names a results folder holds."""
FIGURE_ENTRIES = ("figures",)
"""What ``quadtrack plot`` writes."""


def staged(path, force: bool, entries=ENTRIES):
    """The staging folder of ``path`` (``output.atomic_folder``), or None when ``path`` is None.
    Entering it checks that ``path`` holds none of ``entries`` unless ``force``."""
    return nullcontext(None) if path is None else atomic_folder(path, entries, force)


def recorded(study, points: int | None = saved.SAVED_POINTS) -> dict:
    """{scenario: [saved.RecordedRun]} of a recorded study, controllers in the study's order, each
    decimated to about ``points`` samples (None: the full series; ``saved.from_run``)."""
    return {s: [saved.from_run(s, c, o, points) for c, o in ctrls.items()] for s, ctrls in study.runs.items()}


def figure_count(runs: dict) -> int:
    """How many figures ``draw`` draws (and calls ``step`` for)."""
    return sum(len(figures.plan(group)) for group in runs.values())


def steps(runs: dict) -> int:
    """How many times ``write`` calls ``step``: each saved run, each figure, the report."""
    return sum(map(len, runs.values())) + figure_count(runs) + 1


def cpus() -> int:
    """CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def draw(folder, runs: dict, files: dict, step=None, workers: int = 1, formats=figures.DEFAULT_FORMATS) -> dict:
    """Every figure of each scenario's runs into ``folder/figures/<scenario>``, as ``formats``, in
    ``workers`` processes (1: in this one).

    runs: {scenario: [saved.RecordedRun]}; files: {scenario: [path of each run's .npz]}, the same
    order, which the figures are drawn from. Returns {scenario: [(name, caption, [paths relative to
    folder])]} in the order of ``figures.plan``."""
    folder = Path(folder)
    jobs = [
        (s, name, caption, tuple(map(str, files[s])), folder / "figures" / s / name)
        for s, group in runs.items()
        for name, caption, _ in figures.plan(group)
    ]
    done = {}
    workers = min(workers, len(jobs))
    if workers > 1:
        pool = ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("spawn"), initializer=_worker_start, initargs=(os.getpid(),)
        )
        try:  # Ctrl-C reaches the main process only: it cancels what has not started and waits for the rest
            futures = {pool.submit(_draw, job[3], job[1], job[4], formats): job for job in jobs}
            for future in as_completed(futures):
                job = futures[future]
                done[job[4]] = future.result()
                if step is not None:
                    step(f"figure {job[0]}/{job[1]}")
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    else:
        for job in jobs:
            if step is not None:
                step(f"figure {job[0]}/{job[1]}")
            done[job[4]] = _draw(job[3], job[1], job[4], formats)
        _load.cache_clear()
    drawn: dict = {s: [] for s in runs}
    for s, name, caption, _, stem in jobs:
        drawn[s].append((name, caption, [p.relative_to(folder) for p in done[stem]]))
    return drawn


PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal a Linux process gets when its parent dies."""


def _worker_start(parent: int) -> None:
    """Start of a drawing worker: Ctrl-C (sent to the whole process group) is the main process's to
    handle, and the worker dies with the main process even when that is killed outright (Linux), so
    no worker outlives the command holding its pipes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the pool's own shutdown still ends the workers
        return
    if os.getppid() != parent:  # the main process died before prctl took effect
        os._exit(1)


@lru_cache(maxsize=16)  # a scenario's runs: the figures of a scenario are drawn one after the other
def _load(path: str):
    return saved.load(path)


def _draw(paths, name, stem, formats=figures.DEFAULT_FORMATS) -> list:
    """Draw figure ``name`` of the runs saved at ``paths`` and save it at ``stem`` as ``formats`` (in a
    worker)."""
    runs = [_load(p) for p in paths]
    build = next(b for n, _, b in figures.plan(runs) if n == name)
    return figures.save(build(), stem, formats=formats)


def write(
    folder,
    runs: dict,
    results: dict,
    title: str,
    command: str,
    paper_tables: bool,
    exports=(),
    step=None,
    workers: int = 1,
    formats=figures.DEFAULT_FORMATS,
) -> None:
    """Fill ``folder`` (see the module docstring).

    runs: {scenario: [saved.RecordedRun]}, in the order to show them; results: the JSON of the
    command (with "settings"); paper_tables: show the paper's published figures beside ours; exports:
    "csv", "mat" to save each run in those formats too (a 20 s run at 1 kHz is about 7 MB as .npz
    or .mat and 23 MB as CSV, so they are not written by default); workers: processes that draw the
    figures (``draw``); formats: the figures' files (``figures.FORMATS``)."""
    folder = Path(folder)
    tick = step or (lambda description: None)
    stored: dict = {}
    for s, group in runs.items():
        for r in group:
            tick(f"saving run {s}/{r.controller}")
            stored.setdefault(s, {})[r.controller] = saved.save(
                r, folder / "runs" / s / r.controller, ("npz", *exports)
            )
    files = {s: [stored[s][r.controller][0] for r in group] for s, group in runs.items()}
    drawn = draw(folder, runs, files, tick, workers, formats)
    tick("writing the report")
    write_json(folder / "results.json", results)
    metrics = {s: {r.controller: r.metadata["metrics"] for r in group} for s, group in runs.items()}
    tables = [f"## {s}\n\n{markdown_table(s if paper_tables else '', m)}" for s, m in metrics.items()]
    claims = study_claims(metrics) if paper_tables else {}
    if claims:
        tables.insert(0, f"## The paper's claim\n\n{CLAIM_NOTE}\n\n{markdown_claims(claims)}")
    definitions = "\n".join(f"- **{k}**: {v}" for k, v in DEFINITIONS.items())
    write_text(
        folder / "tables.md", f"# {title}: tables\n\n" + "\n\n".join(tables) + f"\n\n## Definitions\n\n{definitions}\n"
    )
    scenarios = {
        s: {
            "results": metrics[s],
            "figures": drawn[s],
            "runs": {c: [p.relative_to(folder) for p in ps] for c, ps in stored[s].items()},
        }
        for s in runs
    }
    blocks = report.contents(title, command, scenarios, results["settings"], paper_tables, claims)
    write_text(folder / "report.html", report.html(blocks, folder))
    write_text(folder / "report.md", report.markdown(blocks))
