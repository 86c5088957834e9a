"""The compiled simulation kernel.

A ``Structure`` names the pieces of one configuration by their codes: the error transform and reaching
law of each loop, the reference, the disturbance and the inner loop's attitude errors. Those codes and
everything numeric (plant, controller model, gains, initial state, disturbance parameters) are runtime
arrays, so one compiled and cached kernel serves every configuration and a batch can vary all of it,
controllers included.

One control step at t_k = k dt:
  reference -> outer loop (x, y, z) -> virtual inputs -> phi_d, theta_d, U1 (controller-math 2)
  -> command filter -> inner loop (phi, theta, psi) -> U -> rotor thrusts (controller's allocation,
  clipped to the rotor limits) -> U that the rotors really produce -> observers fed that input
  -> metrics and record -> n_sub RK4 plant steps with U held.
"""

import hashlib
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numba import prange

from ..control import command_filter, observer
from ..control.channel import control
from ..control.geometric import attitude_errors, collective_thrust
from ..control.funnel import TR_FUNNEL, bound_ratio, performance_from_decay
from ..disturbances import disturbance, sources
from ..jit import cached_jit, jit, parallel_jit
from ..layout import (
    C_FILTER_WN, C_TILT_MAX, C_UZ_MIN, FUNNEL_CLOSED, G_DMINUS, G_DPLUS, G_KAPPA, G_LOBS, G_RHO0, G_RHOINF,
    M_E0, M_FUNNEL_EXITS, M_FUNNEL_LATE, M_FUNNEL_WORST, M_LIMITED_STEPS, M_MIN_F, M_N_SAMPLES, M_PEAK_F,
    M_PEAK_TILT, M_SAT_STEPS, M_SUM_ABS_E, M_T10, M_T90, M_TSETTLE, M_TV_U, M_T_END, M_T_LIMITED, M_T_STATUS,
    N_NOISE, N_STATE, P_ARM, P_FMAX, P_FMIN, P_KYAW, R_D, R_DHAT, R_E, R_F, R_REF, R_RHO, R_S, R_STATE, R_T,
    R_U, ST_FUNNEL_EXIT, ST_GAIN_OVERFLOW, ST_NONFINITE, ST_OK, ST_STATE_LIMIT, S_DT, S_NSTEP, S_NSUB,
    S_REC_EVERY,
)
from ..model.allocation import inputs_from_thrusts, limit_thrusts, thrusts_from_inputs
from ..model.attitude import extract
from ..model.dynamics import attitude_trig, drift, input_gain, rigid_body, thrust_direction
from ..references import reference
from .integrator import rk4
from .noise import measure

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
    attitude: int = 0  # inner-loop errors: 0 per-channel Euler angles, 1 geometric SO(3) (control/geometric.py)


@jit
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


@jit
def _init_metrics(m):
    m[:] = 0.0
    m[M_T10 : M_T10 + 6] = np.nan
    m[M_FUNNEL_LATE : M_FUNNEL_LATE + 6] = np.nan
    m[M_T90 : M_T90 + 6] = np.nan
    m[M_MIN_F] = np.inf
    m[M_PEAK_F] = -np.inf
    m[M_PEAK_TILT] = 1.0  # the cosine of the peak tilt while the run goes on
    m[M_T_STATUS] = np.nan
    m[M_T_LIMITED] = np.nan


@jit
def _track_error(m, c, e, t, k, rho, rhoinf, dplus, dminus, was_out):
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
    if rho <= FUNNEL_CLOSED * rhoinf and (math.isnan(m[M_FUNNEL_LATE + c]) or ratio > m[M_FUNNEL_LATE + c]):
        m[M_FUNNEL_LATE + c] = ratio  # the slot is NaN until the funnel closes
    out = ratio >= 1.0
    if out and not was_out:
        m[M_FUNNEL_EXITS + c] += 1.0
    return out


