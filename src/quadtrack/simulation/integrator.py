"""Fixed-step RK4 of the plant with the input held over the step (zero-order hold)."""

from ..jit import jit
from ..disturbances import disturbance
from ..model.dynamics import derivative


@jit
def _stage(x, k, a, out):
    for i in range(x.shape[0]):
        out[i] = x[i] + a * k[i]


@jit
def rk4(x, u, t, h, plant, dist_code, dist, w):
    """Advance ``x`` in place by one RK4 step of length h from time t.

    ``dist_code`` and ``dist`` give the channel disturbances at the stage times; ``w`` is a (6, 12)
    scratch array (four stage slopes, one stage state, one disturbance vector). Loops instead of
    array expressions keep the step free of allocations.
    """
    k1, k2, k3, k4, xs, d = w[0], w[1], w[2], w[3], w[4], w[5]
    disturbance(dist_code, t, dist, d)
    derivative(x, u, d, plant, k1)
    _stage(x, k1, 0.5 * h, xs)
    disturbance(dist_code, t + 0.5 * h, dist, d)
    derivative(xs, u, d, plant, k2)
    _stage(x, k2, 0.5 * h, xs)
    derivative(xs, u, d, plant, k3)
    _stage(x, k3, h, xs)
    disturbance(dist_code, t + h, dist, d)
    derivative(xs, u, d, plant, k4)
    for i in range(x.shape[0]):
        x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
