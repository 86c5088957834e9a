"""The two-loop cascade controller as a unit: ``setup``, ``reset`` and ``step`` over explicit arrays
(controller-math sections 2-7).

One step at time t, from the measurement (layout MS_*) and the reference (4 x 3: rows x, y, z, psi;
columns value, rate, acceleration):

  outer loop (x, y, z) -> virtual inputs -> phi_d, theta_d, U1 (``model.attitude.extract``)
  -> command filter -> inner loop (phi, theta, psi) -> U2..U4 -> rotor thrust commands (the belief's
  allocation) -> the U the controller believes the rotors produce (its belief's rotor limits)
  -> observers, reaching-law states and command filter stepped by Euler to t + dt.

Every piece of the loops is chosen by a code of ``codes`` (the run's ``Structure``): the error transform
and reaching law of each loop and the inner loop's attitude errors; the numbers are the gain rows
``gains`` (6, N_GAIN) and the settings ``cfg`` (layout K_*, from ``setup``). Everything the controller
carries from one step to the next is in ``state`` (layout CS_*); what it computed is returned in
``diag`` (layout DG_*) for the monitor and the recorder. The same compiled functions serve the batch
kernel and Python callers (``quadtrack.Controller``).
"""

import math

import numpy as np

from ..jit import jit
from ..layout import (
    C_FILTER_WN,
    C_TILT_MAX,
    C_UZ_MIN,
    CS_FILTER,
    CS_T0,
    CS_ZLAW,
    CS_ZOBS,
    DG_ATT,
    DG_DHAT,
    DG_E,
    DG_LIMITED,
    DG_RHO,
    DG_S,
    DG_U,
    G_DMINUS,
    G_DPLUS,
    G_KAPPA,
    G_LOBS,
    G_RHO0,
    G_RHOINF,
    K_BODY,
    K_CTRL,
    K_DT,
    K_GIN,
    K_MODEL,
    K_TAN_TILT,
    MS_EULER,
    MS_R,
    MS_VEL,
    N_CTRL,
    N_PLANT,
    P_ARM,
    P_FMAX,
    P_FMIN,
    P_KYAW,
    ST_FUNNEL_EXIT,
    ST_GAIN_OVERFLOW,
    ST_NONFINITE,
    ST_OK,
)
from ..model.allocation import inputs_from_thrusts, limit_thrusts, thrusts_from_inputs
from ..model.attitude import extract
from ..model.dynamics import drift, input_gain, rigid_body
from . import command_filter, observer
from .channel import control
from .funnel import TR_FUNNEL, bound_ratio, performance_from_decay
from .geometric import attitude_errors, collective_thrust

# Slots of ``codes`` the cascade reads (simulation.kernel.Structure).
CODE_OUTER_TRANSFORM, CODE_OUTER_LAW, CODE_INNER_TRANSFORM, CODE_INNER_LAW, CODE_ATTITUDE = 0, 1, 2, 3, 6


@jit
def setup(ctrl, model, dt, cfg):
    """The settings ``cfg`` (layout K_*) of a controller with loop settings ``ctrl`` (layout C_*), the
    belief ``model`` (layout P_*) and control period dt: what ``step`` needs, computed once."""
    for i in range(N_CTRL):
        cfg[K_CTRL + i] = ctrl[i]
    for i in range(N_PLANT):
        cfg[K_MODEL + i] = model[i]
    body = rigid_body(model)
    for i in range(8):
        cfg[K_BODY + i] = body[i]
    for c in range(6):
        cfg[K_GIN + c] = input_gain(model, c)
    cfg[K_DT] = dt
    cfg[K_TAN_TILT] = math.tan(ctrl[C_TILT_MAX])


@jit
def _belief(cfg):
    """The belief's ``dynamics.rigid_body`` constants, as ``setup`` stored them."""
    b = K_BODY
    return cfg[b], cfg[b + 1], cfg[b + 2], cfg[b + 3], cfg[b + 4], cfg[b + 5], cfg[b + 6], cfg[b + 7]


