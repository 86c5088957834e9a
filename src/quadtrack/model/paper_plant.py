"""The paper's plant as a unit: its state, its actuators, one control period of its motion, and the
measurement it hands out (controller-math section 1).

A plant's state array is its own (layout PS_*: the paper's 12 states, then the sines and cosines of its
attitude, kept so that one control period costs one set of trigonometric functions). A controller never
reads it: it reads the measurement (layout MS_*), which any plant can fill.

- ``reset(x0, ps)``: the state at t = 0 from the 12 states of the paper's model.
- ``actuate(ps, p, f_cmd, f, u)``: for the commanded rotor thrusts, the inputs U they ask of the plant in
  state ``ps`` (the commands clipped to the plant's limits, U = A F) and the thrusts ``f`` its rotors give at
  the period's start; returns whether a rotor was clipped. Instant rotors give what U asks.
- ``advance(ps, p, u, t, seed, dt, nsub, body, dist_code, dist, src, d, work)``: ``nsub`` RK4 steps over
  the control period from t = k dt with U held (zero-order hold); ``p`` is the parameter row and ``seed``
  the run's seed (for plants with wind; the paper's plant uses neither).
- ``measure_state(ps, out)``: the true measurement of the state.
- ``measurement_of(obs, out)``: the measurement of 12 observables (a noisy or delayed copy of the true
  ones), the rest derived from them as the plant does.

``model/plants.py`` dispatches to them by the plant's code.
"""

from ..core.jit import jit
from ..core.layout import MS_EULER_RATE, MS_OMEGA, MS_R, N_OBSERVABLE, N_STATE, P_ARM, P_FMAX, P_FMIN, P_KYAW
from .allocation import inputs_from_thrusts, limit_thrusts
from .dynamics import attitude_trig, thrust_direction
from .integrator import rk4

PS_TRIG = N_STATE
"""First of (cos phi, sin phi, cos theta, sin theta, cos psi, sin psi) of the state's attitude, after
the 12 states (layout X ... DPSI)."""
N_PS = PS_TRIG + 6
"""Length of its state."""
N_INTEGRATED = N_STATE
"""The slots its RK4 steps."""


@jit
def rotation_from_trig(trig, out, at):
    """R = Rz(psi) Ry(theta) Rx(phi) (body to world, ZYX) from ``attitude_trig`` into ``out[at:at + 9]``,
    row-major; its third column is ``thrust_direction``, with the same arithmetic."""
    cf, sf, ct, st, cp, sp = trig
    rx, ry, rz = thrust_direction(trig)
    out[at + 0], out[at + 1], out[at + 2] = cp * ct, cp * st * sf - sp * cf, rx
    out[at + 3], out[at + 4], out[at + 5] = sp * ct, sp * st * sf + cp * cf, ry
    out[at + 6], out[at + 7], out[at + 8] = -st, ct * sf, rz


@jit
def observe(x, trig, out):
    """The measurement of the observables ``x`` (position, Euler angles, velocity, Euler rates, the paper
    state's order) whose attitude has the ``attitude_trig`` ``trig``: x itself, the body rates (the paper
    model's, which are the Euler-angle rates) and the rotation matrix."""
    for i in range(N_OBSERVABLE):
        out[i] = x[i]
    for i in range(3):
        out[MS_OMEGA + i] = x[MS_EULER_RATE + i]
    rotation_from_trig(trig, out, MS_R)


@jit
def _cache_trig(ps):
    trig = attitude_trig(ps[3], ps[4], ps[5])
    for i in range(6):
        ps[PS_TRIG + i] = trig[i]


@jit
def trig_of(ps):
    """The cached ``attitude_trig`` of the state ``ps``."""
    return (ps[PS_TRIG], ps[PS_TRIG + 1], ps[PS_TRIG + 2], ps[PS_TRIG + 3], ps[PS_TRIG + 4], ps[PS_TRIG + 5])


@jit
def reset(x0, ps):
    """The plant state at t = 0 from the 12 states of the paper's model ``x0``."""
    for i in range(N_STATE):
        ps[i] = x0[i]
    _cache_trig(ps)


@jit
def actuate(ps, p, f_cmd, f, u):
    """Rotor thrusts ``f`` the rotors give for ``f_cmd`` (the plant's limits) and their inputs ``u``; the
    rotors are instant, so the state ``ps`` does not matter."""
    for i in range(4):
        f[i] = f_cmd[i]
    clipped = limit_thrusts(f, p[P_FMIN], p[P_FMAX])
    inputs_from_thrusts(f, p[P_ARM], p[P_KYAW], u)
    return clipped


@jit
def advance(ps, p, u, t, seed, dt, nsub, body, dist_code, dist, src, d, work):
    """One control period from t: ``nsub`` RK4 steps with ``u`` held; ``d`` carries the disturbances
    from step to step (integrator.rk4)."""
    h = dt / nsub
    trig = trig_of(ps)
    for i in range(nsub):
        if i > 0:
            trig = attitude_trig(ps[3], ps[4], ps[5])
        rk4(ps, u, t + i * h, h, body, dist_code, dist, src, d, work, trig)
    _cache_trig(ps)


@jit
def measure_state(ps, out):
    """The true measurement of the state ``ps``."""
    observe(ps, trig_of(ps), out)


@jit
def measurement_of(obs, out):
    """The measurement of the 12 observables ``obs``: ``observe`` with their ``attitude_trig``."""
    observe(obs, attitude_trig(obs[3], obs[4], obs[5]), out)
