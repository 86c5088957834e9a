"""Measurement noise on the fed-back state: normal draws from the counter-based generator
(``counter_rng``, stream 0), so a run's noise is a pure function of its seed and the step.
"""

from ..counter_rng import normal_pair
from ..jit import jit
from ..layout import N_OBSERVABLE
from ..model import plants


@jit
def measure(x, sigma, seed, k, out):
    """The measured state ``out = x + sigma * n`` at step k, n standard normal per component."""
    for pair in range((x.shape[0] + 1) // 2):
        n0, n1 = normal_pair(seed, k, pair)
        i = 2 * pair
        out[i] = x[i] + sigma[i] * n0
        if i + 1 < x.shape[0]:
            out[i + 1] = x[i + 1] + sigma[i + 1] * n1


@jit
def measure_noisy(code, meas, sigma, seed, k, obs, out):
    """The measurement the controller sees at step k: the observables of the true ``meas`` plus noise
    (``noise.measure``; ``obs`` (12,) scratch), the rest derived from them as plant ``code`` does."""
    measure(meas[:N_OBSERVABLE], sigma, seed, k, obs)
    plants.observe(code, obs, out)
