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

Three named tuples carry a run's arrays: ``World`` (its pieces and parameters), ``Vehicle`` (the
plant's state and what is measured of it) and ``Judge`` (the monitor's and the recorder's arrays).
The step reads the tuples' members where it uses them (``w.sigma``) and returns through ``jit.alive``,
so that it counts no references (``tests/test_refcounts.py``).
"""

from typing import NamedTuple

import numpy as np

from ..core.jit import alive, jit
from ..core.layout import N_FUNNEL, N_MEAS, N_OBSERVABLE, P_DELAY, ST_NONFINITE, ST_OK
from ..model import plants
from ..model.dynamics import rigid_body
from ..model.plants import N_PLANT_STATE, workspace
from ..scenario.disturbances import disturbance, sources
from ..scenario.references import reference
from . import monitor
from .recorder import record
from .sensors import sense, sensed


class World(NamedTuple):
    """A run's pieces and parameters (``world`` builds it)."""

    plant_code: int
    ref_code: int
    dist_code: int
    plant: np.ndarray  # the truth's row (layout P_*)
    refp: np.ndarray
    dist: np.ndarray
    src: np.ndarray  # the disturbance's sources (``disturbances.sources``)
    body: tuple  # the plant's rigid-body constants (``dynamics.rigid_body``)
    sigma: np.ndarray  # the sensors' noise standard deviations
    seed: int
    delay: int  # the sensors' delay (control periods)
    with_sensors: bool  # whether the sensed measurement differs from the true one
    dt: float
    nsub: int


class Vehicle(NamedTuple):
    """The plant's state and what is measured of it (``vehicle`` allocates it)."""

    ps: np.ndarray  # the plant's state (layout N_PLANT_STATE)
    meas: np.ndarray  # the true measurement (MS_*)
    seen: np.ndarray  # the sensed one (``meas`` itself without sensors)
    history: np.ndarray  # the sensors' delay line
    scratch: np.ndarray  # the sensors' scratch
    f: np.ndarray  # the rotor thrusts given
    u: np.ndarray  # the inputs U given
    d: np.ndarray  # the channel disturbances now
    pwork: tuple  # the integrator's scratch (``integrator.workspace``)


class Judge(NamedTuple):
    """The monitor's and the recorder's arrays (``judged`` False: neither takes part)."""

    judged: bool
    m: np.ndarray  # the metrics row (M_*)
    funnel: np.ndarray  # the prescribed funnel (6, N_FUNNEL)
    out: np.ndarray  # which channel is outside it
    u_prev: np.ndarray  # the last inputs
    rec: np.ndarray  # the recording (runs, samples, N_REC)
    slot: int  # this run's row of ``rec``, or -1
    rec_every: int


@jit
def world(plant_code, ref_code, dist_code, plant, refp, dist, sigma, seed, dt, nsub):
    """The ``World`` of a run: its codes and rows, the disturbance's sources, the plant's rigid-body
    constants, the sensors' delay (from the plant row) and whether they act."""
    delay = int(plant[P_DELAY])
    return World(
        plant_code,
        ref_code,
        dist_code,
        plant,
        refp,
        dist,
        sources(dist),
        rigid_body(plant),
        sigma,
        seed,
        delay,
        sensed(sigma, delay),
        dt,
        nsub,
    )


@jit
def vehicle(delay, with_sensors):
    """The ``Vehicle`` of one run: without sensors the sensed measurement is the true one (one array)."""
    meas = np.zeros(N_MEAS)
    seen = np.zeros(N_MEAS) if with_sensors else meas
    history = np.zeros((delay + 1, N_OBSERVABLE))
    return Vehicle(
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
    """The ``Judge`` of a step without the monitor and the recorder (a plant or an environment alone)."""
    no_funnel = np.zeros((6, N_FUNNEL))
    return Judge(False, np.zeros(0), no_funnel, np.zeros(6, dtype=np.bool_), np.zeros(4), np.zeros((0, 0, 0)), -1, 1)


@jit
def start(w, v, x0):
    """The vehicle ``v`` at t = 0 from the 12 states of the paper's model ``x0``: the disturbance at 0, the plant's
    state, its true measurement and what the sensors give of it."""
    disturbance(w.dist_code, 0.0, w.dist, w.src, v.d)
    plants.reset(w.plant_code, x0, v.ps)
    plants.measure(w.plant_code, v.ps, v.meas)
    if w.with_sensors:
        sense(w.plant_code, v.meas, w.sigma, w.seed, 0, w.delay, v.history, v.scratch, v.seen)


@jit
def perceive(w, v, k, r):
    """Step k's status on the true measurement (layout ST_*), what the sensors give (step 0's is
    ``start``'s) and the reference at k dt into ``r`` (4, 3)."""
    code = monitor.state_status(v.meas)
    if w.with_sensors & (k > 0):  # not `and`: a short circuit would be a branch
        sense(w.plant_code, v.meas, w.sigma, w.seed, k, w.delay, v.history, v.scratch, v.seen)
    reference(w.ref_code, k * w.dt, w.refp, r)
    return alive(code, w, v, r)


@jit
def act(w, v, judge, k, nstep, r, f_cmd, diag, code):
    """Step k after control, which gave the rotor thrust commands ``f_cmd``, the diagnostics ``diag`` and
    the status ``code``: the monitor folds the sample, then, unless ``code`` ends the run, the rotors
    take the commands, the monitor folds what they gave, the recorder writes the row and, before the
    last step ``nstep``, the plant moves over the period with the inputs held. Returns the step's status."""
    t = k * w.dt
    if judge.judged:
        monitor.sample(judge.m, k, t, v.meas, r, diag, judge.funnel, judge.out)
    if code != ST_OK:
        return alive(code, w, v, judge, r, f_cmd, diag)
    clipped = plants.actuate(w.plant_code, v.ps, w.plant, f_cmd, v.f, v.u)
    if not monitor.finite_inputs(v.u):
        return alive(ST_NONFINITE, w, v, judge, r, f_cmd, diag)
    if judge.judged:
        monitor.actuation(judge.m, k, v.f, v.u, judge.u_prev, clipped)
    _record(judge.rec, judge.slot, judge.rec_every, k, t, v.meas, r, diag, v.u, v.f, v.d)
    if k < nstep:
        plants.advance(
            *(w.plant_code, v.ps, w.plant, v.u, t, w.seed, w.dt, w.nsub),
            *(w.body, w.dist_code, w.dist, w.src, v.d, v.pwork),
        )
        plants.measure(w.plant_code, v.ps, v.meas)
    return alive(ST_OK, w, v, judge, r, f_cmd, diag)


@jit
def _record(rec, slot, rec_every, k, t, meas, r, diag, u, f, d):
    """Step k's row of run ``slot``'s recording, every ``rec_every`` steps (slot -1: not recorded); its
    view of ``rec`` is made here, where nothing else is counted."""
    if slot >= 0 and k % rec_every == 0:
        record(rec[slot, k // rec_every], t, meas, r, diag, u, f, d)
    return alive(None, rec, meas, r, diag, u, f, d)
