"""The compiled controllers, chosen by code as the plants are: one module and one record each.

A compiled controller is a module with the lengths of its three arrays and four compiled functions
(``docs/architecture.md``, "A controller"):

- ``N_PARAM``, ``N_CFG``, ``N_MEMORY``: the lengths it uses of its parameter row (a run carries
  ``N_CPARAM``, the longest), of its settings and of the state it carries from step to step;
- ``REPORTS_FUNNEL``: whether its step reports the funnel it holds itself to (DG_RHO, DG_BOUND); when
  False the monitor writes the run's prescribed funnel into DG_RHO after each step;
- ``setup(params, model, dt, cfg)``: its settings from its parameter row, the belief ``model`` (layout
  P_*) and the control period, computed once;
- ``reset(params, cfg, state, meas, t0)``: its state at time t0 for the measurement ``meas`` (MS_*);
- ``step(params, cfg, state, t, meas, r, f_cmd, diag, work) -> status``: rotor thrust commands into
  ``f_cmd`` (4) within the belief's rotor thrust range (P_FMIN, P_FMAX), whether it clipped them into
  DG_SATURATED, the other diagnostics into ``diag`` (layout DG_*, NaN where it has none), the state
  advanced to t + dt; returns ST_OK or why it gave up;
- ``workspace(params)``: its scratch arrays for the parameter row ``params``, of any shape (made once
  per run by the kernel; views of ``params`` made here cost the step nothing);
- ``row(design, ctrl, model)`` (Python): the parameter row of a ``design.Design`` whose loops are its
  own (their ``MODULE`` names it), with the cascade's loop settings ``ctrl``, on the belief ``model``.

The kernel flies each one in its own copy of the run's loop (``simulation/kernel.py``), so its
arrays can be of its own shapes; the dispatches below, derived from the records, serve Python
(``simulation/entry.py``) with a fresh workspace per call. An unknown code gives NaN.
"""

import math
import types

import numpy as np

from ..core.jit import jit
from ..core.layout import ST_NONFINITE
from ..core.piece import Piece, Table, dispatcher
from . import cascade, lqr


@jit
def _unknown_setup(params, model, dt, cfg):
    cfg[:] = math.nan


@jit
def _unknown_reset(params, cfg, state, meas, t0):
    state[:] = math.nan


@jit
def _unknown_step(params, cfg, state, t, meas, r, f_cmd, diag):
    f_cmd[:] = math.nan
    return ST_NONFINITE


def _step_with_workspace(params, cfg, state, t, meas, r, f_cmd, diag):
    return step(params, cfg, state, t, meas, r, f_cmd, diag, workspace(params))  # noqa: F821 - the copy's globals


def _with_workspace(module):
    """``module.step`` with a fresh ``module.workspace(params)``: one signature for every controller (a copy of
    ``_step_with_workspace`` whose globals name that module's functions)."""
    scope = {"__name__": __name__, "step": module.step, "workspace": module.workspace}
    return jit(types.FunctionType(_step_with_workspace.__code__, scope, f"step_{module.__name__.rsplit('.', 1)[-1]}"))


CONTROLLER = "controller"
CONTROLLERS = Table(
    CONTROLLER,
    (
        Piece(
            CONTROLLER,
            "cascade",
            0,
            _with_workspace(cascade),
            "the two-loop cascade of per-channel laws: error transform, surface, reaching law, observer",
            module=cascade,
        ),
        Piece(
            CONTROLLER,
            "lqr",
            1,
            _with_workspace(lqr),
            "an LQR about hover of the belief, in the heading frame, with feed-forward (control/lqr.py)",
            module=lqr,
        ),
    ),
    _unknown_step,
)
"""The registry records of the compiled controllers: each names its module (the record's function is its
``step`` with a fresh workspace)."""

CASCADE = CONTROLLERS.by_name("cascade").code
"""The code of the two-loop cascade, which flies every design of the configuration."""

MODULES = {p.code: p.module for p in CONTROLLERS.pieces if p.module is not None}
"""Each compiled controller's module, by code."""
assert len(MODULES) == len(CONTROLLERS.pieces), "every controller record names its module"

N_CPARAM = max(m.N_PARAM for m in MODULES.values())
"""Length of a run's controller parameter row: the longest any controller uses."""


def param_row(params) -> np.ndarray:
    """A controller's parameters (at most N_CPARAM) as a run's row: zero beyond them."""
    params = np.asarray(params, dtype=np.float64).reshape(-1)
    if params.shape[0] > N_CPARAM:
        raise ValueError(f"a controller's parameter row has at most {N_CPARAM} values, got {params.shape[0]}")
    row = np.zeros(N_CPARAM)
    row[: params.shape[0]] = params
    return row


N_CCFG = max(m.N_CFG for m in MODULES.values())
"""Length of the settings array Python callers hold: the longest any controller uses."""
N_CMEMORY = max(m.N_MEMORY for m in MODULES.values())
"""Length of the state array Python callers hold: the longest any controller uses."""

setup = dispatcher({code: m.setup for code, m in MODULES.items()}, _unknown_setup)
"""``setup(code, params, model, dt, cfg)``: the settings of controller ``code``."""
reset = dispatcher({code: m.reset for code, m in MODULES.items()}, _unknown_reset)
"""``reset(code, params, cfg, state, meas, t0)``: the state of controller ``code`` at t0."""
step = CONTROLLERS.dispatch
"""``step(code, params, cfg, state, t, meas, r, f_cmd, diag)``: one step of controller ``code`` with a
fresh workspace; returns its status."""
