"""The units compiled as entry points for Python callers: ``quadtrack.Controller``, ``quadtrack.Plant``,
the stepped simulation (``simulation/stepped.py``), the environments and the configuration's start check.

Each is the kernel's own unit (the same source, so the same arithmetic) behind a cached wrapper: a
process loads it from numba's cache instead of compiling it. The wrappers close over the digest of the
core's sources, which puts it in their cache key (as for ``kernel.run_batch``), so an edit to any piece
recompiles them. Scratch arrays are allocated inside, which keeps the calls' arguments few.
"""

import numpy as np

from ..control import cascade, modules
from ..core.jit import cached_jit, core_digest
from ..core.layout import N_OBSERVABLE
from ..core.validation import NONFINITE_INPUT, first_nonfinite
from ..model import plants
from ..model.dynamics import rigid_body
from ..model.plants import workspace
from ..scenario.disturbances import disturbance, sources
from ..scenario.references import reference
from . import monitor, step
from .sensors import sense


def _scenario_and_controller(compiled_from) -> tuple:
    """The entry points of the reference, the disturbance, the controller modules and the cascade's funnels;
    ``compiled_from`` (the core's digest) in their closure keys their cache."""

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
    def controller_setup(code, params, model, dt, cfg):
        """``modules.setup``: the settings of controller ``code``."""
        _ = compiled_from
        modules.setup(code, params, model, dt, cfg)

    @cached_jit
    def controller_reset(code, params, cfg, state, meas, t0):
        """``modules.reset``: the state of controller ``code`` at t0."""
        _ = compiled_from
        modules.reset(code, params, cfg, state, meas, t0)

    @cached_jit
    def controller_step(code, params, cfg, state, t, meas, r, f_cmd, diag):
        """``modules.step``: one step of controller ``code`` with its own scratch arrays; returns its status,
        or ``validation.NONFINITE_INPUT`` without a step when ``meas`` or ``r`` holds NaN or infinity."""
        _ = compiled_from
        if first_nonfinite(meas) >= 0 or first_nonfinite(r) >= 0:
            return NONFINITE_INPUT
        return modules.step(code, params, cfg, state, t, meas, r, f_cmd, diag)

    @cached_jit
    def funnel_bounds(t, gains, out):
        """``cascade.funnels``: every channel's (rho, rho', rho'') at t into ``out`` (6, 3)."""
        _ = compiled_from
        cascade.funnels(t, gains, out)

    return reference_at, disturbance_at, controller_setup, controller_reset, controller_step, funnel_bounds


def _plant(compiled_from) -> tuple:
    """The entry points of the plants and the sensors; ``compiled_from`` (the
    core's digest) in their closure keys their cache."""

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

    return plant_reset, plant_actuate, plant_advance, sensed_measurement


def _monitor(compiled_from) -> tuple:
    """The entry points of the monitor; ``compiled_from`` (the
    core's digest) in their closure keys their cache."""

    @cached_jit
    def monitor_status(meas):
        """``monitor.state_status``."""
        _ = compiled_from
        return monitor.state_status(meas)

    @cached_jit
    def monitor_prescribe(t, funnel, diag):
        """``monitor.prescribe``; returns ``diag``."""
        _ = compiled_from
        monitor.prescribe(t, funnel, diag)
        return diag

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

    return monitor_status, monitor_prescribe, monitor_start, monitor_finish


def _step(compiled_from) -> tuple:
    """The entry points of the step's parts (simulation/step.py); ``compiled_from`` (the
    core's digest) in their closure keys their cache."""

    @cached_jit
    def run_world(plant_code, ref_code, dist_code, plant, refp, dist, sigma, seed, dt, nsub):
        """``step.world``."""
        _ = compiled_from
        return step.world(plant_code, ref_code, dist_code, plant, refp, dist, sigma, seed, dt, nsub)

    @cached_jit
    def run_vehicle(delay, with_sensors):
        """``step.vehicle``."""
        _ = compiled_from
        return step.vehicle(delay, with_sensors)

    @cached_jit
    def run_unjudged():
        """``step.unjudged``."""
        _ = compiled_from
        return step.unjudged()

    @cached_jit
    def run_start(world, vehicle, x0):
        """``step.start``."""
        _ = compiled_from
        step.start(world, vehicle, x0)

    @cached_jit
    def run_perceive(world, vehicle, k, r):
        """``step.perceive``."""
        _ = compiled_from
        return step.perceive(world, vehicle, k, r)

    @cached_jit
    def run_act(world, vehicle, judge, k, nstep, r, f_cmd, diag, code):
        """``step.act``."""
        _ = compiled_from
        return step.act(world, vehicle, judge, k, nstep, r, f_cmd, diag, code)

    return run_world, run_vehicle, run_unjudged, run_start, run_perceive, run_act


_DIGEST = core_digest()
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
    monitor_prescribe,
    monitor_start,
    monitor_finish,
    run_world,
    run_vehicle,
    run_unjudged,
    run_start,
    run_perceive,
    run_act,
) = (*_scenario_and_controller(_DIGEST), *_plant(_DIGEST), *_monitor(_DIGEST), *_step(_DIGEST))
