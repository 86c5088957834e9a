"""Rotors with speed dynamics: a first-order lag w' = (w_target - w) / tau_m on each rotor's speed, speeds
within [w_min, w_max], thrust eta_i k_eta w^2 and reaction torque eta_i k_m w^2 (k_m = k_yaw k_eta, so the
allocation is the paper's), eta_i the rotor's efficiency (1 nominal, below 1 weakened, 0 failed).

The speed limits are held as thrust limits of the parameter row (P_FMIN = k_eta w_min^2, P_FMAX =
k_eta w_max^2). The speed controller maps a commanded thrust to the speed the nominal rotor needs for it,
so a weakened rotor gives eta_i of what it is asked.
"""

import math

from ..core.jit import jit
from ..core.layout import P_ARM, P_EFF, P_FMAX, P_FMIN, P_KETA, P_KYAW, P_TAU_M
from .allocation import inputs_from_thrusts, limit_thrusts, thrusts_from_inputs
from .rigid_body_slots import PS_ROTOR, PS_ROTOR_TARGET

NOT_SPINNING = -1.0
"""Rotor speed of a plant just reset: the first period starts its rotors at their first target (the vehicle
was flying on that command before t = 0)."""


@jit
def actuate(ps, p, f_cmd, f, u):
    """The inputs ``u = A f_s`` of the steady thrusts f_s the rotors settle to for the commands ``f_cmd``
    (clipped to the speed limits, times each rotor's efficiency), which ``command`` makes their targets, and
    the thrusts ``f`` the lagging rotors of the state ``ps`` give now, eta_i k_eta w_i^2 (f_s for rotors at
    rest, which start on their target); returns whether a rotor was at a limit."""
    for i in range(4):
        f[i] = f_cmd[i]
    clipped = limit_thrusts(f, p[P_FMIN], p[P_FMAX])
    for i in range(4):
        f[i] *= p[P_EFF + i]
    inputs_from_thrusts(f, p[P_ARM], p[P_KYAW], u)
    for i in range(4):
        w = ps[PS_ROTOR + i]
        if w != NOT_SPINNING:
            f[i] = p[P_EFF + i] * p[P_KETA] * w * w
    return clipped


@jit
def command(ps, p, u, f):
    """Set the rotors' target speeds for the period from the inputs ``u`` that ``actuate`` gave
    (f = A^-1 u, their steady thrusts; ``f`` (4,) scratch)."""
    thrusts_from_inputs(u, p[P_ARM], p[P_KYAW], f)
    for i in range(4):
        gain = p[P_EFF + i] * p[P_KETA]
        ps[PS_ROTOR_TARGET + i] = math.sqrt(max(f[i], 0.0) / gain) if gain > 0.0 else 0.0
        if ps[PS_ROTOR + i] == NOT_SPINNING:
            ps[PS_ROTOR + i] = ps[PS_ROTOR_TARGET + i]


@jit
def decay(p, s):
    """exp(-s / tau_m), the part of its distance to the target a rotor speed keeps after s seconds (instant
    rotors, tau_m = 0: none)."""
    tau = p[P_TAU_M]
    return math.exp(-s / tau) if tau > 0.0 else 0.0


@jit
def speeds(ps, kept):
    """The four rotor speeds s seconds after the stored ones, their targets held, for ``kept = decay(p, s)``:
    the lag's exact solution w(s) = w_target + (w(0) - w_target) exp(-s / tau_m)."""
    t0, t1, t2, t3 = ps[PS_ROTOR_TARGET], ps[PS_ROTOR_TARGET + 1], ps[PS_ROTOR_TARGET + 2], ps[PS_ROTOR_TARGET + 3]
    return (
        t0 + (ps[PS_ROTOR] - t0) * kept,
        t1 + (ps[PS_ROTOR + 1] - t1) * kept,
        t2 + (ps[PS_ROTOR + 2] - t2) * kept,
        t3 + (ps[PS_ROTOR + 3] - t3) * kept,
    )