def core_digest() -> str:
    """SHA-256 of the sources compiled into the kernel: every module of the package with compiled
    functions, and the layout. numba keys its cache by the cached function's own file, and the pieces
    are compiled into the kernel, so an edit to a piece must reach the key too: it does through the
    kernel's closure (numba hashes a cached function's closure into its key)."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if path.name in ("jit.py", "layout.py") or any(d in text for d in (b"@jit", b"@parallel_jit", b"@cached_jit")):
            digest.update(path.relative_to(package).as_posix().encode() + b"\0" + text)
    return digest.hexdigest()


def _batch_kernel(sources):
    @parallel_jit
    def run_batch(codes, plant, model, gains, ctrl, ref, dist, sim, x0, noise, seeds, rec_slot, rec, metrics,
                  status):
        """Simulate a batch of N runs in parallel (compiled once, then loaded from numba's cache).

        ``codes`` (N, 7) int: each run's ``Structure``; ``plant``, ``model`` (N, N_PLANT) truth and
        belief; ``gains`` (N, 6, N_GAIN); ``ctrl`` (N, N_CTRL); ``ref`` (N, N_REF); ``dist`` (N, 6, N_DIST);
        ``sim`` (N_SIM,) shared; ``x0`` (N, 12); ``noise`` (N, N_NOISE) the standard deviations of the
        measurement noise on the fed-back state and ``seeds`` (N,) int its seeds; ``rec_slot`` (N,) int,
        the row of ``rec`` (n_rec, n_samples, N_REC) a run records into, or -1. Outputs: ``metrics``
        (N, N_METRIC) and ``status`` (N,) int. Every run depends on its own rows only, so results do not
        depend on how a study is split into batches or threads.
        """
        compiled_from = sources  # noqa: F841 - the closure that puts the sources' digest in the cache key
        dt = sim[S_DT]
        nstep = int(sim[S_NSTEP])
        nsub = int(sim[S_NSUB])
        rec_every = int(sim[S_REC_EVERY])
        n = x0.shape[0]
        stride = _spread(n)
        for i in prange(n):
            b = (i * stride) % n  # a permutation: each thread's share of i spans the whole batch
            status[b] = _simulate(
                codes[b], plant[b], model[b], gains[b], ctrl[b], ref[b], dist[b], x0[b], noise[b], seeds[b], dt,
                nstep, nsub, rec_every, rec_slot[b], rec, metrics[b],
            )

    return run_batch


_DIGEST = core_digest()
run_batch = _batch_kernel(_DIGEST)


def _reference_kernel(sources):
    @cached_jit
    def reference_at(code, t, p, out):
        """``references.reference`` compiled once and cached, for Python callers (the configuration's
        initial-funnel check): the pieces themselves are compiled anew in every process."""
        compiled_from = sources  # noqa: F841 - the sources' digest in the cache key, as for run_batch
        reference(code, t, p, out)

    return reference_at


reference_at = _reference_kernel(_DIGEST)


@jit
def _spread(n):
    """A stride s coprime with n near 0.618 n, so i -> i s mod n permutes 0..n-1 and any run of
    consecutive i, such as a thread's static share of a prange, visits runs from all over the batch:
    neighbours in a batch (the runs of one controller, or a cluster of early divergences) cost alike."""
    s = max(1, int(0.618 * n))
    while math.gcd(s, n) != 1:
        s += 1
    return s


@jit
def _funnels(t, gains, out):
    """Every channel's (rho, rho', rho'') at time t into ``out`` (6, 3), evaluating exp(-kappa t) once
    for consecutive channels with the same kappa."""
    kappa, decay = math.nan, 0.0
    for c in range(6):
        if gains[c, G_KAPPA] != kappa:
            kappa = gains[c, G_KAPPA]
            decay = math.exp(-kappa * t)
        out[c, 0], out[c, 1], out[c, 2] = performance_from_decay(decay, gains[c, G_RHO0], gains[c, G_RHOINF], kappa)


@jit
def _simulate(codes, plant, model, gains, ctrl, refp, dist, x0, sigma, seed, dt, nstep, nsub, rec_every, slot,
              rec, m):
    """One run; returns its status code and fills its metrics row ``m`` (layout M_*).

    The controller sees the measured state xm = x + sigma n (``noise.measure``); the metrics, the
    monitor and the plant use the true state x. Without noise xm is x itself."""
    outer_tr, outer_law, inner_tr, inner_law, ref_code, dist_code, att_code = (
        codes[0], codes[1], codes[2], codes[3], codes[4], codes[5], codes[6])
    x = x0.copy()
    noisy = False
    for i in range(N_NOISE):
        noisy = noisy or sigma[i] != 0.0
    xm = np.zeros(N_STATE) if noisy else x  # the state the controller measures
    r = np.zeros((4, 3))  # reference: rows x, y, z, psi; columns value, rate, acceleration
    att = np.zeros((3, 3))  # inner-loop references: filtered phi_d, theta_d, and psi_d
    att_err = np.zeros((3, 3))  # inner-loop errors per channel: e, e', reference acceleration
    att_work = np.zeros((3, 3, 3))  # rotation matrices of the geometric errors
    fun = np.zeros((6, 3))  # each channel's rho, rho', rho'' at this step
    fm = np.zeros(6)  # drift terms of the controller's model
    gin = np.zeros(6)  # input gains 1/m, 1/I of the controller's model
    z_law = np.zeros(6)  # reaching-law states
    z_obs = np.zeros(6)  # observer states
    d_hat = np.zeros(6)
    s = np.zeros(6)
    err = np.zeros(6)  # true tracking errors (metrics)
    e_seen = np.zeros(6)  # the errors the controller acts on
    v = np.zeros(3)  # virtual inputs ux, uy, uz of the outer loop
    u = np.zeros(4)  # commanded U1..U4
    u_true = np.zeros(4)  # what the rotors produce (drives the plant)
    u_seen = np.zeros(4)  # what the controller believes the rotors produce (feeds the observers)
    f_cmd = np.zeros(4)
    f_true = np.zeros(4)
    u_prev = np.zeros(4)
    dtrue = np.zeros(6)  # the plant's disturbances at the current time (carried by the integrator)
    z_rate = np.zeros(6)
    work = (np.zeros(N_STATE), np.zeros(N_STATE), np.zeros(N_STATE), np.zeros(N_STATE), np.zeros(N_STATE),
            np.zeros(N_STATE))
    out = np.zeros(6, dtype=np.bool_)
    wn = ctrl[C_FILTER_WN]
    for c in range(6):
        gin[c] = input_gain(model, c)
    src = sources(dist)
    disturbance(dist_code, 0.0, dist, src, dtrue)
    body, belief = rigid_body(plant), rigid_body(model)  # the truth's and the controller's
    _init_metrics(m)
    code = ST_OK
    for k in range(nstep + 1):
        t = k * dt
        code = _state_status(x)
        if code != ST_OK:
            break
        if noisy:
            measure(x, sigma, seed, k, xm)
        reference(ref_code, t, refp, r)
        drift(xm, belief, fm)
        _funnels(t, gains, fun)
        # --- outer loop: x, y, z -> virtual inputs (controller-math sections 3-6) ---
        ok = True
        for c in range(3):
            d_hat[c] = observer.estimate(z_obs[c], xm[6 + c], gains[c, G_LOBS])
            err[c] = x[c] - r[c, 0]
            e_seen[c] = xm[c] - r[c, 0]
            v[c], s[c], z_rate[c], ok_c = control(
                outer_tr, outer_law, e_seen[c], xm[6 + c] - r[c, 1], r[c, 2], (fun[c, 0], fun[c, 1], fun[c, 2]),
                fm[c], gin[c], d_hat[c], gains[c], z_law[c],
            )
            ok = ok and ok_c
        phi_cmd, theta_cmd, u[0], limited = extract(
            v[0], v[1], v[2], r[3, 0], ctrl[C_UZ_MIN], ctrl[C_TILT_MAX]
        )
        if limited:
            m[M_LIMITED_STEPS] += 1.0
            if math.isnan(m[M_T_LIMITED]):
                m[M_T_LIMITED] = t
        u[0] = collective_thrust(att_code, u[0], phi_cmd, theta_cmd, r[3, 0], xm)
        if k == 0:  # the command filter starts at the initial attitude, so phi and theta start on it
            att[0, 0], att[1, 0] = xm[3], xm[4]
        att[0, 2] = command_filter.acceleration(att[0, 0], att[0, 1], phi_cmd, wn)
        att[1, 2] = command_filter.acceleration(att[1, 0], att[1, 1], theta_cmd, wn)
        att[2, 0], att[2, 1], att[2, 2] = r[3, 0], r[3, 1], r[3, 2]
        # --- inner loop: phi, theta, psi -> U2..U4 (metrics keep the Euler-angle errors) ---
        attitude_errors(att_code, xm, att, att_work, att_err)
        for j in range(3):
            c = 3 + j
            d_hat[c] = observer.estimate(z_obs[c], xm[6 + c], gains[c, G_LOBS])
            err[c] = x[c] - att[j, 0]
            e_seen[c] = att_err[j, 0]
            u[1 + j], s[c], z_rate[c], ok_c = control(
                inner_tr, inner_law, att_err[j, 0], att_err[j, 1], att_err[j, 2], (fun[c, 0], fun[c, 1], fun[c, 2]),
                fm[c], gin[c], d_hat[c], gains[c], z_law[c],
            )
            ok = ok and ok_c
        # --- metrics on this sample (errors, funnel use) ---
        for c in range(6):
            g = gains[c]
            out[c] = _track_error(m, c, err[c], t, k, fun[c, 0], g[G_RHOINF], g[G_DPLUS], g[G_DMINUS], out[c])
        m[M_N_SAMPLES] += 1.0
        m[M_T_END] = t
        trig = attitude_trig(xm[3], xm[4], xm[5])
        rx, ry, rz = thrust_direction(trig)  # the thrust direction the controller sees
        if noisy:
            trig = attitude_trig(x[3], x[4], x[5])  # the plant's
        m[M_PEAK_TILT] = min(m[M_PEAK_TILT], trig[0] * trig[2])  # cos phi cos theta, the tilt's cosine
        if not ok:
            code = _failure_code(outer_tr, inner_tr, e_seen, fun, gains)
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
                row[R_D + c] = dtrue[c]
                row[R_DHAT + c] = d_hat[c]
                row[R_S + c] = s[c]
                row[R_E + c] = err[c]
                row[R_RHO + c] = fun[c, 0]
        if k == nstep:
            break
        # --- controller states: observers see the input the controller believes acted ---
        for c in range(6):
            if c < 3:
                gu = u_seen[0] * gin[0] * (rx, ry, rz)[c]
            else:
                gu = u_seen[c - 2] * gin[c]
            z_obs[c] += dt * observer.state_rate(z_obs[c], xm[6 + c], fm[c], gu, gains[c, G_LOBS])
            z_law[c] += dt * z_rate[c]
        att[0, 0], att[0, 1] = command_filter.step(att[0, 0], att[0, 1], phi_cmd, wn, dt)
        att[1, 0], att[1, 1] = command_filter.step(att[1, 0], att[1, 1], theta_cmd, wn, dt)
        # --- plant: n_sub RK4 steps with U held ---
        h = dt / nsub
        for i in range(nsub):
            if i > 0:
                trig = attitude_trig(x[3], x[4], x[5])
            rk4(x, u_true, t + i * h, h, body, dist_code, dist, src, dtrue, work, trig)
    if code != ST_OK:
        m[M_T_STATUS] = k * dt
    m[M_PEAK_TILT] = math.acos(min(1.0, m[M_PEAK_TILT]))  # acos decreases: the peak tilt of the least cosine
    return code


@jit
def _failure_code(outer_tr, inner_tr, e_seen, fun, gains):
    """Why a control law gave up: an error it saw left the funnel of a funnel-transformed loop, or
    else a gain was about to overflow."""
    for c in range(6):
        if (outer_tr if c < 3 else inner_tr) == TR_FUNNEL:
            if bound_ratio(e_seen[c], fun[c, 0], gains[c, G_DPLUS], gains[c, G_DMINUS]) >= 1.0:
                return ST_FUNNEL_EXIT
    return ST_GAIN_OVERFLOW
