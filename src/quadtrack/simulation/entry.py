"""The units compiled as entry points for Python callers: ``quadtrack.Controller``, ``quadtrack.Plant``,
the stepped simulation (``simulation/stepped.py``) and the configuration's start check.

Each is the kernel's own unit (the same source, so the same arithmetic) behind a cached wrapper: a
process loads it from numba's cache instead of compiling it. The wrappers close over the digest of the
core's sources, which puts it in their cache key (as for ``kernel.run_batch``), so an edit to any piece
recompiles them. Scratch arrays are allocated inside, which keeps the calls' arguments few.
"""

import numpy as np

from ..control import cascade
from ..disturbances import disturbance, sources
from ..jit import cached_jit, core_digest
from ..layout import N_OBSERVABLE
from ..model import plants
from ..model.dynamics import rigid_body
from ..model.seed_plant import workspace
from ..references import reference
from . import monitor
from .recorder import record
from .sensors import sense


def _entries(compiled_from):
    @cached_jit
    def reference_at(code, t, p, out):
        """``references.reference``: the reference of kind ``code`` at t into ``out`` (4, 3)."""
        _ = compiled_from
        reference(code, t, p, out)

    @cached_jit
    def disturbance_at(code, t, p, out):
        """``disturbances.disturbance``: the six channel disturbances at t into ``out``."""
        _ = compiled_from
        disturbance(code, t, p, sources(p), out)

    @cached_jit
    def controller_setup(ctrl, model, dt, cfg):
        """``cascade.setup``."""
        _ = compiled_from
        cascade.setup(ctrl, model, dt, cfg)

    @cached_jit
    def controller_reset(gains, state, meas, t0):
        """``cascade.reset``."""
        _ = compiled_from
        cascade.reset(gains, state, meas, t0)

    @cached_jit
    def controller_step(codes, gains, cfg, state, t, meas, r, f_cmd, diag):
        """``cascade.step`` with its own scratch arrays; returns the step's status code."""
        _ = compiled_from
        return cascade.step(codes, gains, cfg, state, t, meas, r, f_cmd, diag, cascade.workspace())

    @cached_jit
    def funnel_bounds(t, gains, out):
        """``cascade.funnels``: every channel's (rho, rho', rho'') at t into ``out`` (6, 3)."""
        _ = compiled_from
        cascade.funnels(t, gains, out)

    @cached_jit
    def plant_reset(code, x0, ps, meas):
        """``plants.reset`` and the true measurement of the state it gives."""
        _ = compiled_from
        plants.reset(code, x0, ps)
        plants.measure(code, ps, meas)

    @cached_jit
    def plant_actuate(code, ps, p, f_cmd, f, u):
        """``plants.actuate``."""
        _ = compiled_from
        return plants.actuate(code, ps, p, f_cmd, f, u)

    @cached_jit
    def plant_advance(code, ps, u, t, dt, nsub, p, seed, dist_code, dist, d, meas):
        """``plants.advance`` over the control period from t, then the true measurement."""
        _ = compiled_from
        plants.advance(code, ps, p, u, t, seed, dt, nsub, rigid_body(p), dist_code, dist, sources(dist), d, workspace())
        plants.measure(code, ps, meas)

    @cached_jit
    def sensed_measurement(code, meas, sigma, seed, k, delay, history, out):
        """``sensors.sense``: what a controller sees at step k."""
        _ = compiled_from
        sense(code, meas, sigma, seed, k, delay, history, np.zeros(N_OBSERVABLE), out)

    @cached_jit
    def monitor_status(meas):
        """``monitor.state_status``."""
        _ = compiled_from
        return monitor.state_status(meas)

    @cached_jit
    def monitor_sample(m, k, t, meas, r, diag, gains, out):
        """``monitor.sample``."""
        _ = compiled_from
        monitor.sample(m, k, t, meas, r, diag, gains, out)

    @cached_jit
    def monitor_actuation(m, k, f, u, u_prev, clipped):
        """``monitor.actuation``; returns whether the inputs are finite (folded in only then)."""
        _ = compiled_from
        if not monitor.finite_inputs(u):
            return False
        monitor.actuation(m, k, f, u, u_prev, clipped)
        return True

    @cached_jit
    def monitor_start(m):
        """``monitor.init_metrics``."""
        _ = compiled_from
        monitor.init_metrics(m)

    @cached_jit
    def monitor_finish(m, code, t):
        """``monitor.finish``."""
        _ = compiled_from
        monitor.finish(m, code, t)

    @cached_jit
    def record_row(row, t, meas, r, diag, u, f, d):
        """``recorder.record``."""
        _ = compiled_from
        record(row, t, meas, r, diag, u, f, d)

    return (
        reference_at,
        disturbance_at,
        controller_setup,
        controller_reset,
        controller_step,
        funnel_bounds,
        plant_reset,
        plant_actuate,
        plant_advance,
        sensed_measurement,
        monitor_status,
        monitor_sample,
        monitor_actuation,
        monitor_start,
        monitor_finish,
        record_row,
    )


(
    reference_at,
    disturbance_at,
    controller_setup,
    controller_reset,
    controller_step,
    funnel_bounds,
    plant_reset,
    plant_actuate,
    plant_advance,
    sensed_measurement,
    monitor_status,
    monitor_sample,
    monitor_actuation,
    monitor_start,
    monitor_finish,
    record_row,
) = _entries(core_digest())
