"""The two-loop cascade controller as a unit: ``setup``, ``reset`` and ``step`` over explicit arrays
(controller-math sections 2-7).

One step at time t, from the measurement (layout MS_*) and the reference (4 x 3: rows x, y, z, psi;
columns value, rate, acceleration):

  outer loop (x, y, z) -> virtual inputs -> phi_d, theta_d, U1 (``model.attitude.extract``)
  -> command filter -> inner loop (phi, theta, psi; with INDI, its filters stepped first: control/indi.py)
  -> U2..U4 (on the attitude or ctbr interface, the vehicle firmware's loops' instead: control/firmware.py)
  -> rotor thrust commands (the belief's allocation, mixed into its belief's rotor thrust range)
  -> the U those thrusts give -> INDI's actuator models, observers, reaching-law states and command
  filter stepped to t + dt.

Every piece of the loops is chosen by a code of its parameter row ``params`` (layout CP_*, ``pack``): the
error transform and reaching law of each loop and the inner loop's attitude errors; the numbers are its
loop settings and the gain rows (6, N_GAIN) of the same row, and the settings ``cfg`` (layout K_*, from
``setup``). Everything the controller
carries from one step to the next is in ``state`` (layout CS_*); what it computed is returned in
``diag`` (layout DG_*) for the monitor and the recorder. The same compiled functions serve the batch
kernel and Python callers (``quadtrack.Controller``).
"""

import math

import numpy as np

from ..core.jit import alive, jit
from ..core.layout import (
    DG_ATT,
    DG_BOUND,
    DG_COMMAND,
    DG_DHAT,
    DG_E,
    DG_LIMITED,
    DG_REOPEN,
    DG_RHO,
    DG_S,
    DG_SATURATED,
    DG_U,
    MS_EULER,
    MS_OMEGA,
    MS_R,
    MS_VEL,
    N_PLANT,
    P_ARM,
    P_FMAX,
    P_FMIN,
    P_IX,
    P_KYAW,
    ST_FUNNEL_EXIT,
    ST_GAIN_OVERFLOW,
    ST_NONFINITE,
    ST_OK,
)
from ..model.allocation import PRIORITISED, inputs_from_thrusts, mix, thrusts_from_inputs
from ..model.attitude import extract, virtual_inputs
from ..model.dynamics import drift, input_gain, rigid_body
from . import command_filter, firmware, indi, observer
from .cascade_slots import (
    C_FILTER_WN,
    C_FIRMWARE,
    C_INTERFACE,
    C_MIXER,
    C_TILT_MAX,
    C_UZ_MIN,
    CS_CHI,
    CS_DU,
    CS_FILTER,
    CS_FW,
    CS_INDI,
    CS_OPENED,
    CS_T0,
    CS_TWIDE,
    CS_WIDE,
    CS_ZLAW,
    CS_ZOBS,
    G_DMINUS,
    G_DPLUS,
    G_HOLD,
    G_INDI_DELAY,
    G_INDI_TAU,
    G_INDI_WN,
    G_KAPPA,
    G_KCHI,
    G_LOBS,
    G_RECOVER,
    G_REOPEN,
    G_RHO0,
    G_RHOINF,
    G_START,
    G_WDECAY,
    K_BODY,
    K_CTRL,
    K_DT,
    K_FW,
    K_GIN,
    K_INDI,
    K_MODEL,
    K_TAN_TILT,
    N_CSTATE,
    N_CTRL,
    N_GAIN,
    N_INDI_DELAY,
    N_KCFG,
    N_KINDI,
    N_SINDI,
    SI_ACT,
    SI_LINE,
    SI_RATE,
    SI_TORQUE,
)
from .channel import control
from .funnel import TR_FUNNEL, bound_ratio, opening_width, performance_from_decay, widened
from .geometric import attitude_errors, collective_thrust
from .reaching import reaching_law

