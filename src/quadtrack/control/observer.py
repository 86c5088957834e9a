"""Nonlinear disturbance observer (Chen 2000/2004; controller-math section 7).

d_hat = z + L x2,   z' = -L z - L (L x2 + f + G u),   so that d_tilde' = d' - L d_tilde.
It depends only on the channel's state, drift and the input that actually acted on it, not on the
control law, so every controller can use it; L = 0 switches it off exactly (d_hat stays 0).
"""

from ..core.jit import jit


@jit
def estimate(z, x2, lobs):
    """Disturbance estimate d_hat = z + L x2."""
    return z + lobs * x2


@jit
def state_rate(z, x2, f, gu, lobs):
    """z' = -L z - L (L x2 + f + G u), with G u the input that reached the channel after every clamp."""
    return -lobs * z - lobs * (lobs * x2 + f + gu)
