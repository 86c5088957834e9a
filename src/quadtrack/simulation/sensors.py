"""What the controller sees: the true measurement delayed by whole control periods, plus noise.

At step k the sensors hand out the observables of step k - delay (those of step 0 before then) with the
measurement noise of step k (``noise.measure``), the rest of the measurement derived from them as the
plant does (``plants.observe``). ``history`` (delay + 1, N_OBSERVABLE) keeps the last delay + 1 true
observables, row k mod (delay + 1) for step k.
"""

from ..core.jit import jit
from ..core.layout import N_OBSERVABLE
from ..model import plants
from .noise import measure


@jit
def sensed(sigma, delay):
    """Whether the controller's measurement differs from the true one: noise or a delay."""
    if delay > 0:
        return True
    for i in range(sigma.shape[0]):
        if sigma[i] != 0.0:
            return True
    return False


@jit
def sense(code, meas, sigma, seed, k, delay, history, obs, seen):
    """The measurement ``seen`` of step k for the true ``meas`` of plant ``code`` (``obs`` (12,) scratch).
    Without a delay the history's one row is this step's."""
    n = delay + 1
    row = k % n
    for i in range(N_OBSERVABLE):
        history[row, i] = meas[i]
    old = (k - delay) % n if k >= delay else 0
    for i in range(N_OBSERVABLE):
        obs[i] = history[old, i]
    measure(obs, sigma, seed, k, obs)
    plants.observe(code, obs, seen)