# --- the cascade's parameter row (its record's ``params``): the codes of its pieces, its loop settings
# (layout C_*), then the six channels' gain rows (layout G_*), row after row ---------------------------
CP_OUTER_TRANSFORM, CP_OUTER_LAW, CP_INNER_TRANSFORM, CP_INNER_LAW, CP_ATTITUDE = 0, 1, 2, 3, 4
CP_CTRL = 5
CP_GAINS = CP_CTRL + N_CTRL
N_PARAM = CP_GAINS + 6 * N_GAIN
N_CFG = N_KCFG
"""Length of the settings ``setup`` computes (layout K_*)."""
N_MEMORY = N_CSTATE
"""Length of the state the cascade carries from step to step (layout CS_*)."""
REPORTS_FUNNEL = True
"""The cascade reports the funnel each channel's law holds itself to (DG_RHO, DG_BOUND)."""


def row(design, ctrl, model) -> np.ndarray:
    """The parameter row of ``design`` (design.Design: its pieces' codes and gain rows) with the loop
    settings ``ctrl`` (layout C_*); the belief ``model`` enters at ``setup``."""
    return pack(tuple(design.codes().values()), ctrl, design.gain_rows())


def pack(codes, ctrl, gains) -> np.ndarray:
    """The parameter row (N_PARAM,) of the pieces' ``codes`` (outer transform, outer law, inner transform,
    inner law, attitude errors), the loop settings ``ctrl`` (layout C_*) and the gain rows ``gains`` (6, N_GAIN)."""
    row = np.zeros(N_PARAM)
    row[CP_OUTER_TRANSFORM : CP_ATTITUDE + 1] = codes
    row[CP_CTRL:CP_GAINS] = ctrl
    row[CP_GAINS:N_PARAM] = np.asarray(gains, dtype=np.float64).reshape(-1)
    return row


def settings(params) -> np.ndarray:
    """The loop settings (layout C_*) of a parameter row."""
    return np.array(params[CP_CTRL:CP_GAINS])


@jit
def gain_rows(params):
    """The six channels' gain rows (6, N_GAIN) of the parameter row: a view, no copy."""
    return params[CP_GAINS:N_PARAM].reshape((6, N_GAIN))