@jit
def reset(gains, state, meas, t0):
    """The state at time t0 for a vehicle measured ``meas``: integrals at 0, the command filter on the
    measured roll and pitch at rest, and every observer at rest, z(0) = -L x2(0) so that d_hat(0) = 0
    (controller-math section 7)."""
    state[:] = 0.0
    for c in range(6):
        state[CS_ZOBS + c] = -gains[c, G_LOBS] * meas[MS_VEL + c]
    state[CS_FILTER] = meas[MS_EULER]
    state[CS_FILTER + 2] = meas[MS_EULER + 1]
    state[CS_T0] = t0


@jit
def funnels(t, gains, out):
    """Every channel's (rho, rho', rho'') at time t into ``out`` (6, 3), evaluating exp(-kappa t) once
    for consecutive channels with the same kappa."""
    kappa, decay = math.nan, 0.0
    for c in range(6):
        if gains[c, G_KAPPA] != kappa:
            kappa = gains[c, G_KAPPA]
            decay = math.exp(-kappa * t)
        out[c, 0], out[c, 1], out[c, 2] = performance_from_decay(decay, gains[c, G_RHO0], gains[c, G_RHOINF], kappa)


@jit
def _failure(codes, e_seen, fun, gains):
    """Why a control law gave up: an error it saw was not a number (a non-finite measurement or
    reference), or left the funnel of a funnel-transformed loop, or else a gain was about to overflow."""
    for c in range(6):
        if not math.isfinite(e_seen[c]):
            return ST_NONFINITE
    for c in range(6):
        if codes[CODE_OUTER_TRANSFORM if c < 3 else CODE_INNER_TRANSFORM] == TR_FUNNEL:
            if bound_ratio(e_seen[c], fun[c, 0], gains[c, G_DPLUS], gains[c, G_DMINUS]) >= 1.0:
                return ST_FUNNEL_EXIT
    return ST_GAIN_OVERFLOW


@jit
def workspace():
    """Scratch arrays of ``step``: funnels (6, 3), drift (6), errors (6), attitude references and errors
    (3, 3) each, the geometric errors' rotations (18), virtual inputs (3), U (4), the believed rotor
    thrusts (4) and U (4)."""
    return (
        np.zeros((6, 3)),
        np.zeros(6),
        np.zeros(6),
        np.zeros((3, 3)),
        np.zeros((3, 3)),
        np.zeros(18),
        np.zeros(3),
        np.zeros(4),
        np.zeros(4),
        np.zeros(4),
    )


@jit
def _channel(c, transform, law, e, ed, xdd, gains, cfg, state, meas, fun, fm, diag):
    """Channel c's input for the error e, its rate ed and the reference acceleration xdd under the loop's
    transform and law (``channel.control``), with the observer's estimate; its s and d_hat into ``diag``
    and its reaching-law state stepped by Euler. Returns ``(u, ok)``."""
    d_hat = observer.estimate(state[CS_ZOBS + c], meas[MS_VEL + c], gains[c, G_LOBS])
    u, s, z_rate, ok = control(
        transform,
        law,
        e,
        ed,
        xdd,
        (fun[c, 0], fun[c, 1], fun[c, 2]),
        fm[c],
        cfg[K_GIN + c],
        d_hat,
        gains[c],
        state[CS_ZLAW + c],
    )
    diag[DG_DHAT + c], diag[DG_S + c] = d_hat, s
    state[CS_ZLAW + c] += cfg[K_DT] * z_rate
    return u, ok


