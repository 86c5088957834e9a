"""The monitor: the run's status and its metrics, folded in on the fly from the true measurement, the
reference and the controller's diagnostics (layout M_*; metrics.py states the definitions).

It judges every controller alike: the tracking errors are the true ones (never the noisy measurement),
phi and theta measured against the controller's own attitude references (``DG_ATT``), and every error
against the same prescribed funnel (the funnel columns of the gain rows), whether or not the controller
transforms its error with it.
"""

import math

import numpy as np

from ..control.funnel import bound_ratio, performance
from ..core.jit import jit
from ..core.layout import (
    DG_ATT,
    DG_BOUND,
    DG_LIMITED,
    DG_REOPEN,
    DG_RHO,
    DG_SATURATED,
    FN_DMINUS,
    FN_DPLUS,
    FN_KAPPA,
    FN_RHO0,
    FN_RHOINF,
    FUNNEL_CLOSED,
    M_CMD_SAT_STEPS,
    M_E0,
    M_FUNNEL_EXITS,
    M_FUNNEL_LATE,
    M_FUNNEL_WORST,
    M_LIMITED_STEPS,
    M_MIN_F,
    M_N_SAMPLES,
    M_PEAK_F,
    M_PEAK_TILT,
    M_RECOVERIES,
    M_SAT_STEPS,
    M_SUM_ABS_E,
    M_T10,
    M_T90,
    M_T_END,
    M_T_LIMITED,
    M_T_RECOVER_FIRST,
    M_T_RECOVER_LAST,
    M_T_STATUS,
    M_TSETTLE,
    M_TV_U,
    M_WIDENED_STEPS,
    MS_EULER,
    MS_EULER_RATE,
    MS_R,
    MS_VEL,
    N_OBSERVABLE,
    ST_NONFINITE,
    ST_OK,
    ST_STATE_LIMIT,
)

# Physical sanity limits: beyond them the run has diverged (layout.ST_STATE_LIMIT).
POSITION_LIMIT = 1.0e4  # m
VELOCITY_LIMIT = 1.0e3  # m/s
TILT_LIMIT = 0.5 * math.pi  # rad, roll or pitch: the thrust no longer points up
RATE_LIMIT = 1.0e3  # rad/s

WIDENED_SHARE = 0.01
"""A law's bound counts as widened while it exceeds the prescribed funnel by more than this share of
rhoinf (an added width decays exponentially and never reaches 0 exactly)."""

# Error fractions behind the rise and settling times (metrics.py states the definitions).
RISE_START, RISE_END, SETTLE_BAND = 0.9, 0.1, 0.05


@jit
def state_status(meas):
    """ST_OK, or why the true measurement ``meas`` says the run has diverged (a value that is not a number
    before one past its limit)."""
    finite, inside = True, abs(meas[MS_EULER]) < TILT_LIMIT and abs(meas[MS_EULER + 1]) < TILT_LIMIT
    for i in range(N_OBSERVABLE):
        finite &= math.isfinite(meas[i])
    for i in range(3):
        inside &= abs(meas[i]) <= POSITION_LIMIT
        inside &= abs(meas[MS_VEL + i]) <= VELOCITY_LIMIT and abs(meas[MS_EULER_RATE + i]) <= RATE_LIMIT
    if not finite:
        return ST_NONFINITE
    return ST_OK if inside else ST_STATE_LIMIT


@jit
def init_metrics(m):
    """A metrics row before the first sample."""
    m[:] = 0.0
    m[M_T10 : M_T10 + 6] = np.nan
    m[M_FUNNEL_LATE : M_FUNNEL_LATE + 6] = np.nan
    m[M_T90 : M_T90 + 6] = np.nan
    m[M_MIN_F] = np.inf
    m[M_PEAK_F] = -np.inf
    m[M_PEAK_TILT] = 1.0  # the cosine of the peak tilt while the run goes on
    m[M_T_STATUS] = np.nan
    m[M_T_LIMITED] = np.nan
    m[M_T_RECOVER_FIRST] = np.nan
    m[M_T_RECOVER_LAST] = np.nan


