"""The compiled simulation kernel: a short loop over the units of one run.

A ``Structure`` names the pieces of one run by their codes: the controller, the plant, the reference
and the disturbance. Those codes and everything numeric (plant, controller model, the controller's
parameter row, the prescribed funnel, initial state, disturbance parameters) are runtime arrays, so
one compiled and cached kernel per controller serves every configuration, and a batch can vary all of it,
controllers included.

One control step at t_k = k dt is defined once, in ``simulation/step.py``:

  perceive (status, sensors, reference) -> controller.step -> act (monitor, rotors, recorder, plant)

The run's loop is written once (``_run``) and compiled once per controller of
``control/modules.CONTROLLERS``, each copy calling its controller's module directly, so a controller's
arrays (settings, state, workspace) are of its own shapes and its step is inlined into its loop. Each
copy has its own kernel (``KERNELS``), compiled on the first batch that flies its controller: a command
compiles what it flies. ``run_batch`` hands each controller's runs to its kernel, on threads.
``simulation/stepped.py`` runs the same step from Python for controllers written in Python; it
reproduces this kernel bit for bit.
"""

import time
import types
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numba
import numpy as np

from ..control.modules import CONTROLLERS
from ..core.jit import core_digest, jit, kernel_jit
from ..core.layout import N_DIAG, S_DT, S_NSTEP, S_NSUB, S_REC_EVERY, ST_NONFINITE, ST_OK
from . import monitor, step


class Structure(NamedTuple):
    """Piece codes of one run: its controller (``control/modules.py``), plant (``model/plants.py``),
    reference (``scenario/references.py``) and disturbance (``scenario/disturbances.py``)."""

    controller: int = 0
    plant: int = 0
    reference: int = 0
    disturbance: int = 0


CODE_CONTROLLER, CODE_PLANT, CODE_REFERENCE, CODE_DISTURBANCE = (
    Structure._fields.index(name) for name in ("controller", "plant", "reference", "disturbance")
)
"""Positions of the codes in a run's codes row, derived from ``Structure``'s fields."""


def _runs_of(name, flown, sources):
    """The kernel ``runs_<name>``: a compiled loop over the runs a batch lists (cached, and releasing the GIL,
    so ``run_batch``'s threads fly in parallel), each run flown by ``flown`` (``_run``'s copy for a controller
    module), which the kernel's copy holds as its global ``run``. ``sources`` (the core's digest) is its
    closure's one cell, which numba hashes into the cache key: a cell holding a compiled function would
    change the key in every process, so the kernel would never load from the cache."""

    def runs(
        order, codes, plant, model, params, funnel, ref, dist, sim, x0, noise, seeds, rec_slot, rec, metrics, status
    ):
        """Fly the runs ``order`` (indices of the batch's rows); the arrays are ``run_batch``'s."""
        compiled_from = sources  # noqa: F841 - the closure that puts the sources' digest in the cache key
        dt = sim[S_DT]
        nstep = int(sim[S_NSTEP])
        nsub = int(sim[S_NSUB])
        rec_every = int(sim[S_REC_EVERY])
        for i in range(order.shape[0]):
            b = order[i]
            status[b] = run(  # noqa: F821 - the copy's globals
                codes[b],
                plant[b],
                model[b],
                params[b],
                funnel[b],
                ref[b],
                dist[b],
                x0[b],
                noise[b],
                seeds[b],
                dt,
                nstep,
                nsub,
                rec_every,
                rec_slot[b],
                rec,
                metrics[b],
            )

    return kernel_jit(_copy(runs, f"runs_{name}", run=flown))


def _copy(function, name, **names):
    """A copy of ``function`` called ``name`` whose globals also hold ``names`` (its closure kept); the
    qualified name names a cached copy's files."""
    copy = types.FunctionType(function.__code__, {**function.__globals__, **names}, name, None, function.__closure__)
    copy.__qualname__, copy.__doc__ = name, function.__doc__
    return copy


def _run(codes, plant, model, params, funnel, refp, dist, x0, sigma, seed, dt, nstep, nsub, rec_every, slot, rec, m):
    """One run flown by the module ``controller`` of this copy's globals (``_for``); returns its status
    code and fills its metrics row ``m`` (layout M_*).

    The controller sees the sensed measurement (delayed, noisy); the monitor, the recorder and the
    plant use the true one. Without noise and delay both are the same array."""
    w = step.world(
        codes[CODE_PLANT], codes[CODE_REFERENCE], codes[CODE_DISTURBANCE], plant, refp, dist, sigma, seed, dt, nsub
    )
    v = step.vehicle(w.delay, w.with_sensors)
    judge = step.Judge(True, m, funnel, np.zeros(6, dtype=np.bool_), np.zeros(4), rec, slot, rec_every)
    seen = v.seen
    r = np.zeros((4, 3))  # reference: rows x, y, z, psi; columns value, rate, acceleration
    f_cmd, diag = np.zeros(4), np.full(N_DIAG, np.nan)
    cfg, state = np.zeros(controller.N_CFG), np.zeros(controller.N_MEMORY)  # noqa: F821 - the copy's globals
    work = controller.workspace(params)  # noqa: F821
    step.start(w, v, x0)
    controller.setup(params, model, dt, cfg)  # noqa: F821
    controller.reset(params, cfg, state, seen, 0.0)  # noqa: F821
    monitor.init_metrics(m)
    code, k = ST_OK, 0
    for k in range(nstep + 1):
        code = step.perceive(w, v, k, r)
        if code != ST_OK:
            break
        code = controller.step(params, cfg, state, k * dt, seen, r, f_cmd, diag, work)  # noqa: F821
        if not controller.REPORTS_FUNNEL:  # noqa: F821 - a constant of the module: the branch compiles away
            monitor.prescribe(k * dt, funnel, diag)
        code = step.act(w, v, judge, k, nstep, r, f_cmd, diag, code)
        if code != ST_OK:
            break
    monitor.finish(m, code, k * dt)
    return code


