"""External disturbances d_x .. d_psi, added to the channel accelerations as in the seed.

Every kind gives one channel's value, ``kind(t, row) -> d``: ``row`` is that channel's row of the
disturbance parameters (``PARAMETERS``). A new kind is one more function, one more branch of
``channel_disturbance`` and one more record in ``DISTURBANCES``; the simulator does not change.
"""

import math

import numpy as np

from .jit import jit
from .layout import N_CHANNEL, N_DIST
from .piece import Parameter, Piece, Table


@jit
def harmonic(t, row):
    """d = a sin(w t + phase) + b cos(w t + phase) exp(-c t) + d0 for t >= t_on, else 0.

    The seed's d_i = sin t + 0.5 cos t exp(-0.001 t) is a = 1, b = 0.5, w = 1, c = 0.001; a constant
    disturbance is d0 alone; all zero is no disturbance.
    """
    a, b, w, ph, c, d0, t_on = row[0], row[1], row[2], row[3], row[4], row[5], row[6]
    if t < t_on:
        return 0.0
    return a * math.sin(w * t + ph) + b * math.cos(w * t + ph) * math.exp(-c * t) + d0


DIST_HARMONIC = 0


@jit
def _unknown(t, row):
    """A disturbance no record has: NaN (the run ends as non-finite)."""
    return math.nan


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
                Parameter("t_on", ge=0, default=0.0, unit="s"),
            ),
        ),
    ),
    _unknown,
)
"""The registry records of the disturbance kinds; parameters are the columns of a channel's row, all zero
(no disturbance) when left out."""

channel_disturbance = DISTURBANCES.dispatch
"""``channel_disturbance(code, t, row)``: one channel's disturbance of kind ``code`` at time t (NaN for an
unknown code)."""

DISTURBANCE_NAMES = DISTURBANCES.names
"""Names of the disturbance kinds, indexed by their code."""


@jit
def sources(p):
    """For each channel, the first channel with the same parameters (itself if none before it has):
    computed once per run, so that ``disturbance`` evaluates each distinct row once (the seed puts
    one disturbance on all six channels)."""
    src = np.arange(N_CHANNEL)
    for i in range(N_CHANNEL):
        for j in range(i):
            same = True
            for n in range(N_DIST):
                same = same and p[i, n] == p[j, n]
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
