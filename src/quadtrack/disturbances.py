"""External disturbances d_x .. d_psi, added to the channel accelerations as in the seed.

Every disturbance has the signature ``dist(t, p, out)``: ``p`` has one row per channel with the
kind's parameters (``PARAMETERS``), and the six channel values are written into ``out``. A new kind
is one more function and one more branch of ``disturbance``; the simulator does not change.
"""

import math

from .jit import jit


@jit
def harmonic(t, p, out):
    """d_i = [a sin(w t + phase) + b cos(w t + phase) exp(-c t) + d0] for t >= t_on, else 0.

    The seed's d_i = sin t + 0.5 cos t exp(-0.001 t) is a = 1, b = 0.5, w = 1, c = 0.001; a constant
    disturbance is d0 alone; all zero is no disturbance.
    """
    for i in range(6):
        a, b, w, ph, c, d0, t_on = p[i, 0], p[i, 1], p[i, 2], p[i, 3], p[i, 4], p[i, 5], p[i, 6]
        if t < t_on:
            out[i] = 0.0
        else:
            out[i] = a * math.sin(w * t + ph) + b * math.cos(w * t + ph) * math.exp(-c * t) + d0


DISTURBANCE_NAMES = ("harmonic",)
"""Names of the disturbance kinds, indexed by their code."""


@jit
def disturbance(code, t, p, out):
    """The disturbance of kind ``code`` at time t."""
    harmonic(t, p, out)
PARAMETERS = (("a", "b", "omega", "phase", "decay", "offset", "t_on"),)
"""Parameter names of each kind, in column order."""
