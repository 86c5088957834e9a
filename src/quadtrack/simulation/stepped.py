"""The kernel's loop driven from Python, one call per unit and step: for controllers written in Python.

``fly(spec, settings, controller)`` runs the step of ``simulation/step.py`` as the kernel does, through
its compiled entry points (``simulation/entry.py``), with ``controller`` in the place of the compiled
controller. Given ``quadtrack.Controller`` of the same configuration it reproduces
the kernel bit for bit (a test); given a controller of one's own it flies it on the same plant,
monitor, metrics and recorder, at Python speed.

The controller contract (``docs/python-api.md``):

- ``reset(measurement, t)``: called once, at t = 0, with the first measurement;
- ``step(t, measurement, reference) -> rotor thrusts (4,)`` at every control step; ``measurement``
  (layout MS_*, read-only) is what the sensors give, ``reference`` (4, 3) the rows x, y, z, psi with
  value, rate and acceleration;
- optionally ``diagnostics`` (N_DIAG,), read after every step: s, d_hat, the funnel the controller
  holds itself to, the attitude references phi_d, theta_d, psi_d... (layout DG_*). Where it reports no
  funnel (NaN), or has no diagnostics at all, the monitor judges the run against the configuration's
  prescribed funnel; without them phi and theta are measured against no reference (those figures are
  then null);
- optionally ``status`` (int, layout ST_*), read after every step: not ST_OK ends the run.
"""

import numpy as np

from ..core.layout import N_DIAG, N_METRIC, N_REC, ST_OK, STATUS_NAMES
from ..core.validation import real_array, status_code
from . import entry
from .kernel import CODE_DISTURBANCE, CODE_PLANT, CODE_REFERENCE
from .run import BatchResult, RunSpec, SimSettings
from .step import Judge, World


def world(spec: RunSpec, settings: SimSettings) -> World:
    """The step's ``World`` of ``spec`` under ``settings``."""
    codes = spec.structure
    return entry.run_world(
        codes[CODE_PLANT],
        codes[CODE_REFERENCE],
        codes[CODE_DISTURBANCE],
        spec.plant,
        spec.ref,
        spec.dist,
        spec.noise,
        spec.seed,
        settings.dt,
        settings.n_sub,
    )


def fly(spec: RunSpec, settings: SimSettings, controller, record: bool = True) -> BatchResult:
    """Simulate one run of ``spec`` with ``controller`` (the module's contract) in the place of the
    compiled controller; the same result type as ``run.simulate``."""
    dt, nstep, every = settings.dt, settings.n_steps, settings.record_every
    m, status = np.zeros((1, N_METRIC)), np.zeros(1, dtype=np.int64)
    records = np.zeros((1 if record else 0, nstep // every + 1, N_REC))
    w = world(spec, settings)
    v = entry.run_vehicle(w.delay, w.with_sensors)
    judge = Judge(
        True, m[0], spec.funnel, np.zeros(6, dtype=np.bool_), np.zeros(4), records, 0 if record else -1, every
    )
    r, seen = np.zeros((4, 3)), v.seen
    prescribed = np.zeros(N_DIAG)
    entry.run_start(w, v, spec.x0)
    controller.reset(seen, 0.0)
    entry.monitor_start(m[0])
    code, k = ST_OK, 0
    for k in range(nstep + 1):
        code = entry.run_perceive(w, v, k, r)
        if code != ST_OK:
            break
        f_cmd = real_array("controller.step's return (4 rotor thrusts)", controller.step(k * dt, seen, r), (4,))
        diag = getattr(controller, "diagnostics", None)
        if diag is None:  # nothing known but the prescribed funnel
            prescribed[:] = np.nan
            diag = entry.monitor_prescribe(k * dt, spec.funnel, prescribed)
        else:
            diag = real_array("controller.diagnostics", diag, (N_DIAG,))
        said = status_code("controller.status", getattr(controller, "status", ST_OK), STATUS_NAMES)
        code = entry.run_act(w, v, judge, k, nstep, r, f_cmd, diag, said)
        if code != ST_OK:
            break
    entry.monitor_finish(m[0], code, k * dt)
    status[0] = code
    return BatchResult(m, status, records, (0,) if record else (), settings)
