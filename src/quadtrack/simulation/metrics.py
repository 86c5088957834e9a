"""Per-run figures of merit, read from the kernel's running metrics (layout M_*).

The paper names its table columns but defines none of them; the definitions used here are:

- mean_abs_error: time average of |e| over the valid part of the run, one sample per control step;
  e = x1 - x1d, with phi and theta measured against the filtered attitude command.
- rise_time: 10 %-90 % removal of the initial error, t(|e| <= 0.1 |e(0)|) - t(|e| <= 0.9 |e(0)|),
  each the first such time. Undefined (null) for a channel that starts on its reference or never
  gets there. "min" and "max" are taken over x, y, z and psi, as in the paper's table; "max" is null
  when one of them never rises (listed in "never").
- settling_time: the time after which |e| stays within 5 % of |e(0)| until the end of the run.
- funnel_exits: number of times an error left its prescribed-performance funnel (every controller
  is monitored with the same funnel); funnel_worst: max over the run of |e| / bound (< 1 inside);
  funnel_worst_late: the same once the funnel has closed, rho(t) <= 1.5 rhoinf (null before).
- success (one definition for every controller, with or without a funnel): the run did not diverge
  (status ok) and, once each prescribed funnel has closed, every error stayed inside it:
  funnel_worst_late < 1 on every channel (a channel whose funnel has not closed by the end of the run
  has nothing to break). The prescribed funnel is the configuration's, never a widened or re-opened one.
- funnel_recoveries: times a law re-opened its funnel from the error (the ``recovery`` option), with
  the first and last time; funnel_widened_time: time during which a law's bound was wider than the
  prescribed funnel by more than 1 % of rhoinf (``free_start``, ``saturation_widening``, ``recovery``).
  Reported beside success, never counted as it.
- peak_rotor_thrust / min_rotor_thrust: extremes over the run and the four rotors (N), as produced.
- peak_tilt: max over the run of acos(cos phi cos theta) (rad).
- chattering: total variation of each U_i divided by the run's length, sum |U_i(k+1) - U_i(k)| / T
  (N/s for U1, N m/s for U2..U4).
- thrust_extraction_limited_steps / _from: control steps at which the thrust extraction was limited
  (u_z below uz_min raised to it, or a command tilted beyond tilt_max brought back to it), and the
  first such time.
- command_saturated_fraction: the share of the control steps at which the controller clipped a rotor
  thrust command to its belief's rotor range (0 for a controller that does not report it);
  rotor_saturated_steps: control steps with a rotor at a thrust limit of the plant, whoever clipped it.
"""

import math

import numpy as np

from ..core.layout import (
    CHANNELS,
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
    STATUS_NAMES,
    STATUS_TEXT,
)

TABLE_CHANNELS = ("x", "y", "z", "psi")
"""The channels of the paper's tables."""

DEFINITIONS = {
    "mean_abs_error": "time average of |e| over the run (m, rad)",
    "rise_time": "10 %-90 % removal of the initial error: t(|e| <= 0.1|e0|) - t(|e| <= 0.9|e0|) (s); "
    "max rise is '-' (null) when a channel never rises",
    "settling_time": "time after which |e| stays within 5 % of |e0| (s)",
    "funnel_exits": "times an error left the prescribed-performance funnel",
    "funnel_worst_late": f"largest |e| / funnel bound once the funnel has closed (rho <= {FUNNEL_CLOSED:g} "
    "rhoinf), over the channels: the share of the prescribed steady-state band used",
    "success": f"did not diverge, and every error stayed inside its prescribed funnel once it had closed "
    f"(rho <= {FUNNEL_CLOSED:g} rhoinf)",
    "funnel_recoveries": "times a law re-opened its funnel from the error instead of ending the run",
    "peak_rotor_thrust": "largest rotor thrust over the run (N)",
    "peak_tilt": "largest acos(cos phi cos theta) (rad)",
    "chattering": "total variation of U_i per second, sum |dU_i| / T",
    "command_saturated_fraction": "share of the control steps with a rotor command clipped to the belief's range",
}
"""One-line definitions printed next to the figures."""


def _finite(v):
    """A JSON-safe float: None for NaN or infinity (no non-finite number leaves this module)."""
    v = float(v)
    return v if math.isfinite(v) else None


