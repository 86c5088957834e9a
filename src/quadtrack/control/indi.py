"""The incremental nonlinear dynamic inversion (INDI) of an attitude channel (Smeur, Chu and de Croon,
"Adaptive incremental nonlinear dynamic inversion for attitude control of micro air vehicles", JGCD 39(3),
2016; docs/lag-aware.md).

About the torque u_0 acting now, a body rate obeys omega' = omega'_0 + G (u - u_0) (G = 1/I of the
belief): the vehicle's model, drift and disturbance are all in the measured omega'_0. So the input that
gives the angular acceleration nu the channel's law asks for is

    u = u_f + G^-1 (nu - omega'_f)

with omega'_f the measured rate's derivative and u_f the torque acting, both through the same low-pass
H(s) = wn^2 / (s^2 + sqrt 2 wn s + wn^2) (second-order Butterworth), so that they are delayed alike. H's
state (y, y') gives both: y' of the rate's filter is H(s) omega'. u_0 is not measured: an actuator model
of the controller's belief gives it, the torque the rotors were believed to let through, delayed by n
control periods and lagged by a first-order tau_m (the rotors' speed lag), u_act' = (u_line - u_act) / tau_m.

In the cascade's channel law u = (nu - f - d_hat) / G this is the disturbance estimate

    d_hat = omega'_f - f - G u_f

(the drift f cancels), in the place of the observer's: INDI estimates the disturbance itself, so a loop
flies one of them, not both (design.Loop refuses both). Both filters and the lag are discretised
exactly for an input held over each control period (zero-order hold): x_k = Ad x_(k-1) + Bd in_k.
"""

import math

from ..core.jit import alive, jit


@jit
def filter_coefficients(wn, dt):
    """The step (a00, a01, a10, a11, b0, b1) of H's state (y, y') over dt: Ad = exp(A dt) with
    A = [[0, 1], [-wn^2, -sqrt 2 wn]] and Bd = (1 - a00, -a10) (H's DC gain is 1)."""
    sigma = wn / math.sqrt(2.0)  # the decay rate, and the damped frequency (zeta = 1 / sqrt 2)
    decay, c, s = math.exp(-sigma * dt), math.cos(sigma * dt), math.sin(sigma * dt)
    a00, a01 = decay * (c + s), decay * s / sigma
    a10, a11 = -decay * wn * wn * s / sigma, decay * (c - s)
    return a00, a01, a10, a11, 1.0 - a00, -a10


@jit
def lag_decay(tau_m, dt):
    """The actuator model's lag over dt: u_act -> decay u_act + (1 - decay) u_line; no lag at tau_m = 0."""
    return math.exp(-dt / tau_m) if tau_m > 0.0 else 0.0


@jit
def filter_step(state, i, x, cfg, k):
    """H's state (y, y') at ``state[i]``, ``state[i + 1]`` stepped with the input x held over the period,
    by the coefficients at ``cfg[k]`` (``filter_coefficients``)."""
    y, yd = state[i], state[i + 1]
    state[i] = cfg[k] * y + cfg[k + 1] * yd + cfg[k + 4] * x
    state[i + 1] = cfg[k + 2] * y + cfg[k + 3] * yd + cfg[k + 5] * x
    return alive(None, state, cfg)


@jit
def actuator_step(state, i, line, n, decay, u):
    """The actuator model at ``state[i]`` over one period for the believed torque u: its delay line at
    ``state[line]`` (newest first) hands on the torque of n periods ago, which the lag follows. Written
    without a branch on n (the line is shifted for n <= 1 too, unread), as the step is kept free of
    reference counting (tests/test_refcounts.py)."""
    held = state[line + max(n - 1, 0)]
    u_line = held if n > 0 else u
    for m in range(n - 1, 0, -1):
        state[line + m] = state[line + m - 1]
    state[line] = u
    state[i] = decay * state[i] + (1.0 - decay) * u_line
    return alive(None, state)


@jit
def estimate(rate_dot_f, f, gain, u_f):
    """The disturbance estimate d_hat = omega'_f - f - G u_f, which makes the channel law INDI's
    u = u_f + G^-1 (nu - omega'_f)."""
    return rate_dot_f - f - gain * u_f