@jit
def step(codes, gains, cfg, state, t, meas, r, f_cmd, diag, work):
    """One control step at time t: rotor thrust commands into ``f_cmd`` (4), diagnostics into ``diag``,
    ``state`` advanced to t + dt. Returns ST_OK, or why the law gave up (ST_FUNNEL_EXIT,
    ST_GAIN_OVERFLOW; ``f_cmd`` is then meaningless). ``work`` is ``workspace()``."""
    fun, fm, e_seen, att, att_err, att_work, v, u, f_seen, u_seen = work
    outer_tr, outer_law = codes[CODE_OUTER_TRANSFORM], codes[CODE_OUTER_LAW]
    inner_tr, inner_law = codes[CODE_INNER_TRANSFORM], codes[CODE_INNER_LAW]
    att_code = codes[CODE_ATTITUDE]
    wn, dt = cfg[K_CTRL + C_FILTER_WN], cfg[K_DT]
    drift(meas, _belief(cfg), fm)
    funnels(t - state[CS_T0], gains, fun)
    # --- outer loop: x, y, z -> virtual inputs (controller-math sections 3-6) ---
    ok = True
    for c in range(3):
        e_seen[c] = meas[c] - r[c, 0]
        v[c], ok_c = _channel(
            c,
            outer_tr,
            outer_law,
            e_seen[c],
            meas[MS_VEL + c] - r[c, 1],
            r[c, 2],
            gains,
            cfg,
            state,
            meas,
            fun,
            fm,
            diag,
        )
        ok = ok and ok_c
    phi_cmd, theta_cmd, u[0], limited = extract(v[0], v[1], v[2], r[3, 0], cfg[K_CTRL + C_UZ_MIN], cfg[K_TAN_TILT])
    u[0] = collective_thrust(att_code, u[0], phi_cmd, theta_cmd, r[3, 0], meas)
    phi_f, phi_fd, theta_f, theta_fd = (
        state[CS_FILTER],
        state[CS_FILTER + 1],
        state[CS_FILTER + 2],
        state[CS_FILTER + 3],
    )
    att[0, 0], att[0, 1], att[0, 2] = phi_f, phi_fd, command_filter.acceleration(phi_f, phi_fd, phi_cmd, wn)
    att[1, 0], att[1, 1] = theta_f, theta_fd
    att[1, 2] = command_filter.acceleration(theta_f, theta_fd, theta_cmd, wn)
    att[2, 0], att[2, 1], att[2, 2] = r[3, 0], r[3, 1], r[3, 2]
    # --- inner loop: phi, theta, psi -> U2..U4 ---
    attitude_errors(att_code, meas, att, att_work, att_err)
    for j in range(3):
        c = 3 + j
        e_seen[c] = att_err[j, 0]
        u[1 + j], ok_c = _channel(
            c, inner_tr, inner_law, att_err[j, 0], att_err[j, 1], att_err[j, 2], gains, cfg, state, meas, fun, fm, diag
        )
        ok = ok and ok_c
    for c in range(6):
        diag[DG_RHO + c] = fun[c, 0]
        diag[DG_E + c] = e_seen[c]
    for j in range(3):
        diag[DG_ATT + j] = att[j, 0]
    for i in range(4):
        diag[DG_U + i] = u[i]
    diag[DG_LIMITED] = 1.0 if limited else 0.0
    # --- rotors: thrusts by the belief's allocation; the U the belief's rotor limits let through ---
    arm, kyaw = cfg[K_MODEL + P_ARM], cfg[K_MODEL + P_KYAW]
    thrusts_from_inputs(u, arm, kyaw, f_cmd)
    for i in range(4):
        f_seen[i] = f_cmd[i]
    limit_thrusts(f_seen, cfg[K_MODEL + P_FMIN], cfg[K_MODEL + P_FMAX])
    inputs_from_thrusts(f_seen, arm, kyaw, u_seen)
    # --- observers see the input the controller believes acted (controller-math section 7) ---
    for c in range(6):
        if c < 3:
            gu = u_seen[0] * cfg[K_GIN] * meas[MS_R + 2 + 3 * c]  # U1 / m times the thrust axis
        else:
            gu = u_seen[c - 2] * cfg[K_GIN + c]
        z = state[CS_ZOBS + c]
        state[CS_ZOBS + c] = z + dt * observer.state_rate(z, meas[MS_VEL + c], fm[c], gu, gains[c, G_LOBS])
    state[CS_FILTER], state[CS_FILTER + 1] = command_filter.step(phi_f, phi_fd, phi_cmd, wn, dt)
    state[CS_FILTER + 2], state[CS_FILTER + 3] = command_filter.step(theta_f, theta_fd, theta_cmd, wn, dt)
    if not ok:
        return _failure(codes, e_seen, fun, gains)
    return ST_OK
