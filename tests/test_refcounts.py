"""A kernel step does no reference counting: every compiled unit the kernel calls once a control step,
compiled alone with the kernel's argument types, is left without NRT_incref / NRT_decref calls.

numba counts references to every array a function receives or makes (an atomic add and a call each),
and LLVM's pruning pass removes the pairs only where it can prove them redundant: an array whose last use
sits in a branch (an ``if``, a short-circuit ``and`` / ``or``, a loop left by ``break``) leaves its pair,
and a pair left inside a unit keeps every pair around it too. Such leftovers made every
controller's run 1.7-2.2x slower (about 110 pairs a step).
"""

import numpy as np
import pytest
from numba import typeof

from quadtrack.config import build_spec
from quadtrack.control import cascade
from quadtrack.core.layout import N_DIAG, N_MEAS, N_METRIC, N_OBSERVABLE, N_REC
from quadtrack.model import plants
from quadtrack.model.dynamics import rigid_body
from quadtrack.model.plants import N_PLANT_STATE, workspace
from quadtrack.scenario.disturbances import sources
from quadtrack.scenario.references import reference
from quadtrack.simulation import monitor, step
from quadtrack.simulation.recorder import record
from quadtrack.simulation.sensors import sense
from quadtrack.studies.paper import realistic_config


def refops(unit, *args) -> int:
    """Reference-count calls in the unit's own compiled function (not its Python wrapper) for the
    argument types of ``args`` (other tests may compile it for others), called with them first."""
    unit(*args)
    module = unit.inspect_llvm(tuple(typeof(a) for a in args))
    own = [
        f
        for f in module.split("\ndefine ")[1:]
        if not any(w in f.split("(", 1)[0] for w in ("cpython", "cfunc", "NRT_"))
    ]
    assert len(own) == 1
    return own[0].count("@NRT_incref(") + own[0].count("@NRT_decref(")


def test_every_unit_of_a_step_is_free_of_reference_counting():
    spec = build_spec(realistic_config("disturbed"))  # every code a unit dispatches on is compiled in
    s = spec.structure
    plant_code, seed, k, dt = s.plant, spec.seed, 3, 1e-3
    ps, meas, seen, obs = np.zeros(N_PLANT_STATE), np.zeros(N_MEAS), np.zeros(N_MEAS), np.zeros(N_OBSERVABLE)
    r, cfg, state, diag = np.zeros((4, 3)), np.zeros(cascade.N_CFG), np.zeros(cascade.N_MEMORY), np.zeros(N_DIAG)
    f_cmd, f, u, u_prev, d = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(6)
    m, rec, out = np.zeros(N_METRIC), np.zeros((1, k + 1, N_REC)), np.zeros(6, dtype=np.bool_)
    history = np.zeros((2, N_OBSERVABLE))
    plants.reset(plant_code, spec.x0, ps)
    plants.measure(plant_code, ps, meas)
    cascade.setup(spec.params, spec.model, dt, cfg)
    cascade.reset(spec.params, cfg, state, meas, 0.0)
    body, src = rigid_body(spec.plant), sources(spec.dist)
    w = step.world(plant_code, s.reference, s.disturbance, spec.plant, spec.ref, spec.dist, spec.noise, seed, dt, 2)
    v = step.vehicle(w.delay, w.with_sensors)
    judge = step.Judge(True, m, spec.funnel, out, u_prev, rec, 0, 1)
    step.start(w, v, spec.x0)
    # the kernel's step (simulation.kernel._run): its two composites, then one leaf unit at a time
    units = {
        "step.perceive": (step.perceive, w, v, k, r),
        "cascade.step": (
            cascade.step,
            spec.params,
            cfg,
            state,
            0.0,
            seen,
            r,
            f_cmd,
            diag,
            cascade.workspace(spec.params),
        ),
        "monitor.prescribe": (monitor.prescribe, 0.0, spec.funnel, diag),
        "step.act": (step.act, w, v, judge, k, 10, r, f_cmd, diag, 0),
        "monitor.state_status": (monitor.state_status, meas),
        "sensors.sense": (sense, plant_code, meas, spec.noise, seed, k, 1, history, obs, seen),
        "references.reference": (reference, s.reference, 0.0, spec.ref, r),
        "monitor.sample": (monitor.sample, m, k, 0.0, meas, r, diag, spec.funnel, out),
        "plants.actuate": (plants.actuate, plant_code, ps, spec.plant, f_cmd, f, u),
        "monitor.finite_inputs": (monitor.finite_inputs, u),
        "monitor.actuation": (monitor.actuation, m, k, f, u, u_prev, True),
        "recorder.record": (record, rec[0, 0], 0.0, meas, r, diag, u, f, d),
        "plants.advance": (
            plants.advance,
            *(plant_code, ps, spec.plant, u, 0.0, seed, dt, 2, body, s.disturbance, spec.dist, src, d, workspace()),
        ),
        "plants.measure": (plants.measure, plant_code, ps, meas),
    }
    left = {name: refops(*call) for name, call in units.items()}
    # known leftover: the sensors' pairs, which came with the four-normal noise (its cosine tables are
    # global arrays); inlined into the perception step they keep its arguments' pairs too (a pair per
    # array of World and Vehicle, or two, as the types it was compiled for before differ). Pinned so that
    # a change either way shows.
    perceive = left.pop("step.perceive")
    assert left == {**dict.fromkeys(left, 0), "sensors.sense": 6}
    assert perceive in (28, 56)


@pytest.mark.parametrize("shape", ["branch", "break", "short_circuit"])
def test_the_check_sees_the_shapes_that_leave_reference_counting(shape):
    """The shapes the module docstring names do leave pairs that ``refops`` counts (the check can fail)."""
    from quadtrack.core.jit import jit

    @jit
    def branch(a, b, x):
        y = a[0]
        if x > 0.0:
            b[0] = y  # b's last use in a branch
        return y

    @jit
    def loop_with_break(a, b, x):
        for _ in range(2):
            a[0] += x
            if a[0] > 3.0:
                break
            b[0] = 1.0
        return a[1]

    @jit
    def short_circuit(a, b):
        return b[0] > 0.0 or a[0] > 0.0 or a[1] > 0.0

    a, b = np.zeros(3), np.zeros(3)
    call = {
        "branch": (branch, a, b, 1.0),
        "break": (loop_with_break, a, b, 1.0),
        "short_circuit": (short_circuit, a, b),
    }
    assert refops(*call[shape]) > 0
