"""One simulation step, defined once: what the kernel, the Python loop and both environments fly.

A control step at t_k = k dt is

    perceive: the status of the true measurement, what the sensors give, the reference
    -> control: rotor thrust commands and diagnostics (a compiled controller, a Python object or an
       environment's action)
    -> act: the monitor folds the sample, the rotors take the commands, the monitor folds what they
       gave, the recorder writes the row, the plant moves over the control period and is measured.

``start`` puts the vehicle at t = 0. The kernel (``simulation/kernel.py``) calls these compiled
functions around its compiled controller; ``simulation/stepped.py`` and the environments call the same
functions through their cached entry points (``simulation/entry.py``) around a controller or an action
from Python, so every caller steps in one order on the same arithmetic.

Three tuples carry a run's arrays, in this order everywhere:

- ``world``: ``(plant_code, ref_code, dist_code, plant, refp, dist, src, body, sigma, seed, delay,
  with_sensors, dt, nsub)``: the run's pieces and parameters (``world`` builds it);
- ``vehicle``: ``(ps, meas, seen, history, scratch, f, u, d, pwork)``: the plant's state, the true and the
  sensed measurement, the sensors' history and scratch, the rotor thrusts and inputs given, the
  disturbances now, the integrator's scratch (``vehicle`` allocates it);
- ``judge``: ``(judged, m, funnel, out, u_prev, rec, slot, rec_every)``: whether the monitor and the
  recorder take part, the metrics row, the prescribed funnel, which channel is outside it, the last
  inputs, the recording and this run's slot in it (-1: not recorded).
"""

import numpy as np

from ..disturbances import disturbance, sources
from ..jit import jit
from ..layout import N_FUNNEL, N_MEAS, N_OBSERVABLE, N_PLANT_STATE, P_DELAY, ST_NONFINITE, ST_OK
from ..model import plants
from ..model.dynamics import rigid_body
from ..model.integrator import workspace
from ..references import reference
from . import monitor
from .recorder import record
from .sensors import sense, sensed


@jit
def world(plant_code, ref_code, dist_code, plant, refp, dist, sigma, seed, dt, nsub):
    """The ``world`` tuple of a run: its codes and rows, the disturbance's sources, the plant's
    rigid-body constants and the sensors' delay (from the plant row) and whether they act."""
    delay = int(plant[P_DELAY])
    body = rigid_body(plant)
    src = sources(dist)
    return (
        plant_code,
        ref_code,
        dist_code,
        plant,
        refp,
        dist,
        src,
        body,
        sigma,
        seed,
        delay,
        sensed(sigma, delay),
        dt,
        nsub,
    )


@jit
def vehicle(delay, with_sensors):
    """The ``vehicle`` tuple of one run: without sensors the sensed measurement is the true one (one array)."""
    meas = np.zeros(N_MEAS)
    seen = np.zeros(N_MEAS) if with_sensors else meas
    history = np.zeros((delay + 1, N_OBSERVABLE))
    return (
        np.zeros(N_PLANT_STATE),
        meas,
        seen,
        history,
        np.zeros(N_OBSERVABLE),
        np.zeros(4),
        np.zeros(4),
        np.zeros(6),
        workspace(),
    )


@jit
def unjudged():
    """The ``judge`` tuple of a step without the monitor and the recorder (a plant or an environment alone)."""
    no_funnel = np.zeros((6, N_FUNNEL))
    return False, np.zeros(0), no_funnel, np.zeros(6, dtype=np.bool_), np.zeros(4), np.zeros((0, 0, 0)), -1, 1


@jit
def start(world, vehicle, x0):
    """The vehicle at t = 0 from the 12 seed states ``x0``: the disturbance at 0, the plant's state, its
    true measurement and what the sensors give of it."""
    plant_code, _, dist_code, _, _, dist, src, _, sigma, seed, delay, with_sensors, _, _ = world
    ps, meas, seen, history, scratch, _, _, d, _ = vehicle
    disturbance(dist_code, 0.0, dist, src, d)
    plants.reset(plant_code, x0, ps)
    plants.measure(plant_code, ps, meas)
    if with_sensors:
        sense(plant_code, meas, sigma, seed, 0, delay, history, scratch, seen)


@jit
def perceive(world, vehicle, k, r):
    """Step k's status on the true measurement (layout ST_*), what the sensors give (step 0's is
    ``start``'s) and the reference at k dt into ``r`` (4, 3)."""
    plant_code, ref_code, _, _, refp, _, _, _, sigma, seed, delay, with_sensors, dt, _ = world
    _, meas, seen, history, scratch, _, _, _, _ = vehicle
    code = monitor.state_status(meas)
    if with_sensors and k > 0:
        sense(plant_code, meas, sigma, seed, k, delay, history, scratch, seen)
    reference(ref_code, k * dt, refp, r)
    return code


@jit
def act(world, vehicle, judge, k, nstep, r, f_cmd, diag, code):
    """Step k after control, which gave the rotor thrust commands ``f_cmd``, the diagnostics ``diag`` and
    the status ``code``: the monitor folds the sample, then, unless ``code`` ends the run, the rotors
    take the commands, the monitor folds what they gave, the recorder writes the row and, before the
    last step ``nstep``, the plant moves over the period with the inputs held. Returns the step's status."""
    plant_code, _, dist_code, plant, _, dist, src, body, _, seed, _, _, dt, nsub = world
    ps, meas, _, _, _, f, u, d, pwork = vehicle
    judged, m, funnel, out, u_prev, rec, slot, rec_every = judge
    t = k * dt
    if judged:
        monitor.sample(m, k, t, meas, r, diag, funnel, out)
    if code != ST_OK:
        return code
    clipped = plants.actuate(plant_code, ps, plant, f_cmd, f, u)
    if not monitor.finite_inputs(u):
        return ST_NONFINITE
    if judged:
        monitor.actuation(m, k, f, u, u_prev, clipped)
    if slot >= 0 and k % rec_every == 0:
        record(rec[slot, k // rec_every], t, meas, r, diag, u, f, d)
    if k < nstep:
        plants.advance(plant_code, ps, plant, u, t, seed, dt, nsub, body, dist_code, dist, src, d, pwork)
        plants.measure(plant_code, ps, meas)
    return ST_OK
