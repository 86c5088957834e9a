"""Running a study: chunk by chunk, in this process on numba's threads or on a Dask cluster, each
finished chunk kept in the study's folder (a temporary one without ``out``), so the memory does not
grow with the number of runs and an interrupted study resumes where it stopped."""

import tempfile
from itertools import islice
from pathlib import Path

import numpy as np

from ..simulation.run import SimSettings, simulate_batch
from .draws import draw, perturbed
from .plan import Chunks, Plan
from .rows import chunk_rows
from .storage import Folder, check_space
from .summary import summarize

SCHEDULER_TIMEOUT = "10s"
"""How long to try to reach a Dask scheduler before giving up."""
DASK_MISSING = "--scheduler needs dask.distributed, which is not installed: pip install 'quadtrack[distributed]'"
IN_FLIGHT = 2
"""Chunks submitted to a Dask cluster per worker thread at a time: enough to keep it busy, few enough
that the draws and results waiting in this process stay bounded."""


def simulate_chunk(specs: dict, draws: dict, sigma: np.ndarray, settings: SimSettings, plants: dict):
    """Simulate the runs of one chunk for every controller: ``specs`` are the nominal RunSpecs by
    controller, ``plants`` their plant sections, ``draws`` the chunk's draws. Returns (metrics, status),
    controller-major."""
    n = len(draws["noise_seed"])
    batch = [perturbed(specs[c], draws, j, sigma, plants[c]) for c in specs for j in range(n)]
    result = simulate_batch(batch, settings)
    return result.metrics, result.status


def run_study(
    plan: Plan,
    chunk_size: int | None = None,
    out=None,
    resume: bool = False,
    force: bool = False,
    scheduler: str | None = None,
    on_chunk=None,
) -> dict:
    """Simulate ``plan`` chunk by chunk and return its summary.

    Each finished chunk is written at once (atomically) into the study's folder, ``out`` or a temporary
    one, so the memory does not grow with the number of runs; ``resume`` continues an interrupted
    study with the chunks already there (each verified first), so it ends with the same table.

    Parameters
    ----------
    plan : Plan
        The study.
    chunk_size : int, optional
        Runs per chunk (default ``DEFAULT_CHUNK_SIZE``, or the resumed study's).
    out : path, optional
        The study's folder; when every chunk is done it gets runs.parquet, runs.csv and summary.json
        (``storage.read_rows`` reads the table back). Without it nothing is kept.
    resume, force : bool
        Continue the study in ``out``; start over in an ``out`` that holds a study.
    scheduler : str, optional
        Address of a Dask distributed scheduler to run the chunks on, else this process's threads.
    on_chunk : callable, optional
        Called with the number of runs of each finished chunk.

    Returns
    -------
    dict
        The summary (``summary.summarize``).

    Raises
    ------
    StudyFolderError, OutputExists
        When ``out`` cannot be used (damaged, foreign, written by another process, taken).
    """
    check_space(tempfile.gettempdir() if out is None else out, plan.runs * len(plan.controllers))
    if out is None:
        with tempfile.TemporaryDirectory(prefix="quadtrack-montecarlo.") as tmp:
            return _run(plan, Folder(Path(tmp)), chunk_size, False, False, scheduler, on_chunk, keep=False)
    folder = Folder(Path(out))
    with folder.lock():
        return _run(plan, folder, chunk_size, resume, force, scheduler, on_chunk, keep=True)


def _run(plan, folder, chunk_size, resume, force, scheduler, on_chunk, keep) -> dict:
    manifest = folder.open({**plan.manifest(), "chunk_size": chunk_size}, resume, force)
    chunks = Chunks(plan.runs, manifest["chunk_size"])
    done = set(folder.done(chunks, plan.controllers))
    progress = on_chunk or (lambda n: None)
    for c in sorted(done):
        progress(len(chunks[c]))
    dt = plan.settings.dt

    def finish(c, draws, metrics, status):
        folder.write_chunk(c, chunks[c], chunk_rows(plan.controllers, dt, chunks[c], draws, metrics, status))
        progress(len(chunks[c]))

    todo = (c for c in range(len(chunks)) if c not in done)
    specs, sigma, settings = plan.specs(), plan.uncertainty.sigma(), plan.settings
    plants = {name: c.plant for name, c in plan.configs.items()}
    if scheduler is None:
        for c in todo:
            draws = draw(plan.uncertainty, plan.seed, chunks[c])
            finish(c, draws, *simulate_chunk(specs, draws, sigma, settings, plants))
    else:
        study = (specs, sigma, settings, plants)
        _run_distributed(scheduler, todo, lambda c: draw(plan.uncertainty, plan.seed, chunks[c]), study, finish)
    merged = folder.merge(chunks, plan.controllers, csv=keep)
    summary = summarize(merged.schema_arrow, lambda name: merged.read(columns=[name]).column(0), plan)
    if keep:
        folder.write_summary(summary)
    return summary


def _run_distributed(address, todo, draws_of, study, finish) -> None:
    """Run the chunks ``todo`` on the Dask cluster at ``address``, ``IN_FLIGHT`` per worker thread at a
    time; ``finish`` each as it completes. ``study`` holds ``simulate_chunk``'s specs, sigma, settings and
    plants."""
    specs, sigma, settings, plants = study
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ImportError(DASK_MISSING) from None
    try:
        client = Client(address, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(f"cannot reach the Dask scheduler at {address} ({exc})") from None
    with client:
        futures = {}

        def submit(c):
            draws = draws_of(c)
            future = client.submit(simulate_chunk, specs, draws, sigma, settings, plants, pure=False)
            futures[future] = (c, draws)
            return future

        window = IN_FLIGHT * max(1, sum(client.nthreads().values()))
        pending = as_completed([submit(c) for c in islice(todo, window)])
        try:
            for future in pending:
                c, draws = futures.pop(future)
                finish(c, draws, *future.result())
                for nxt in islice(todo, 1):
                    pending.add(submit(nxt))
        finally:
            client.cancel(list(futures))
