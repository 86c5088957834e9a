"""The compiled simulation kernel.

A ``Structure`` names the pieces of one configuration by their codes: the error transform and reaching
law of each loop, the reference and the disturbance. Those codes and everything numeric (plant,
controller model, gains, initial state, disturbance parameters) are runtime arrays, so one compiled
and cached kernel serves every configuration and a batch can vary all of it, controllers included.

One control step at t_k = k dt:
  reference -> outer loop (x, y, z) -> virtual inputs -> phi_d, theta_d, U1 (controller-math 2)
  -> command filter -> inner loop (phi, theta, psi) -> U -> rotor thrusts (controller's allocation,
  clipped to the rotor limits) -> U that the rotors really produce -> observers fed that input
  -> metrics and record -> n_sub RK4 plant steps with U held.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from ..control import command_filter, observer
from ..control.channel import control
from ..control.funnel import bound_ratio, performance
from ..disturbances import disturbance
from ..layout import (
    C_FILTER_WN, C_TILT_MAX, C_UZ_MIN, G_DMINUS, G_DPLUS, G_KAPPA, G_LOBS, G_RHO0, G_RHOINF,
    M_E0, M_FUNNEL_EXITS, M_FUNNEL_WORST, M_MIN_F, M_N_SAMPLES, M_PEAK_F, M_PEAK_TILT, M_SAT_STEPS,
    M_SUM_ABS_E, M_T10, M_T90, M_T_END, M_T_STATUS, M_TSETTLE, M_TV_U, M_UZ_CLAMPS,
    N_STATE, P_ARM, P_FMAX, P_FMIN, P_IX, P_KYAW, P_MASS, R_D, R_DHAT, R_E, R_F, R_REF, R_RHO, R_S,
    R_STATE, R_T, R_U, S_DT, S_NSTEP, S_NSUB, S_REC_EVERY, ST_FUNNEL_EXIT, ST_GAIN_OVERFLOW,
    ST_NONFINITE, ST_OK, ST_STATE_LIMIT,
)
from ..model.allocation import inputs_from_thrusts, limit_thrusts, thrusts_from_inputs
from ..model.attitude import extract
from ..model.dynamics import drift, rotation_terms
from ..references import reference
from .integrator import rk4

# Physical sanity limits: beyond them the run has diverged (layout.ST_STATE_LIMIT).
POSITION_LIMIT = 1.0e4  # m
VELOCITY_LIMIT = 1.0e3  # m/s
TILT_LIMIT = 0.5 * math.pi  # rad, roll or pitch: the thrust no longer points up
RATE_LIMIT = 1.0e3  # rad/s

# Error fractions behind the rise and settling times (metrics.py states the definitions).
RISE_START, RISE_END, SETTLE_BAND = 0.9, 0.1, 0.05


class Structure(NamedTuple):
    """Piece codes of one configuration (see the code tables of the piece modules)."""

    outer_transform: int
    outer_law: int
    inner_transform: int
    inner_law: int
    reference: int = 0
    disturbance: int = 0


@njit(cache=True)
def _state_status(x):
    for i in range(N_STATE):
        if not math.isfinite(x[i]):
            return ST_NONFINITE
    for i in range(3):
        if abs(x[i]) > POSITION_LIMIT or abs(x[6 + i]) > VELOCITY_LIMIT or abs(x[9 + i]) > RATE_LIMIT:
            return ST_STATE_LIMIT
    if abs(x[3]) >= TILT_LIMIT or abs(x[4]) >= TILT_LIMIT:
        return ST_STATE_LIMIT
    return ST_OK


@njit(cache=True)
def _init_metrics(m):
    m[:] = 0.0
    m[M_T10 : M_T10 + 6] = np.nan
    m[M_T90 : M_T90 + 6] = np.nan
    m[M_MIN_F] = np.inf
    m[M_PEAK_F] = -np.inf
    m[M_T_STATUS] = np.nan


@njit(cache=True)
def _track_error(m, c, e, t, k, rho, dplus, dminus, was_out):
    """Fold one error sample of channel c into the running metrics; returns whether it is outside."""
    ae = abs(e)
    if k == 0:
        m[M_E0 + c] = ae
    m[M_SUM_ABS_E + c] += ae
    e0 = m[M_E0 + c]
    if e0 > 0.0:
        if math.isnan(m[M_T10 + c]) and ae <= RISE_START * e0:
            m[M_T10 + c] = t
        if math.isnan(m[M_T90 + c]) and ae <= RISE_END * e0:
            m[M_T90 + c] = t
        if ae > SETTLE_BAND * e0:
            m[M_TSETTLE + c] = t
    ratio = bound_ratio(e, rho, dplus, dminus)
    if ratio > m[M_FUNNEL_WORST + c]:
        m[M_FUNNEL_WORST + c] = ratio
    out = ratio >= 1.0
    if out and not was_out:
        m[M_FUNNEL_EXITS + c] += 1.0
    return out


@njit(cache=True, parallel=True)
def run_batch(codes, plant, model, gains, ctrl, ref, dist, sim, x0, rec_slot, rec, metrics, status):
    """Simulate a batch of N runs in parallel (compiled once, then loaded from numba's cache).

    ``codes`` (N, 6) int: each run's ``Structure``; ``plant``, ``model`` (N, N_PLANT) truth and belief;
    ``gains`` (N, 6, N_GAIN); ``ctrl`` (N, N_CTRL); ``ref`` (N, N_REF); ``dist`` (N, 6, N_DIST);
    ``sim`` (N_SIM,) shared; ``x0`` (N, 12); ``rec_slot`` (N,) int, the row of ``rec``
    (n_rec, n_samples, N_REC) a run records into, or -1. Outputs: ``metrics`` (N, N_METRIC) and
    ``status`` (N,) int. Every run depends on its own rows only, so results do not depend on how a
    study is split into batches or threads.
    """
    dt = sim[S_DT]
    nstep = int(sim[S_NSTEP])
    nsub = int(sim[S_NSUB])
    rec_every = int(sim[S_REC_EVERY])
    for b in prange(x0.shape[0]):
        status[b] = _simulate(
            codes[b], plant[b], model[b], gains[b], ctrl[b], ref[b], dist[b], x0[b], dt, nstep, nsub,
            rec_every, rec_slot[b], rec, metrics[b],
        )


@njit(cache=True)
def _simulate(codes, plant, model, gains, ctrl, refp, dist, x0, dt, nstep, nsub, rec_every, slot, rec, m):
    """One run; returns its status code and fills its metrics row ``m`` (layout M_*)."""
    outer_tr, outer_law, inner_tr, inner_law, ref_code, dist_code = (
        codes[0], codes[1], codes[2], codes[3], codes[4], codes[5])
    x = x0.copy()
    r = np.zeros((4, 3))  # reference: rows x, y, z, psi; columns value, rate, acceleration
    att = np.zeros((3, 3))  # inner-loop references: filtered phi_d, theta_d, and psi_d
    fm = np.zeros(6)  # drift terms of the controller's model
    z_law = np.zeros(6)  # reaching-law states
    z_obs = np.zeros(6)  # observer states
    d_hat = np.zeros(6)
    s = np.zeros(6)
    err = np.zeros(6)
    v = np.zeros(3)  # virtual inputs ux, uy, uz of the outer loop
    u = np.zeros(4)  # commanded U1..U4
    u_true = np.zeros(4)  # what the rotors produce (drives the plant)
    u_seen = np.zeros(4)  # what the controller believes the rotors produce (feeds the observers)
    f_cmd = np.zeros(4)
    f_true = np.zeros(4)
    u_prev = np.zeros(4)
    dtrue = np.zeros(6)
    z_rate = np.zeros(6)
    work = np.zeros((6, N_STATE))
    out = np.zeros(6, dtype=np.bool_)
    wn = ctrl[C_FILTER_WN]
    minv = 1.0 / model[P_MASS]
    _init_metrics(m)
    code = ST_OK
    for k in range(nstep + 1):
        t = k * dt
        code = _state_status(x)
        if code != ST_OK:
            break
        reference(ref_code, t, refp, r)
        drift(x, model, fm)
        # --- outer loop: x, y, z -> virtual inputs (controller-math sections 3-6) ---
        ok = True
        for c in range(3):
            d_hat[c] = observer.estimate(z_obs[c], x[6 + c], gains[c, G_LOBS])
            err[c] = x[c] - r[c, 0]
            u_c, s[c], z_rate[c], ok_c = control(
                outer_tr, outer_law, err[c], x[6 + c] - r[c, 1], r[c, 2], t, fm[c], minv, d_hat[c],
                gains[c], z_law[c],
            )
            v[c] = u_c
            ok = ok and ok_c
        phi_cmd, theta_cmd, u[0], limited = extract(
            v[0], v[1], v[2], r[3, 0], ctrl[C_UZ_MIN], ctrl[C_TILT_MAX]
        )
        if limited:
            m[M_UZ_CLAMPS] += 1.0
        if k == 0:  # the command filter starts at the initial attitude, so phi and theta start on it
            att[0, 0], att[1, 0] = x[3], x[4]
        att[0, 2] = command_filter.acceleration(att[0, 0], att[0, 1], phi_cmd, wn)
        att[1, 2] = command_filter.acceleration(att[1, 0], att[1, 1], theta_cmd, wn)
        att[2, 0], att[2, 1], att[2, 2] = r[3, 0], r[3, 1], r[3, 2]
        # --- inner loop: phi, theta, psi -> U2..U4 ---
        for j in range(3):
            c = 3 + j
            d_hat[c] = observer.estimate(z_obs[c], x[6 + c], gains[c, G_LOBS])
            err[c] = x[c] - att[j, 0]
            u[1 + j], s[c], z_rate[c], ok_c = control(
                inner_tr, inner_law, err[c], x[6 + c] - att[j, 1], att[j, 2], t, fm[c],
                1.0 / model[P_IX + j], d_hat[c], gains[c], z_law[c],
            )
            ok = ok and ok_c
        # --- metrics on this sample (errors, funnel use) ---
        for c in range(6):
            g = gains[c]
            rho = performance(t, g[G_RHO0], g[G_RHOINF], g[G_KAPPA])[0]
            out[c] = _track_error(m, c, err[c], t, k, rho, g[G_DPLUS], g[G_DMINUS], out[c])
        m[M_N_SAMPLES] += 1.0
        m[M_T_END] = t
        tilt = math.acos(min(1.0, math.cos(x[3]) * math.cos(x[4])))
        m[M_PEAK_TILT] = max(m[M_PEAK_TILT], tilt)
        if not ok:  # a funnel exit shows in the monitor; otherwise a gain was about to overflow
            code = _failure_code(out)
            break
        # --- rotors: the controller allocates with its model; the rotors clip to their limits ---
        thrusts_from_inputs(u, model[P_ARM], model[P_KYAW], f_cmd)
        f_true[:] = f_cmd
        limit_thrusts(f_cmd, model[P_FMIN], model[P_FMAX])
        inputs_from_thrusts(f_cmd, model[P_ARM], model[P_KYAW], u_seen)
        if limit_thrusts(f_true, plant[P_FMIN], plant[P_FMAX]):
            m[M_SAT_STEPS] += 1.0
        inputs_from_thrusts(f_true, plant[P_ARM], plant[P_KYAW], u_true)
        if not (math.isfinite(u_true[0]) and math.isfinite(u_true[1])
                and math.isfinite(u_true[2]) and math.isfinite(u_true[3])):
            code = ST_NONFINITE
            break
        for i in range(4):
            m[M_PEAK_F] = max(m[M_PEAK_F], f_true[i])
            m[M_MIN_F] = min(m[M_MIN_F], f_true[i])
            if k > 0:
                m[M_TV_U + i] += abs(u_true[i] - u_prev[i])
            u_prev[i] = u_true[i]
        if slot >= 0 and k % rec_every == 0:
            disturbance(dist_code, t, dist, dtrue)
            row = rec[slot, k // rec_every]
            row[R_T] = t
            row[R_STATE : R_STATE + N_STATE] = x
            for i in range(4):
                row[R_REF + i] = r[i, 0]
                row[R_U + i] = u_true[i]
                row[R_F + i] = f_true[i]
            row[R_REF + 4] = att[0, 0]
            row[R_REF + 5] = att[1, 0]
            for c in range(6):
                g = gains[c]
                row[R_D + c] = dtrue[c]
                row[R_DHAT + c] = d_hat[c]
                row[R_S + c] = s[c]
                row[R_E + c] = err[c]
                row[R_RHO + c] = performance(t, g[G_RHO0], g[G_RHOINF], g[G_KAPPA])[0]
        if k == nstep:
            break
        # --- controller states: observers see the input the controller believes acted ---
        rx, ry, rz = rotation_terms(x[3], x[4], x[5])
        gu_outer = (u_seen[0] * minv * rx, u_seen[0] * minv * ry, u_seen[0] * minv * rz)
        for c in range(6):
            gu = gu_outer[c] if c < 3 else u_seen[c - 2] / model[P_IX + c - 3]
            z_obs[c] += dt * observer.state_rate(z_obs[c], x[6 + c], fm[c], gu, gains[c, G_LOBS])
            z_law[c] += dt * z_rate[c]
        for j in range(2):
            att[j, 0], att[j, 1] = command_filter.step(att[j, 0], att[j, 1], (phi_cmd, theta_cmd)[j], wn, dt)
        # --- plant: n_sub RK4 steps with U held ---
        h = dt / nsub
        for i in range(nsub):
            rk4(x, u_true, t + i * h, h, plant, dist_code, dist, work)
    if code != ST_OK:
        m[M_T_STATUS] = k * dt
    return code


@njit(cache=True)
def _failure_code(out):
    for c in range(6):
        if out[c]:
            return ST_FUNNEL_EXIT
    return ST_GAIN_OVERFLOW

