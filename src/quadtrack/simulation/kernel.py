"""The compiled simulation kernel: a short loop over the units of one run.

A ``Structure`` names the pieces of one run by their codes: the controller, the plant, the reference
and the disturbance. Those codes and everything numeric (plant, controller model, the controller's
parameter row, the prescribed funnel, initial state, disturbance parameters) are runtime arrays, so
one compiled and cached kernel serves every configuration and a batch can vary all of it, controllers
included.

One control step at t_k = k dt is defined once, in ``simulation/step.py``:

  perceive (status, sensors, reference) -> controller.step -> act (monitor, rotors, recorder, plant)

The run's loop is written once (``_run``) and compiled once per controller of
``control/units.CONTROLLERS``, each copy calling its controller's module directly, so a controller's
arrays (settings, state, workspace) are of its own shapes and its step is inlined into its loop; a run
is dispatched to its controller's copy by code, once per run.
``simulation/stepped.py`` runs the same step from Python for controllers written in Python; it
reproduces this kernel bit for bit.
"""

import math
import types
from typing import NamedTuple

import numpy as np
from numba import prange

from ..control.modules import MODULES
from ..core.jit import core_digest, jit, parallel_jit
from ..core.layout import N_DIAG, S_DT, S_NSTEP, S_NSUB, S_REC_EVERY, ST_NONFINITE, ST_OK
from ..core.piece import dispatcher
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


def _batch_kernel(sources):
    @parallel_jit
    def run_batch(
        codes, plant, model, params, funnel, ref, dist, sim, x0, noise, seeds, rec_slot, rec, metrics, status
    ):
        """Simulate a batch of N runs in parallel (compiled once, then loaded from numba's cache).

        ``codes`` (N, 4) int: each run's ``Structure``; ``plant`` (N, N_TRUTH) the truth and ``model``
        (N, N_PLANT) the belief; ``params`` (N, N_CPARAM) the controller's parameter rows; ``funnel``
        (N, 6, N_FUNNEL) the prescribed funnel; ``ref`` (N, N_REF); ``dist`` (N, 6, N_DIST);
        ``sim`` (N_SIM,) shared; ``x0`` (N, 12); ``noise`` (N, N_NOISE) the standard deviations of the
        measurement noise on the observables and ``seeds`` (N,) int its seeds; ``rec_slot`` (N,) int,
        the row of ``rec`` (n_rec, n_samples, N_REC) a run records into, or -1. Outputs: ``metrics``
        (N, N_METRIC) and ``status`` (N,) int. Every run depends on its own rows only, so results do not
        depend on how a study is split into batches or threads.
        """
        compiled_from = sources  # noqa: F841 - the closure that puts the sources' digest in the cache key
        dt = sim[S_DT]
        nstep = int(sim[S_NSTEP])
        nsub = int(sim[S_NSUB])
        rec_every = int(sim[S_REC_EVERY])
        n = x0.shape[0]
        stride = _spread(n)
        for i in prange(n):
            b = (i * stride) % n  # a permutation: each thread's share of i spans the whole batch
            status[b] = simulate(
                codes[b, CODE_CONTROLLER],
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

    return run_batch


@jit
def _spread(n):
    """A stride s coprime with n near 0.618 n, so i -> i s mod n permutes 0..n-1 and any run of
    consecutive i, such as a thread's static share of a prange, visits runs from all over the batch:
    neighbours in a batch (the runs of one controller, or a cluster of early divergences) cost alike."""
    s = max(1, int(0.618 * n))
    while math.gcd(s, n) != 1:
        s += 1
    return s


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
    scope = {**_run.__globals__, "controller": module}
    return jit(types.FunctionType(_run.__code__, scope, f"run_{module.__name__.rsplit('.', 1)[-1]}"))


@jit
def _unknown(
    codes, plant, model, params, funnel, refp, dist, x0, sigma, seed, dt, nstep, nsub, rec_every, slot, rec, m
):
    """A run of a controller code no record has: no sample, ended as non-finite."""
    monitor.init_metrics(m)
    monitor.finish(m, ST_NONFINITE, 0.0)
    return ST_NONFINITE


simulate = dispatcher({code: _for(module) for code, module in MODULES.items()}, _unknown)
"""``simulate(controller_code, codes, plant, model, params, funnel, ...)``: one run of its controller's loop."""

run_batch = _batch_kernel(core_digest())
