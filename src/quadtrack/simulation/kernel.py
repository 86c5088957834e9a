"""The compiled simulation kernel: a short loop over the units of one run.

A ``Structure`` names the pieces of one configuration by their codes: the plant, the error transform
and reaching law of each loop, the reference, the disturbance and the inner loop's attitude errors.
Those codes and everything numeric (plant, controller model, gains, initial state, disturbance
parameters) are runtime arrays, so one compiled and cached kernel serves every configuration and a
batch can vary all of it, controllers included.

One control step at t_k = k dt, each line a unit over explicit arrays:

  plant measurement (true; delayed + noise: what it sees)         model/plants.measure, sensors.sense
  -> status check on the true measurement                         monitor.state_status
  -> reference                                                    references.reference
  -> controller: rotor thrust commands, diagnostics, its state    control/cascade.step
  -> monitor: errors, funnel, tilt                                monitor.sample
  -> actuators: the thrusts the rotors give, their U              model/plants.actuate
  -> monitor and recorder                                         monitor.actuation, recorder.record
  -> the plant over one control period with U held                model/plants.advance

``simulation/stepped.py`` runs the same units from Python, one call per unit and step, for controllers
written in Python; it reproduces this kernel bit for bit.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import prange

from ..control import cascade
from ..disturbances import disturbance, sources
from ..jit import core_digest, jit, parallel_jit
from ..layout import (
    N_CSTATE,
    N_DIAG,
    N_KCFG,
    N_MEAS,
    N_OBSERVABLE,
    N_PLANT_STATE,
    P_DELAY,
    S_DT,
    S_NSTEP,
    S_NSUB,
    S_REC_EVERY,
    ST_NONFINITE,
    ST_OK,
)
from ..model import plants
from ..model.dynamics import rigid_body
from ..model.seed_plant import workspace
from ..references import reference
from . import monitor
from .recorder import record
from .sensors import sense, sensed

# Codes of a run's Structure the kernel reads itself (the controller reads its own, cascade.CODE_*).
CODE_REFERENCE, CODE_DISTURBANCE, CODE_PLANT = 4, 5, 7


class Structure(NamedTuple):
    """Piece codes of one configuration (see the code tables of the piece modules)."""

    outer_transform: int
    outer_law: int
    inner_transform: int
    inner_law: int
    reference: int = 0
    disturbance: int = 0
    attitude: int = 0  # inner-loop errors: 0 per-channel Euler angles, 1 geometric SO(3) (control/geometric.py)
    plant: int = 0  # model/plants.py


def _batch_kernel(sources):
    @parallel_jit
    def run_batch(codes, plant, model, gains, ctrl, ref, dist, sim, x0, noise, seeds, rec_slot, rec, metrics, status):
        """Simulate a batch of N runs in parallel (compiled once, then loaded from numba's cache).

        ``codes`` (N, 8) int: each run's ``Structure``; ``plant`` (N, N_TRUTH) the truth and ``model``
        (N, N_PLANT) the belief; ``gains`` (N, 6, N_GAIN); ``ctrl`` (N, N_CTRL); ``ref`` (N, N_REF);
        ``dist`` (N, 6, N_DIST);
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
            status[b] = _simulate(
                codes[b],
                plant[b],
                model[b],
                gains[b],
                ctrl[b],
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


_DIGEST = core_digest()
run_batch = _batch_kernel(_DIGEST)


@jit
def _spread(n):
    """A stride s coprime with n near 0.618 n, so i -> i s mod n permutes 0..n-1 and any run of
    consecutive i, such as a thread's static share of a prange, visits runs from all over the batch:
    neighbours in a batch (the runs of one controller, or a cluster of early divergences) cost alike."""
    s = max(1, int(0.618 * n))
    while math.gcd(s, n) != 1:
        s += 1
    return s


@jit
def _simulate(codes, plant, model, gains, ctrl, refp, dist, x0, sigma, seed, dt, nstep, nsub, rec_every, slot, rec, m):
    """One run; returns its status code and fills its metrics row ``m`` (layout M_*).

    The controller sees the sensed state (``sensors.sense``: delayed, noisy); the monitor, the recorder
    and the plant use the true one. Without noise and delay both are the same array."""
    plant_code, ref_code, dist_code = codes[CODE_PLANT], codes[CODE_REFERENCE], codes[CODE_DISTURBANCE]
    ps = np.zeros(N_PLANT_STATE)
    meas = np.zeros(N_MEAS)  # the true measurement
    delay = int(plant[P_DELAY])
    with_sensors = sensed(sigma, delay)
    seen = np.zeros(N_MEAS) if with_sensors else meas  # what the controller measures
    obs = np.zeros(N_OBSERVABLE)
    history = np.zeros((delay + 1, N_OBSERVABLE))
    r = np.zeros((4, 3))  # reference: rows x, y, z, psi; columns value, rate, acceleration
    cfg = np.zeros(N_KCFG)
    cstate = np.zeros(N_CSTATE)
    diag = np.zeros(N_DIAG)
    cwork = cascade.workspace()
    f_cmd, f, u, u_prev = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4)
    d = np.zeros(6)  # the plant's disturbances at the current time (carried by the integrator)
    pwork = workspace()
    out = np.zeros(6, dtype=np.bool_)
    src = sources(dist)
    disturbance(dist_code, 0.0, dist, src, d)
    body = rigid_body(plant)
    plants.reset(plant_code, x0, ps)
    plants.measure(plant_code, ps, meas)
    if with_sensors:
        sense(plant_code, meas, sigma, seed, 0, delay, history, obs, seen)
    cascade.setup(ctrl, model, dt, cfg)
    cascade.reset(gains, cstate, seen, 0.0)
    monitor.init_metrics(m)
    code = ST_OK
    for k in range(nstep + 1):
        t = k * dt
        code = monitor.state_status(meas)
        if code != ST_OK:
            break
        if with_sensors and k > 0:
            sense(plant_code, meas, sigma, seed, k, delay, history, obs, seen)
        reference(ref_code, t, refp, r)
        code = cascade.step(codes, gains, cfg, cstate, t, seen, r, f_cmd, diag, cwork)
        monitor.sample(m, k, t, meas, r, diag, gains, out)
        if code != ST_OK:
            break
        clipped = plants.actuate(plant_code, ps, plant, f_cmd, f, u)
        if not monitor.finite_inputs(u):
            code = ST_NONFINITE
            break
        monitor.actuation(m, k, f, u, u_prev, clipped)
        if slot >= 0 and k % rec_every == 0:
            record(rec[slot, k // rec_every], t, meas, r, diag, u, f, d)
        if k == nstep:
            break
        plants.advance(plant_code, ps, plant, u, t, seed, dt, nsub, body, dist_code, dist, src, d, pwork)
        plants.measure(plant_code, ps, meas)
    monitor.finish(m, code, k * dt)
    return code
