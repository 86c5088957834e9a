"""Command filter for the attitude references of the inner loop (controller-math section 2).

The paper does not say where phi_d', phi_d'', theta_d', theta_d'' come from. A critically damped
second-order filter x'' = wn^2 (cmd - x) - 2 wn x' gives them from its states; its bandwidth wn
is set well above the outer loop's. Stepped with semi-implicit Euler at the control rate.
"""

from ..core.jit import jit


@jit
def acceleration(x, v, cmd, wn):
    """Filtered second derivative x'' = wn^2 (cmd - x) - 2 wn x'."""
    return wn * wn * (cmd - x) - 2.0 * wn * v


@jit
def step(x, v, cmd, wn, dt):
    """One step: returns the new (x, x')."""
    v = v + dt * acceleration(x, v, cmd, wn)
    return x + dt * v, v
