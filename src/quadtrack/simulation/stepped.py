"""The kernel's loop driven from Python, one call per unit and step: for controllers written in Python.

``fly(spec, settings, controller)`` runs the units of ``kernel._simulate`` in the same order on the
same arrays, through their compiled entry points (``simulation/entry.py``), with ``controller`` in the
place of the compiled cascade. Given ``quadtrack.Controller`` of the same configuration it reproduces
the kernel bit for bit (a test); given a controller of one's own it flies it on the same plant,
monitor, metrics and recorder, at Python speed.

The controller contract (``docs/python-api.md``):

- ``reset(measurement, t)``: called once, at t = 0, with the first measurement;
- ``step(t, measurement, reference) -> rotor thrusts (4,)`` at every control step; ``measurement``
  (layout MS_*, read-only) is what the sensors give, ``reference`` (4, 3) the rows x, y, z, psi with
  value, rate and acceleration;
- optionally ``diagnostics`` (N_DIAG,), read after every step: s, d_hat, the funnel the controller
  holds itself to, the attitude references phi_d, theta_d, psi_d... (layout DG_*). Without it the
  monitor judges the run against the configuration's prescribed funnel, with phi and theta measured
  against no reference (those figures are then null);
- optionally ``status`` (int, layout ST_*), read after every step: not ST_OK ends the run.
"""

import math

import numpy as np

from ..layout import (
    DG_RHO,
    N_DIAG,
    N_MEAS,
    N_METRIC,
    N_OBSERVABLE,
    N_PLANT_STATE,
    N_REC,
    P_DELAY,
    ST_NONFINITE,
    ST_OK,
)
from . import entry
from .kernel import CODE_DISTURBANCE, CODE_PLANT, CODE_REFERENCE
from .run import BatchResult, RunSpec, SimSettings
from .sensors import sensed


class _Prescribed:
    """Diagnostics for a controller without its own: the prescribed funnel, nothing else known."""

    def __init__(self, gains):
        self.gains, self.diag, self.fun = gains, np.full(N_DIAG, math.nan), np.zeros((6, 3))

    def at(self, t):
        entry.funnel_bounds(t, self.gains, self.fun)
        self.diag[DG_RHO : DG_RHO + 6] = self.fun[:, 0]
        return self.diag


def thrusts(f) -> np.ndarray:
    """A controller's output as the (4,) float array the actuators take; ValueError otherwise."""
    f = np.asarray(f, dtype=np.float64)
    if f.shape != (4,):
        raise ValueError(f"a controller's step must return 4 rotor thrusts, got shape {f.shape}")
    return f


def fly(spec: RunSpec, settings: SimSettings, controller, record: bool = True) -> BatchResult:
    """Simulate one run of ``spec`` with ``controller`` (the module's contract) in the place of the
    compiled cascade; the same result type as ``run.simulate``."""
    codes = spec.structure
    plant_code, ref_code, dist_code = codes[CODE_PLANT], codes[CODE_REFERENCE], codes[CODE_DISTURBANCE]
    dt, nstep, nsub, every = settings.dt, settings.n_steps, settings.n_sub, settings.record_every
    m, status = np.zeros((1, N_METRIC)), np.zeros(1, dtype=np.int64)
    records = np.zeros((1 if record else 0, nstep // every + 1, N_REC))
    ps, meas = np.zeros(N_PLANT_STATE), np.zeros(N_MEAS)
    delay = int(spec.plant[P_DELAY])
    with_sensors = sensed(spec.noise, delay)
    seen = np.zeros(N_MEAS) if with_sensors else meas
    history = np.zeros((delay + 1, N_OBSERVABLE))
    r, d = np.zeros((4, 3)), np.zeros(6)
    f, u, u_prev = np.zeros(4), np.zeros(4), np.zeros(4)
    out = np.zeros(6, dtype=np.bool_)
    prescribed = None if hasattr(controller, "diagnostics") else _Prescribed(spec.gains)
    entry.disturbance_at(dist_code, 0.0, spec.dist, d)
    entry.plant_reset(plant_code, spec.x0, ps, meas)
    if with_sensors:
        entry.sensed_measurement(plant_code, meas, spec.noise, spec.seed, 0, delay, history, seen)
    controller.reset(seen, 0.0)
    entry.monitor_start(m[0])
    code, k = ST_OK, 0
    for k in range(nstep + 1):
        t = k * dt
        code = entry.monitor_status(meas)
        if code != ST_OK:
            break
        if with_sensors and k > 0:
            entry.sensed_measurement(plant_code, meas, spec.noise, spec.seed, k, delay, history, seen)
        entry.reference_at(ref_code, t, spec.ref, r)
        f_cmd = thrusts(controller.step(t, seen, r))
        diag = controller.diagnostics if prescribed is None else prescribed.at(t)
        code = int(getattr(controller, "status", ST_OK))
        entry.monitor_sample(m[0], k, t, meas, r, diag, spec.gains, out)
        if code != ST_OK:
            break
        clipped = entry.plant_actuate(plant_code, ps, spec.plant, f_cmd, f, u)
        if not entry.monitor_actuation(m[0], k, f, u, u_prev, clipped):
            code = ST_NONFINITE
            break
        if record and k % every == 0:
            entry.record_row(records[0, k // every], t, meas, r, diag, u, f, d)
        if k == nstep:
            break
        entry.plant_advance(plant_code, ps, u, t, dt, nsub, spec.plant, spec.seed, dist_code, spec.dist, d, meas)
    entry.monitor_finish(m[0], code, k * dt)
    status[0] = code
    return BatchResult(m, status, records, (0,) if record else (), settings)