def worst_channel(metrics: dict, key: str):
    """The largest of a per-channel figure (``funnel_worst``, ``funnel_worst_late``) over the channels
    that have one; None when none has."""
    values = [v for v in metrics[key].values() if v is not None]
    return max(values) if values else None


def succeeded(status: int, late) -> bool:
    """Success, defined once for every controller: status ``status`` is ok (the run did not diverge)
    and no channel's ``late`` figure (funnel_worst_late: |e| / prescribed bound once the funnel has
    closed; NaN or None where it has not closed) reached 1."""
    return status == 0 and not any(v is not None and v >= 1.0 for v in late)


def run_metrics(m: np.ndarray, status: int, dt: float) -> dict:
    """The JSON-ready metrics of one run from its kernel metrics row ``m``."""
    n = max(m[M_N_SAMPLES], 1.0)
    duration = max(m[M_T_END], dt)
    rise, settle = {}, {}
    for c, name in enumerate(CHANNELS):
        has_error = m[M_E0 + c] > 0.0
        rise[name] = _finite(m[M_T90 + c] - m[M_T10 + c]) if has_error else None
        settled = has_error and status == 0 and m[M_TSETTLE + c] < m[M_T_END]
        settle[name] = _finite(m[M_TSETTLE + c] + dt) if settled else None
    table_rises: list[float] = [r for c in TABLE_CHANNELS if (r := rise[c]) is not None]
    # a channel that starts off its reference and never gets there has no finite rise time: the
    # slowest rise is then unknown (null), not the largest of the others
    never = [c for c in TABLE_CHANNELS if m[M_E0 + CHANNELS.index(c)] > 0.0 and rise[c] is None]
    rise_time: dict = {c: rise[c] for c in TABLE_CHANNELS}
    rise_time["min"] = min(table_rises) if table_rises else None
    rise_time["max"] = max(table_rises) if table_rises and not never else None
    rise_time["never"] = never
    late = {c: _finite(m[M_FUNNEL_LATE + i]) for i, c in enumerate(CHANNELS)}
    return {
        "status": STATUS_NAMES[status],
        "diverged": status != 0,
        "success": succeeded(status, late.values()),
        "status_time": _finite(m[M_T_STATUS]),
        "status_text": STATUS_TEXT[status],
        "valid_until": _finite(m[M_T_END]),
        "mean_abs_error": {c: _finite(m[M_SUM_ABS_E + i] / n) for i, c in enumerate(CHANNELS)},
        "initial_error": {c: _finite(m[M_E0 + i]) for i, c in enumerate(CHANNELS)},
        "rise_time": rise_time,
        "rise_time_attitude": {c: rise[c] for c in ("phi", "theta")},
        "settling_time": settle,
        "funnel_exits": int(m[M_FUNNEL_EXITS : M_FUNNEL_EXITS + 6].sum()),
        "funnel_exits_per_channel": {c: int(m[M_FUNNEL_EXITS + i]) for i, c in enumerate(CHANNELS)},
        "funnel_worst": {c: _finite(m[M_FUNNEL_WORST + i]) for i, c in enumerate(CHANNELS)},
        "funnel_worst_late": late,
        "funnel_recoveries": int(m[M_RECOVERIES : M_RECOVERIES + 6].sum()),
        "funnel_recoveries_per_channel": {c: int(m[M_RECOVERIES + i]) for i, c in enumerate(CHANNELS)},
        "funnel_recovery_first": _finite(m[M_T_RECOVER_FIRST]),
        "funnel_recovery_last": _finite(m[M_T_RECOVER_LAST]),
        "funnel_widened_time": float(m[M_WIDENED_STEPS] * dt),
        "peak_rotor_thrust": _finite(m[M_PEAK_F]),
        "min_rotor_thrust": _finite(m[M_MIN_F]),
        "peak_tilt": _finite(m[M_PEAK_TILT]),
        "chattering": {f"U{i + 1}": _finite(m[M_TV_U + i] / duration) for i in range(4)},
        "thrust_extraction_limited_steps": int(m[M_LIMITED_STEPS]),
        "thrust_extraction_limited_from": _finite(m[M_T_LIMITED]),
        "rotor_saturated_steps": int(m[M_SAT_STEPS]),
        "command_saturated_fraction": float(m[M_CMD_SAT_STEPS] / n),
    }
