"""Measurement noise on the fed-back state: normal draws from the counter-based generator
(``counter_rng``, stream 0), so a run's noise is a pure function of its seed and the step.
"""

from ..core.counter_rng import normal_quad
from ..core.jit import jit
from ..core.layout import N_OBSERVABLE
from ..model import plants


@jit
def measure(x, sigma, seed, k, out):
    """The measured state ``out = x + sigma * n`` at step k, n standard normal per component."""
    n = x.shape[0]
    for quad in range((n + 3) // 4):
        z = normal_quad(seed, k, quad)
        for j in range(min(4, n - 4 * quad)):
            out[4 * quad + j] = x[4 * quad + j] + sigma[4 * quad + j] * z[j]


@jit
def measure_noisy(code, meas, sigma, seed, k, obs, out):
    """The measurement the controller sees at step k: the observables of the true ``meas`` plus noise
    (``noise.measure``; ``obs`` (12,) scratch), the rest derived from them as plant ``code`` does."""
    measure(meas[:N_OBSERVABLE], sigma, seed, k, obs)
    plants.observe(code, obs, out)
