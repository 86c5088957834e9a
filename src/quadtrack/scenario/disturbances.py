"""External disturbances d_x .. d_psi, added to the channel accelerations as in the paper.

Every kind gives one channel's value, ``kind(t, row) -> d``: ``row`` is that channel's row of the
disturbance parameters (``PARAMETERS``, then the kind's own slots). A new kind is one more function and
one more record in ``DISTURBANCES``; the dispatch, the configuration and the simulator follow the records.
Each record also gives ``peak(row)``, an upper bound of |d| over t >= 0 (Python), for the feasibility
warning of ``config.funnel_feasibility``.
"""

import math

import numpy as np

from ..core.jit import jit
from ..core.layout import N_CHANNEL, N_DIST, N_KNOT
from ..core.piece import Parameter, Piece, Table


@jit
def harmonic(t, row):
    """d = a sin(w t + phase) + b cos(w t + phase) exp(-c t) + d0 for t >= t_on, else 0.

    The paper's d_i = sin t + 0.5 cos t exp(-0.001 t) is a = 1, b = 0.5, w = 1, c = 0.001; a constant
    disturbance is d0 alone; all zero is no disturbance.
    """
    a, b, w, ph, c, d0, t_on = row[0], row[1], row[2], row[3], row[4], row[5], row[6]
    if t < t_on:
        return 0.0
    return a * math.sin(w * t + ph) + b * math.cos(w * t + ph) * math.exp(-c * t) + d0


DIST_HARMONIC, DIST_STEP, DIST_CHIRP, DIST_SERIES = 0, 1, 2, 3


@jit
def step(t, row):
    """d = amplitude for t_on <= t < t_off, else 0; t_off = 0: on from t_on to the end of the run."""
    amplitude, t_on, t_off = row[0], row[1], row[2]
    if t < t_on or (t_off > 0.0 and t >= t_off):
        return 0.0
    return amplitude


@jit
def chirp(t, row):
    """d = amplitude sin(2 pi (f0 tau + (f1 - f0) tau^2 / (2 T))) for 0 <= tau = t - t_on <= T, else 0:
    a sine whose frequency sweeps linearly from f0 at t_on to f1 at t_on + T (Hz), T the duration."""
    amplitude, f0, f1, duration, t_on = row[0], row[1], row[2], row[3], row[4]
    tau = t - t_on
    if tau < 0.0 or tau > duration:
        return 0.0
    return amplitude * math.sin(2.0 * math.pi * tau * (f0 + 0.5 * (f1 - f0) * tau / duration))


SERIES_N = 2
"""Slot of a time series' row after its parameters (scale, t_on): the number of samples n (1 to
``layout.N_KNOT``; 0: no disturbance on the channel)."""
SERIES_T = SERIES_N + 1  # the sample times t_0 < ... < t_{n-1} (s, on the file's clock)
SERIES_D = SERIES_T + N_KNOT  # the sample values d_0 .. d_{n-1}


@jit
def series(t, row):
    """d = scale x the samples linearly interpolated at tau = t - t_on, the end values held outside the
    samples' span (as numpy.interp); a row claiming more samples than it holds gives NaN."""
    scale, tau, count = row[0], t - row[1], row[SERIES_N]
    if count == 0.0:
        return 0.0
    if not 1.0 <= count <= N_KNOT:
        return math.nan
    last = int(count) - 1
    if tau <= row[SERIES_T]:
        return scale * row[SERIES_D]
    if tau >= row[SERIES_T + last]:
        return scale * row[SERIES_D + last]
    lo, hi = 0, last  # bisection for t_lo <= tau < t_hi, hi = lo + 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if row[SERIES_T + mid] <= tau:
            lo = mid
        else:
            hi = mid
    t0, d0 = row[SERIES_T + lo], row[SERIES_D + lo]
    slope = (row[SERIES_D + hi] - d0) / (row[SERIES_T + hi] - t0)
    return scale * (slope * (tau - t0) + d0)


@jit
def _unknown(t, row):
    """A disturbance no record has: NaN (the run ends as non-finite)."""
    return math.nan


def _largest(values) -> float:
    """max |v| of ``values``, 0 for none: linear interpolation never leaves the samples' range."""
    return float(np.max(np.abs(values), initial=0.0))