@jit
def track_error(m, c, e, t, k, rho, rhoinf, dplus, dminus, was_out):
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
    m[M_FUNNEL_EXITS + c] += 1.0 if out and not was_out else 0.0
    return out


@jit
def true_error(meas, r, diag, c):
    """The true tracking error of channel c: x, y, z and psi against the reference, phi and theta
    against the controller's attitude references."""
    reference, attitude = r[min(c, 3), 0], diag[DG_ATT + max(c - 3, 0)]
    return meas[c] - (attitude if c == 3 or c == 4 else reference)


@jit
def prescribe(t, funnel, diag):
    """The prescribed funnel's rho(t) (``funnel`` (6, N_FUNNEL), layout FN_*) into the diagnostics (DG_RHO)
    of a controller that holds itself to no funnel of its own: it is judged against the run's."""
    for c in range(6):
        diag[DG_RHO + c] = performance(t, funnel[c, FN_RHO0], funnel[c, FN_RHOINF], funnel[c, FN_KAPPA])[0]


@jit
def sample(m, k, t, meas, r, diag, funnel, out):
    """Fold the sample of control step k (time t) into ``m``: every channel's true error against the
    funnel ``diag`` reports (``out`` (6,) bool: which channel is outside, updated), the re-opened and
    widened funnels of the laws (DG_REOPEN, DG_BOUND against DG_RHO), the controller's clipped rotor
    commands (DG_SATURATED), the thrust extraction's limit and the tilt."""
    for c in range(6):
        out[c] = track_error(
            m,
            c,
            true_error(meas, r, diag, c),
            t,
            k,
            diag[DG_RHO + c],
            funnel[c, FN_RHOINF],
            funnel[c, FN_DPLUS],
            funnel[c, FN_DMINUS],
            out[c],
        )
    widened = False
    for c in range(6):
        # False for NaN: a law without the slot
        widened = widened or diag[DG_BOUND + c] - diag[DG_RHO + c] > WIDENED_SHARE * funnel[c, FN_RHOINF]
        if diag[DG_REOPEN + c] > 0.0:
            m[M_RECOVERIES + c] += 1.0
            if math.isnan(m[M_T_RECOVER_FIRST]):
                m[M_T_RECOVER_FIRST] = t
            m[M_T_RECOVER_LAST] = t
    if widened:
        m[M_WIDENED_STEPS] += 1.0
    if diag[DG_SATURATED] > 0.0:  # False for NaN: a controller that does not report it
        m[M_CMD_SAT_STEPS] += 1.0
    if diag[DG_LIMITED] != 0.0:
        m[M_LIMITED_STEPS] += 1.0
        if math.isnan(m[M_T_LIMITED]):
            m[M_T_LIMITED] = t
    m[M_N_SAMPLES] += 1.0
    m[M_T_END] = t
    m[M_PEAK_TILT] = min(m[M_PEAK_TILT], meas[MS_R + 8])  # R[2, 2] = cos phi cos theta, the tilt's cosine


@jit
def actuation(m, k, f, u, u_prev, clipped):
    """Fold the rotor thrusts ``f`` and inputs ``u`` of step k into ``m``; ``u_prev`` keeps the last U."""
    if clipped:
        m[M_SAT_STEPS] += 1.0
    for i in range(4):
        m[M_PEAK_F] = max(m[M_PEAK_F], f[i])
        m[M_MIN_F] = min(m[M_MIN_F], f[i])
        if k > 0:
            m[M_TV_U + i] += abs(u[i] - u_prev[i])
        u_prev[i] = u[i]


@jit
def finite_inputs(u):
    """Whether all four inputs are finite numbers."""
    return math.isfinite(u[0]) & math.isfinite(u[1]) & math.isfinite(u[2]) & math.isfinite(u[3])


@jit
def finish(m, code, t):
    """Close the metrics of a run that ended with status ``code`` at time t."""
    if code != ST_OK:
        m[M_T_STATUS] = t
    m[M_PEAK_TILT] = math.acos(min(1.0, m[M_PEAK_TILT]))  # acos decreases: the peak tilt of the least cosine
