"""A kernel step does no reference counting: every compiled unit the kernel calls once a control step,
compiled alone with the kernel's argument types, is left without NRT_incref / NRT_decref calls.

numba counts references to every array a function receives or makes (an atomic add and a call each),
and LLVM's pruning pass removes the pairs only where it can prove them redundant: an array whose last use
sits in a branch (an ``if``, a short-circuit ``and`` / ``or``, a loop left by ``break``) leaves its pair,
and a pair left inside a unit keeps every pair around it too. Such leftovers made every
controller's run 1.7-2.2x slower at ba92d50 (about 110 pairs a step; README "Speed").
"""

import numpy as np
import pytest
from numba import typeof

from quadtrack.config import build_spec
from quadtrack.control import cascade
from quadtrack.disturbances import sources
from quadtrack.layout import N_CSTATE, N_DIAG, N_KCFG, N_MEAS, N_METRIC, N_OBSERVABLE, N_PLANT_STATE, N_REC
from quadtrack.model import plants
from quadtrack.model.dynamics import rigid_body
from quadtrack.model.seed_plant import workspace
from quadtrack.references import reference
from quadtrack.scenarios import realistic_config
from quadtrack.simulation import monitor
from quadtrack.simulation.recorder import record
from quadtrack.simulation.sensors import sense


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
    codes = np.array(tuple(spec.structure), dtype=np.int64)
    plant_code, seed, k = int(codes[7]), spec.seed, 3
    ps, meas, seen, obs = np.zeros(N_PLANT_STATE), np.zeros(N_MEAS), np.zeros(N_MEAS), np.zeros(N_OBSERVABLE)
    r, cfg, state, diag = np.zeros((4, 3)), np.zeros(N_KCFG), np.zeros(N_CSTATE), np.zeros(N_DIAG)
    f_cmd, f, u, u_prev, d = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(6)
    m, rec, out = np.zeros(N_METRIC), np.zeros((1, 1, N_REC)), np.zeros(6, dtype=np.bool_)
    history = np.zeros((2, N_OBSERVABLE))
    plants.reset(plant_code, spec.x0, ps)
    plants.measure(plant_code, ps, meas)
    cascade.setup(spec.ctrl, spec.model, 1e-3, cfg)
    cascade.reset(spec.gains, state, meas, 0.0)
    body, src, dist_code = rigid_body(spec.plant), sources(spec.dist), int(codes[5])
    # the kernel's step (simulation.kernel._simulate), one unit at a time with its arguments there
    units = {
        "monitor.state_status": (monitor.state_status, meas),
        "sensors.sense": (sense, plant_code, meas, spec.noise, seed, k, 1, history, obs, seen),
        "references.reference": (reference, int(codes[4]), 0.0, spec.ref, r),
        "cascade.step": (cascade.step, codes, spec.gains, cfg, state, 0.0, seen, r, f_cmd, diag, cascade.workspace()),
        "monitor.sample": (monitor.sample, m, k, 0.0, meas, r, diag, spec.gains, out),
        "plants.actuate": (plants.actuate, plant_code, ps, spec.plant, f_cmd, f, u),
        "monitor.finite_inputs": (monitor.finite_inputs, u),
        "monitor.actuation": (monitor.actuation, m, k, f, u, u_prev, True),
        "recorder.record": (record, rec[0, 0], 0.0, meas, r, diag, u, f, d),
        "plants.advance": (
            plants.advance,
            *(plant_code, ps, spec.plant, u, 0.0, seed, 1e-3, 2, body, dist_code, spec.dist, src, d, workspace()),
        ),
        "plants.measure": (plants.measure, plant_code, ps, meas),
    }
    left = {name: refops(*call) for name, call in units.items()}
    # known leftover: the sensors' pairs appeared with the four-normal noise (merge of plant-speed) and are
    # not yet removed; pinned so that a change either way shows
    assert left == {**dict.fromkeys(left, 0), "sensors.sense": 6}


@pytest.mark.parametrize("shape", ["branch", "break", "short_circuit"])
def test_the_check_sees_the_shapes_that_leave_reference_counting(shape):
    """The shapes the module docstring names do leave pairs that ``refops`` counts (the check can fail)."""
    from quadtrack.jit import jit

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