AMPLITUDE = Parameter("amplitude", default=0.0, free=True, unit="m/s^2 on x, y, z; rad/s^2 on phi, theta, psi")
T_ON = Parameter("t_on", ge=0, default=0.0, unit="s")
"""The parameters several pieces share: an amplitude, and the time a piece starts."""

DISTURBANCE = "disturbance"
DISTURBANCES = Table(
    DISTURBANCE,
    (
        Piece(
            DISTURBANCE,
            "harmonic",
            DIST_HARMONIC,
            harmonic,
            "a sin(w t + phase) + b cos(w t + phase) exp(-decay t) + offset from t_on",
            (
                Parameter(
                    "a", default=0.0, free=True, unit="m/s^2 on x, y, z; rad/s^2 on phi, theta, psi (as b and offset)"
                ),
                Parameter("b", default=0.0, free=True),
                Parameter("omega", ge=0, default=0.0, unit="rad/s"),
                Parameter("phase", default=0.0, free=True, unit="rad"),
                Parameter("decay", ge=0, default=0.0, unit="1/s"),
                Parameter("offset", default=0.0, free=True),
                T_ON,
            ),
            peak=lambda row: abs(row[0]) + abs(row[1]) + abs(row[5]),
        ),
        Piece(
            DISTURBANCE,
            "step",
            DIST_STEP,
            step,
            "amplitude from t_on to t_off (t_off = 0: to the end of the run)",
            (
                AMPLITUDE,
                T_ON,
                Parameter("t_off", ge=0, default=0.0, unit="s; 0: no end, else after t_on"),
            ),
            peak=lambda row: abs(row[0]),
        ),
        Piece(
            DISTURBANCE,
            "chirp",
            DIST_CHIRP,
            chirp,
            "amplitude sin(2 pi f tau), f swept linearly from f0 to f1 over duration seconds from t_on",
            (
                AMPLITUDE,
                Parameter("f0", ge=0, default=0.0, unit="Hz, at t_on"),
                Parameter("f1", ge=0, default=0.0, unit="Hz, at t_on + duration"),
                Parameter("duration", gt=0, default=10.0, unit="s; zero after it"),
                T_ON,
            ),
            peak=lambda row: abs(row[0]),
        ),
        Piece(
            DISTURBANCE,
            "series",
            DIST_SERIES,
            series,
            "samples read from a CSV file, linearly interpolated, the end values held, scaled, shifted by t_on",
            (
                Parameter("scale", default=1.0, free=True, unit="factor on the file's values"),
                Parameter("t_on", ge=0, default=0.0, unit="s: the run's time of the file's t = 0"),
            ),
            peak=lambda row: abs(row[0]) * _largest(row[SERIES_D : SERIES_D + int(row[SERIES_N])]),
        ),
    ),
    _unknown,
)
"""The registry records of the disturbance kinds; parameters are the first columns of a channel's row,
no disturbance when left out."""

channel_disturbance = DISTURBANCES.dispatch
"""``channel_disturbance(code, t, row)``: one channel's disturbance of kind ``code`` at time t (NaN for an
unknown code)."""

DISTURBANCE_NAMES = DISTURBANCES.names
"""Names of the disturbance kinds, indexed by their code."""


@jit
def sources(p):
    """For each channel, the first channel with the same parameters (itself if none before it has):
    computed once per run, so that ``disturbance`` evaluates each distinct row once (the paper puts
    one disturbance on all six channels)."""
    src = np.arange(N_CHANNEL)
    for i in range(N_CHANNEL):
        for j in range(i):
            same = True
            for n in range(N_DIST):
                if p[i, n] != p[j, n]:
                    same = False
                    break
            if same:
                src[i] = j
                break
    return src


@jit
def disturbance(code, t, p, src, out):
    """The six channel disturbances of kind ``code`` at time t into ``out``; ``src`` is ``sources(p)``."""
    for i in range(N_CHANNEL):
        out[i] = out[src[i]] if src[i] < i else channel_disturbance(code, t, p[i])


PARAMETERS = tuple(kind.names for kind in DISTURBANCES.pieces)
"""Parameter names of each kind, in column order."""