@jit
def setup(params, model, dt, cfg):
    """The settings ``cfg`` (layout K_*) of the controller of parameter row ``params``, the belief
    ``model`` (layout P_*) and control period dt: what ``step`` needs, computed once."""
    for i in range(N_CTRL):
        cfg[K_CTRL + i] = params[CP_CTRL + i]
    for i in range(N_PLANT):
        cfg[K_MODEL + i] = model[i]
    body = rigid_body(model)
    for i in range(8):
        cfg[K_BODY + i] = body[i]
    for c in range(6):
        cfg[K_GIN + c] = input_gain(model, c)
    cfg[K_DT] = dt
    cfg[K_TAN_TILT] = math.tan(params[CP_CTRL + C_TILT_MAX])
    for i in range(3):
        cfg[K_FW + firmware.FW_KATT + i] = params[CP_CTRL + C_FIRMWARE + i]
        cfg[K_FW + firmware.FW_J + i] = model[P_IX + i]
    cfg[K_FW + firmware.FW_DT] = dt
    gains = gain_rows(params)
    for j in range(3):
        k, wn = K_INDI + N_KINDI * j, gains[3 + j, G_INDI_WN]
        coefficients = indi.filter_coefficients(wn, dt) if wn > 0.0 else (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        for i in range(6):
            cfg[k + i] = coefficients[i]
        cfg[k + 6] = indi.lag_decay(gains[3 + j, G_INDI_TAU], dt)


@jit
def _belief(cfg):
    """The belief's ``dynamics.rigid_body`` constants, as ``setup`` stored them."""
    b = K_BODY
    return cfg[b], cfg[b + 1], cfg[b + 2], cfg[b + 3], cfg[b + 4], cfg[b + 5], cfg[b + 6], cfg[b + 7]


@jit
def reset(params, cfg, state, meas, t0):
    """The state at time t0 for a vehicle measured ``meas``: integrals at 0, the command filter on the
    measured roll and pitch at rest, every observer at rest, z(0) = -L x2(0) so that d_hat(0) = 0
    (controller-math section 7), and every INDI loop at rest too: its rate filter on the measured body
    rate, its actuator model, delay line and torque filter on the torque that holds that rate without a
    disturbance, u_0 = -f / G, so that its d_hat(0) = 0 as well (to rounding)."""
    gains = gain_rows(params)
    state[:] = 0.0
    for c in range(6):
        state[CS_ZOBS + c] = -gains[c, G_LOBS] * meas[MS_VEL + c]
    state[CS_FILTER] = meas[MS_EULER]
    state[CS_FILTER + 2] = meas[MS_EULER + 1]
    state[CS_T0] = t0
    f = np.zeros(6)
    drift(meas, _belief(cfg), f)
    for j in range(3):
        b, u0 = CS_INDI + N_SINDI * j, -f[3 + j] / cfg[K_GIN + 3 + j]
        state[b + SI_RATE] = meas[MS_OMEGA + j]
        for i in range(SI_TORQUE, N_SINDI):
            state[b + i] = u0
        state[b + SI_TORQUE + 1] = 0.0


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
def _failure(outer_tr, inner_tr, e_seen, bnd, gains):
    """Why a control law gave up: an error it saw was not a number (a non-finite measurement or
    reference), or left the funnel of a funnel-transformed loop, or else a gain was about to overflow."""
    for c in range(6):
        if not math.isfinite(e_seen[c]):
            return ST_NONFINITE
    for c in range(6):
        if (outer_tr if c < 3 else inner_tr) == TR_FUNNEL:
            if bound_ratio(e_seen[c], bnd[c, 0], gains[c, G_DPLUS], gains[c, G_DMINUS]) >= 1.0:
                return ST_FUNNEL_EXIT
    return ST_GAIN_OVERFLOW


@jit
def workspace(params):
    """Scratch arrays of ``step`` for the parameter row ``params``: its gain rows (``gain_rows``, a view
    made once per run rather than in every step, where a new array would keep numba's reference
    counting in the step), prescribed funnels and the laws' bounds (6, 3) each, drift (6), errors (6),
    attitude references and errors (3, 3) each, the geometric errors' rotations (18), virtual inputs
    (3), U (4), the rotor thrusts before the belief's limits (4) and the U of the clipped ones (4); the
    firmware's attitude reference and errors (3, 3) each, its rate setpoints (3) and its U (4)."""
    return (
        gain_rows(params),
        np.zeros((6, 3)),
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
        np.zeros((3, 3)),
        np.zeros((3, 3)),
        np.zeros(3),
        np.zeros(4),
    )


@jit
def _set_bound(c, tau, gains, state, fun, bnd):
    """Channel c's bound at funnel time tau into ``bnd``: its prescribed funnel widened by its state
    (``funnel.widened``); a leading saturation widening becomes the width that decays once it falls
    behind."""
    g = gains[c]
    width = state[CS_WIDE + c]
    if width != 0.0:
        width *= math.exp(-g[G_WDECAY] * (tau - state[CS_TWIDE + c]))
    chi1 = state[CS_CHI + c]
    fn = (fun[c, 0], fun[c, 1], fun[c, 2])
    bnd[c, 0], bnd[c, 1], bnd[c, 2], leads = widened(fn, width, g[G_WDECAY], chi1, state[CS_CHI + 6 + c], g[G_KCHI])
    if leads:
        state[CS_WIDE + c], state[CS_TWIDE + c] = abs(chi1), tau


@jit
def _reopen(c, tau, e, gains, state, fun, bnd, diag):
    """Re-open channel c's funnel from the error e (section 9): the width that gives e the share
    G_REOPEN of the bound, from tau on, with the saturation widening folded into it; reported in
    ``diag`` (DG_REOPEN)."""
    g = gains[c]
    state[CS_WIDE + c] = opening_width(e, fun[c, 0], g[G_REOPEN], g[G_DPLUS], g[G_DMINUS])
    state[CS_TWIDE + c] = tau
    state[CS_CHI + c], state[CS_CHI + 6 + c] = 0.0, 0.0
    _set_bound(c, tau, gains, state, fun, bnd)
    diag[DG_REOPEN + c] = 1.0


@jit
def _robust_channel(c, transform, law, e, ed, xdd, e_start, tau, gains, cfg, state, meas, fun, bnd, fm, diag):
    """Channel c's input (``_channel``) against its bound (section 9). Under the funnel transform: at
    the first step a funnel of the option G_START is opened so that e_start takes that share of it;
    with the option G_RECOVER, a bound that e has used up to that share is re-opened from e, and so is
    one at which the law cannot be evaluated (its exponential gain about to overflow), with the law's
    state restarted. A loop on the raw error has no funnel to open: its bound is the prescribed
    funnel. The bound goes into ``diag`` (DG_BOUND). Returns ``(u, ok)``."""
    g = gains[c]
    dp, dm = g[G_DPLUS], g[G_DMINUS]
    funnel = transform == TR_FUNNEL
    if funnel and state[CS_OPENED] == 0.0 and g[G_START] > 0.0:
        state[CS_WIDE + c] = opening_width(e_start, fun[c, 0], g[G_START], dp, dm)
        state[CS_TWIDE + c] = tau
    if funnel:
        _set_bound(c, tau, gains, state, fun, bnd)
    else:
        bnd[c, 0], bnd[c, 1], bnd[c, 2] = fun[c, 0], fun[c, 1], fun[c, 2]
    diag[DG_REOPEN + c] = 0.0
    recover = funnel and g[G_RECOVER] > 0.0
    if recover and bound_ratio(e, bnd[c, 0], dp, dm) >= g[G_RECOVER]:
        _reopen(c, tau, e, gains, state, fun, bnd, diag)
    attempts = 2 if recover and math.isfinite(e) else 1
    u, ok, attempt = 0.0, False, 0
    while not ok and attempt < attempts:  # one call site of the law: the retry is its second pass
        if attempt == 1:
            _reopen(c, tau, e, gains, state, fun, bnd, diag)
            state[CS_ZLAW + c] = 0.0
        u, ok = _channel(c, transform, law, e, ed, xdd, gains, cfg, state, meas, bnd, fm, diag)
        attempt += 1
    diag[DG_BOUND + c] = bnd[c, 0]
    return u, ok


@jit
def _saturation_step(c, delta, gains, state, dt):
    """Channel c's input shortfall delta = G (u_realised - u_commanded) (section 9): kept for the
    anti-windup (G_HOLD), and the auxiliary system of the saturation-aware widening stepped by Euler
    over dt, chi1' = chi2 - k chi1, chi2' = -k chi2 + delta; k = 0 switches it off (chi stays 0)."""
    if gains[c, G_HOLD] != 0.0:
        state[CS_DU + c] = delta
    k = gains[c, G_KCHI]
    if k > 0.0:
        chi1, chi2 = state[CS_CHI + c], state[CS_CHI + 6 + c]
        state[CS_CHI + c] = chi1 + dt * (chi2 - k * chi1)
        state[CS_CHI + 6 + c] = chi2 + dt * (delta - k * chi2)


@jit
def _channel(c, transform, law, e, ed, xdd, gains, cfg, state, meas, fun, fm, diag):
    """Channel c's input for the error e, its rate ed and the reference acceleration xdd under the loop's
    transform and law (``channel.control``), with the observer's estimate, or INDI's on an attitude
    channel with INDI on (``indi.estimate``; its observer's is then not used); its s and d_hat into
    ``diag`` and its reaching-law state stepped by Euler. Returns ``(u, ok)``."""
    on = gains[c, G_INDI_WN] > 0.0 and c >= 3
    b = CS_INDI + N_SINDI * max(c - 3, 0)  # both estimates evaluated: a branch would count references
    by_indi = indi.estimate(state[b + SI_RATE + 1], fm[c], cfg[K_GIN + c], state[b + SI_TORQUE])
    by_observer = observer.estimate(state[CS_ZOBS + c], meas[MS_VEL + c], gains[c, G_LOBS])
    d_hat = by_indi if on else by_observer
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
    z, dz = state[CS_ZLAW + c], cfg[K_DT] * z_rate
    if _winds_up(law, s, e, gains, c, z, dz, state[CS_DU + c]):
        dz = 0.0
    state[CS_ZLAW + c] = z + dz
    return u, ok


@jit
def _winds_up(law, s, e, gains, c, z, dz, shortfall):
    """Whether channel c's integral step z -> z + dz would push its command further the way the realised
    input fell short of it at the last step (``shortfall`` = G (u_realised - u_commanded), kept only
    with the anti-windup option G_HOLD): u grows with the law's s' target (G r > 0), so the step winds
    up when it moves that target against the shortfall (conditional integration). The law is evaluated
    only with a shortfall and a step."""
    before = target = 0.0
    for i in range(2 if shortfall != 0.0 and dz != 0.0 else 0):  # one call site of the law (it is large)
        target = reaching_law(law, s, e, gains[c], z + i * dz)[0]
        if i == 0:
            before = target
    return (target - before) * shortfall < 0.0


@jit
def _outer(law, tr, tau, gains, cfg, state, meas, r, fun, bnd, fm, diag, e_seen, v):
    """The outer loop: x, y, z -> the virtual inputs ``v`` (controller-math sections 3-6, 9); whether every
    channel's law kept going."""
    ok = True
    for c in range(3):
        e_seen[c] = meas[c] - r[c, 0]
        v[c], ok_c = _robust_channel(
            c,
            tr,
            law,
            e_seen[c],
            meas[MS_VEL + c] - r[c, 1],
            r[c, 2],
            e_seen[c],
            tau,
            gains,
            cfg,
            state,
            meas,
            fun,
            bnd,
            fm,
            diag,
        )
        ok = ok and ok_c
    return alive(ok, gains, cfg, state, meas, r, fun, bnd, fm, diag, e_seen, v)


@jit
def _attitude_reference(cfg, state, r, phi_cmd, theta_cmd, att):
    """The inner loop's reference ``att`` (rows phi, theta, psi; value, rate, acceleration): the command
    filter's state for roll and pitch, driven towards the commands, and the reference's yaw."""
    wn = cfg[K_CTRL + C_FILTER_WN]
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


@jit
def _inner(law, tr, tau, gains, cfg, state, meas, att_err, phi_cmd, theta_cmd, fun, bnd, fm, diag, e_seen, u):
    """The inner loop: phi, theta, psi -> U2..U4 into ``u``; whether every channel's law kept going."""
    ok = True
    for j in range(3):
        c = 3 + j
        e_seen[c] = att_err[j, 0]
        # a funnel opened from the error: roll and pitch against the first attitude command, which the
        # filtered command (their error's reference) moves to
        e_start = e_seen[c] if j == 2 else meas[MS_EULER + j] - (phi_cmd if j == 0 else theta_cmd)
        u[1 + j], ok_c = _robust_channel(
            c,
            tr,
            law,
            att_err[j, 0],
            att_err[j, 1],
            att_err[j, 2],
            e_start,
            tau,
            gains,
            cfg,
            state,
            meas,
            fun,
            bnd,
            fm,
            diag,
        )
        ok = ok and ok_c
    return alive(ok, gains, cfg, state, meas, att_err, fun, bnd, fm, diag, e_seen, u)


@jit
def _indi_measure(cfg, state, meas):
    """The INDI loops' low-pass filters stepped to this step: the measured body rates and the actuator
    models' torques (``indi.filter_step``). A channel without INDI has zero coefficients (``setup``) and
    its filters stay at zero; they run anyway, as a branch would bring reference counting into the step."""
    for j in range(3):
        b, k = CS_INDI + N_SINDI * j, K_INDI + N_KINDI * j
        indi.filter_step(state, b + SI_RATE, meas[MS_OMEGA + j], cfg, k)
        indi.filter_step(state, b + SI_TORQUE, state[b + SI_ACT], cfg, k)
    return alive(None, cfg, state, meas)


@jit
def _indi_actuate(cfg, gains, state, u_seen):
    """The INDI loops' actuator models stepped over the coming period with the torques ``u_seen`` the
    belief's rotor limits let through (``indi.actuator_step``; run, unread, on a channel without INDI)."""
    for j in range(3):
        b, n = CS_INDI + N_SINDI * j, min(int(gains[3 + j, G_INDI_DELAY]), N_INDI_DELAY)
        indi.actuator_step(state, b + SI_ACT, b + SI_LINE, n, cfg[K_INDI + N_KINDI * j + 6], u_seen[1 + j])
    return alive(None, cfg, gains, state, u_seen)


@jit
def _firmware(cfg, state, meas, att, phi_cmd, theta_cmd, fw_att, fw_err, work, omega_sp, u_fw, u, diag):
    """The vehicle's firmware (control/firmware.py) on the interface C_INTERFACE, sent U1 and the outer loop's
    attitude command (``phi_cmd``, ``theta_cmd``, the reference's yaw: attitude), or U1 and the body rates
    computed here from the filtered attitude reference ``att`` and its rates (ctbr): its loops' torques
    replace the inner loop's in ``u``, the command goes into DG_COMMAND. It runs, unread, on the rotors
    interface too (a branch would bring reference counting into the step). Returns whether it flies the
    attitude."""
    interface = cfg[K_CTRL + C_INTERFACE]
    ctbr, flies = interface == firmware.IF_CTBR, interface != firmware.IF_ROTORS
    fw_att[0, 0] = att[0, 0] if ctbr else phi_cmd
    fw_att[1, 0] = att[1, 0] if ctbr else theta_cmd
    fw_att[2, 0] = att[2, 0]
    for j in range(3):
        fw_att[j, 1] = att[j, 1] if ctbr else 0.0  # an attitude setpoint carries no rate
        fw_att[j, 2] = 0.0
    firmware.rate_setpoint(meas, fw_att, cfg[K_FW + firmware.FW_KATT], work, fw_err, omega_sp)
    firmware.torques(cfg, K_FW, state, CS_FW, meas, omega_sp, u_fw)
    diag[DG_COMMAND] = u[0] if flies else math.nan
    for j in range(3):
        u[1 + j] = u_fw[1 + j] if flies else u[1 + j]
        sent = omega_sp[j] if ctbr else fw_att[j, 0]
        diag[DG_COMMAND + 1 + j] = sent if flies else math.nan
    return alive(flies, cfg, state, meas, att, fw_att, fw_err, work, omega_sp, u_fw, u, diag)


@jit
def _report(diag, fun, e_seen, att, u, limited):
    """The step's diagnostics: funnels, errors, attitude reference, inputs and the thrust extraction's limit."""
    for c in range(6):
        diag[DG_RHO + c] = fun[c, 0]
        diag[DG_E + c] = e_seen[c]
    for j in range(3):
        diag[DG_ATT + j] = att[j, 0]
    for i in range(4):
        diag[DG_U + i] = u[i]
    diag[DG_LIMITED] = 1.0 if limited else 0.0


@jit
def _rotors(cfg, u, f_cmd, f_wanted, u_seen):
    """Rotor thrust commands ``f_cmd`` for the inputs ``u``: the belief's allocation A^-1 U (into
    ``f_wanted``) mixed into the belief's rotor thrust range (the loop setting C_MIXER), so that the
    controller never asks for more than it believes its rotors give, on any plant; ``u_seen`` = A f_cmd,
    the U the anti-windup and the observers see. Returns whether a command was changed (a NaN command
    counts as changed)."""
    arm, kyaw = cfg[K_MODEL + P_ARM], cfg[K_MODEL + P_KYAW]
    thrusts_from_inputs(u, arm, kyaw, f_wanted)
    for i in range(4):
        f_cmd[i] = f_wanted[i]
    mix(f_cmd, u, kyaw, cfg[K_MODEL + P_FMIN], cfg[K_MODEL + P_FMAX], cfg[K_CTRL + C_MIXER] == PRIORITISED)
    inputs_from_thrusts(f_cmd, arm, kyaw, u_seen)
    clipped = False
    for i in range(4):
        clipped = clipped or f_wanted[i] != f_cmd[i]
    return alive(clipped, cfg, u, f_cmd, f_wanted, u_seen)


@jit
def _widen(cfg, gains, state, v, u, u_seen, phi_cmd, theta_cmd, psi_d, limited, clipped):
    """The saturation-aware widening's step: the realised input against the commanded one (section 9)."""
    dt = cfg[K_DT]
    saturated = limited or clipped
    vr = virtual_inputs(u[0], phi_cmd, theta_cmd, psi_d) if limited else (v[0], v[1], v[2])
    scale = u_seen[0] / u[0] if clipped and u[0] != 0.0 else 1.0
    for c in range(3):
        _saturation_step(c, cfg[K_GIN + c] * (scale * vr[c] - v[c]) if saturated else 0.0, gains, state, dt)
    for c in range(3, 6):
        _saturation_step(c, cfg[K_GIN + c] * (u_seen[c - 2] - u[c - 2]) if saturated else 0.0, gains, state, dt)
    return alive(None, cfg, gains, state, v, u, u_seen)


@jit
def _observe(cfg, gains, state, meas, fm, u_seen):
    """The observers' step, on the input the controller believes acted (controller-math section 7)."""
    dt = cfg[K_DT]
    for c in range(6):
        if c < 3:
            gu = u_seen[0] * cfg[K_GIN] * meas[MS_R + 2 + 3 * c]  # U1 / m times the thrust axis
        else:
            gu = u_seen[c - 2] * cfg[K_GIN + c]
        z = state[CS_ZOBS + c]
        state[CS_ZOBS + c] = z + dt * observer.state_rate(z, meas[MS_VEL + c], fm[c], gu, gains[c, G_LOBS])
    return alive(None, cfg, gains, state, meas, fm, u_seen)


@jit
def step(params, cfg, state, t, meas, r, f_cmd, diag, work):
    """One control step at time t: rotor thrust commands into ``f_cmd`` (4), diagnostics into ``diag``,
    ``state`` advanced to t + dt. Returns ST_OK, or why the law gave up (ST_FUNNEL_EXIT,
    ST_GAIN_OVERFLOW; ``f_cmd`` is then meaningless). ``work`` is ``workspace(params)``."""
    gains, fun, bnd, fm, e_seen, att, att_err, att_work, v, u, f_wanted, u_seen, fw_att, fw_err, omega_sp, u_fw = work
    outer_tr, outer_law = int(params[CP_OUTER_TRANSFORM]), int(params[CP_OUTER_LAW])
    inner_tr, inner_law = int(params[CP_INNER_TRANSFORM]), int(params[CP_INNER_LAW])
    att_code = int(params[CP_ATTITUDE])
    drift(meas, _belief(cfg), fm)
    tau = t - state[CS_T0]
    funnels(tau, gains, fun)
    ok = _outer(outer_law, outer_tr, tau, gains, cfg, state, meas, r, fun, bnd, fm, diag, e_seen, v)
    psi_d = r[3, 0]
    phi_cmd, theta_cmd, u[0], limited = extract(v[0], v[1], v[2], psi_d, cfg[K_CTRL + C_UZ_MIN], cfg[K_TAN_TILT])
    u[0] = collective_thrust(att_code, u[0], phi_cmd, theta_cmd, psi_d, meas)
    _attitude_reference(cfg, state, r, phi_cmd, theta_cmd, att)
    attitude_errors(att_code, meas, att, att_work, att_err)
    _indi_measure(cfg, state, meas)
    ok_inner = _inner(
        inner_law, inner_tr, tau, gains, cfg, state, meas, att_err, phi_cmd, theta_cmd, fun, bnd, fm, diag, e_seen, u
    )
    flies = _firmware(cfg, state, meas, att, phi_cmd, theta_cmd, fw_att, fw_err, att_work, omega_sp, u_fw, u, diag)
    ok = ok and (ok_inner or flies)
    state[CS_OPENED] = 1.0
    _report(diag, fun, e_seen, att, u, limited)
    clipped = _rotors(cfg, u, f_cmd, f_wanted, u_seen)
    diag[DG_SATURATED] = 1.0 if clipped else 0.0
    firmware.integrate(cfg, K_FW, state, CS_FW, meas, omega_sp, clipped)
    _widen(cfg, gains, state, v, u, u_seen, phi_cmd, theta_cmd, psi_d, limited, clipped)
    _indi_actuate(cfg, gains, state, u_seen)
    _observe(cfg, gains, state, meas, fm, u_seen)
    wn, dt = cfg[K_CTRL + C_FILTER_WN], cfg[K_DT]
    state[CS_FILTER], state[CS_FILTER + 1] = command_filter.step(
        state[CS_FILTER], state[CS_FILTER + 1], phi_cmd, wn, dt
    )
    state[CS_FILTER + 2], state[CS_FILTER + 3] = command_filter.step(
        state[CS_FILTER + 2], state[CS_FILTER + 3], theta_cmd, wn, dt
    )
    if not ok:
        return _failure(outer_tr, inner_tr, e_seen, bnd, gains)
    return ST_OK