def _for(module):
    """``_run`` compiled for the controller ``module``: a copy whose global ``controller`` names it."""
    return jit(_copy(_run, f"run_{module.__name__.rsplit('.', 1)[-1]}", controller=module))


@jit
def _unknown(
    codes, plant, model, params, funnel, refp, dist, x0, sigma, seed, dt, nstep, nsub, rec_every, slot, rec, m
):
    """A run of a controller code no module has: no sample, ended as non-finite."""
    monitor.init_metrics(m)
    monitor.finish(m, ST_NONFINITE, 0.0)
    return ST_NONFINITE


KERNELS = {p.code: _runs_of(p.name, _for(p.module), core_digest()) for p in CONTROLLERS.pieces}
"""Each compiled controller's kernel, by code (``_runs_of``): compiled (or loaded from numba's cache) on its
first batch, so a process compiles only the controllers it flies."""
UNKNOWN = _runs_of("unknown", _unknown, core_digest())
"""The kernel of the runs whose controller code no module has (past every Python-side check)."""

CHUNKS_PER_THREAD = 8
"""Chunks a thread's share of a controller's runs is cut into: threads that finish early take more, so runs
that cost unlike (early divergences, longer lags) balance out."""


def run_batch(codes, *arrays) -> None:
    """Fly a batch: ``codes`` (N, 4) int, each run's ``Structure``, then the arrays of a kernel (``_runs_of``)
    after its ``order`` and ``codes``, from ``plant`` to ``status``, which it fills with ``metrics``.

    Each controller's runs go to its kernel in interleaved chunks (a chunk takes every k-th run, so
    neighbours in a batch, such as a cluster of early divergences, are shared out) on numba's thread count of
    threads. Every run depends on its own rows only, so results do not depend on the
    batch, the chunks or the threads. A controller code no module has ends its runs as non-finite."""
    threads = numba.get_num_threads()
    jobs = []
    for code in np.unique(codes[:, CODE_CONTROLLER]):
        kernel, rows = KERNELS.get(int(code), UNKNOWN), np.flatnonzero(codes[:, CODE_CONTROLLER] == code)
        say = announce if announce is not None and will_compile(kernel) else None
        name = kernel.__name__.removeprefix("runs_")
        if say is not None:
            say(name, None)
        start = time.perf_counter()
        kernel(rows[:0], codes, *arrays)  # compiles here, not in each thread
        if say is not None:
            say(name, time.perf_counter() - start)
        n = min(len(rows), threads * CHUNKS_PER_THREAD) if threads > 1 else 1
        jobs += [(kernel, np.ascontiguousarray(rows[j::n])) for j in range(n)]  # one layout: one signature
    if threads == 1 or len(jobs) == 1:
        for kernel, rows in jobs:
            kernel(rows, codes, *arrays)
        return
    with ThreadPoolExecutor(threads) as pool:
        futures = [pool.submit(kernel, rows, codes, *arrays) for kernel, rows in jobs]
        try:
            for future in futures:
                future.result()
        finally:  # Ctrl-C or an error: the chunks not started are dropped, the running ones end
            for future in futures:
                future.cancel()


announce: Callable[[str, float | None], None] | None = None
"""A callable ``announce(name, seconds)`` that ``run_batch`` calls before it compiles the kernel of the
controller ``name`` (``will_compile``; seconds None) and after (the seconds it took); the command line sets
it to say so on stderr. None: nothing is said."""


def will_compile(kernel) -> bool:
    """Whether ``kernel``'s next call compiles it: this process has not, and numba's cache does not hold it."""
    return not getattr(kernel, "signatures", True) and not cached(kernel)


def cached(kernel) -> bool:
    """Whether numba's cache holds ``kernel`` for these sources on this machine: its index lists the kernel's
    bytecode and closure (the sources' digest, ``jit.core_digest``). Reads the small index file and compiles
    nothing; True when it cannot tell (NUMBA_DISABLE_JIT: nothing is compiled)."""
    try:  # numba's cache internals (numba.core.caching): if they change, say nothing rather than fail
        cache = kernel._cache
        _, machine, code = cache._index_key(None, kernel.targetctx.codegen())
        return any(key[1:] == (machine, code) for key in cache._cache_file._load_index())
    except Exception:  # noqa: BLE001
        return True
