"""A compiled LQR about hover: a controller of another shape than the cascade, one module and one record.

The worked example of ``control/modules.py``'s contract (docs/architecture.md, "A controller"). The
belief's hover dynamics, per axis in the heading frame: x'' = g theta, y'' = -g phi, z'' = dU1 / m,
phi'' = U2 / Ix, theta'' = U3 / Iy, psi'' = U4 / Iz. ``gains`` solves the continuous Riccati equation
(scipy) for K (4 x 12); the step is U = U_ff - K e on the 12 errors (position and velocity in the
heading frame, the attitude against the attitude that gives the reference's horizontal acceleration,
the Euler rates), U_ff = (m (g + z_d''), 0, 0, 0), and the rotor thrusts are the belief's allocation
of U. It has no integral action and no funnel of its own (``REPORTS_FUNNEL`` False): the monitor judges
it against the run's prescribed funnel.

Its record (``controllers.LQR``) names its weights per loop, ``Translation`` (x, y, z) and ``Rotation``
(phi, theta, psi), which the tuner searches and the configuration's ``[controller.outer]`` and
``[controller.inner]`` tables override; ``row`` turns them into the parameter row.

It saturates to its own model. The roll and pitch rows hold an attitude command implicitly: U2 =
-K_phi (phi - phi_c) - ..., phi_c = phi_ff - (K's position and velocity terms of the row) / K_phi, and
likewise theta_c; a command tilted beyond the bound ``tilt_max`` (the configuration's ``[controller]
tilt_max``, as for the cascade) has (phi_c, theta_c) scaled back to it, and the rotor thrusts are mixed
into the belief's rotor thrust range (layout P_FMIN, P_FMAX) as the ``[controller] mixer`` says, both
reported in the diagnostics (DG_LIMITED, DG_SATURATED).
"""

import math
from dataclasses import asdict, dataclass
from typing import ClassVar

import numpy as np

from ..core.jit import alive, jit
from ..core.layout import (
    DG_ATT,
    DG_E,
    DG_LIMITED,
    DG_SATURATED,
    DG_U,
    MS_EULER,
    MS_EULER_RATE,
    MS_POS,
    MS_VEL,
    P_ARM,
    P_FMAX,
    P_FMIN,
    P_GRAV,
    P_IX,
    P_IY,
    P_IZ,
    P_KYAW,
    P_MASS,
    ST_OK,
)
from ..model.allocation import PRIORITISED, mix, thrusts_from_inputs
from .cascade_slots import C_MIXER, C_TILT_MAX

N_K = 48
"""K, row-major (4, 12): the first slots of the parameter row."""
LQ_TILT = N_K
"""The slot of the bound on the commanded tilt (rad; 0: none)."""
LQ_MIXER = LQ_TILT + 1
"""The slot of the rotor mixing's code (model/allocation.py MIXERS)."""
N_PARAM = LQ_MIXER + 1
N_CFG = 6
"""The belief's mass, gravity, arm, yaw coefficient and rotor thrust range."""
N_MEMORY = 1
"""No state is carried (one unused slot)."""
REPORTS_FUNNEL = False
"""The monitor writes the prescribed funnel into the diagnostics."""
OUTER = (0, 1, 2, 6, 7, 8)
"""The errors of the outer loop (position and velocity): their terms of a row make its attitude command."""


class _Loop:
    """What the LQR's two loop records share: the module that flies them, no error transform, and their
    weights by the configuration's names (``[controller.outer]``, ``[controller.inner]``)."""

    MODULE: ClassVar[str] = "lqr"
    transform: ClassVar[str] = "raw"

    def gains(self) -> dict:
        """The weights by their configuration names."""
        return {k: v for k, v in asdict(self).items() if k != "funnels"}  # type: ignore[call-overload]


@dataclass(frozen=True)
class Translation(_Loop):
    """The outer loop's weights: ``q`` on the position errors (1/m^2), ``q_rate`` on the velocity errors
    ((s/m)^2), ``r`` on U1 (1/N^2); ``funnels`` the three (x, y, z) the monitor judges it against."""

    q: float
    q_rate: float
    r: float
    funnels: tuple


@dataclass(frozen=True)
class Rotation(_Loop):
    """The inner loop's weights: ``q``, ``q_rate`` on the roll and pitch errors and rates (1/rad^2,
    (s/rad)^2), ``r`` on U2 and U3 (1/(N m)^2), and the yaw's own ``q_yaw``, ``q_yaw_rate``, ``r_yaw``
    (U4); ``funnels`` the three (phi, theta, psi) the monitor judges it against."""

    q: float
    q_rate: float
    r: float
    q_yaw: float
    q_yaw_rate: float
    r_yaw: float
    funnels: tuple


def weights(outer: Translation, inner: Rotation) -> tuple:
    """The diagonals of Q (12: position, attitude, velocity, Euler rates) and R (4: U1..U4)."""
    q = (*(outer.q,) * 3, inner.q, inner.q, inner.q_yaw, *(outer.q_rate,) * 3, inner.q_rate, inner.q_rate)
    return (*q, inner.q_yaw_rate), (outer.r, inner.r, inner.r, inner.r_yaw)


def row(design, ctrl, model) -> np.ndarray:
    """The parameter row of ``design`` (its loops a ``Translation`` and a ``Rotation``) on the belief
    ``model``; of the loop settings ``ctrl`` the tilt bound and the rotor mixing apply."""
    q, r = weights(design.outer, design.inner)
    return np.append(gains(model, q, r, ctrl[C_TILT_MAX]), ctrl[C_MIXER])


def gains(model, q, r, tilt_max) -> np.ndarray:
    """The parameter row up to LQ_MIXER: K = R^-1 B^T P of the belief ``model`` (layout P_*) linearised about
    hover, P the solution of the continuous algebraic Riccati equation for weights ``q`` (12) and ``r`` (4),
    then the bound ``tilt_max`` on the commanded tilt (rad; 0: none)."""
    from scipy.linalg import solve_continuous_are

    a, b = np.zeros((12, 12)), np.zeros((12, 4))
    a[0:6, 6:12] = np.eye(6)
    a[6, 4], a[7, 3] = model[P_GRAV], -model[P_GRAV]
    b[8, 0], b[9, 1], b[10, 2], b[11, 3] = 1 / model[P_MASS], 1 / model[P_IX], 1 / model[P_IY], 1 / model[P_IZ]
    qm, rm = np.diag(q), np.diag(r)
    k = np.linalg.solve(rm, b.T @ solve_continuous_are(a, b, qm, rm)).reshape(-1)
    return np.append(k, tilt_max)


@jit
def setup(params, model, dt, cfg):
    """The belief's constants the step needs."""
    cfg[0], cfg[1], cfg[2], cfg[3] = model[P_MASS], model[P_GRAV], model[P_ARM], model[P_KYAW]
    cfg[4], cfg[5] = model[P_FMIN], model[P_FMAX]


@jit
def reset(params, cfg, state, meas, t0):
    """Nothing to carry."""
    state[:] = 0.0


@jit
def workspace(params):
    """K as a (4, 12) view of the parameter row (made once per run), the errors (12) and U (4)."""
    return params[:N_K].reshape((4, 12)), np.zeros(12), np.zeros(4)


@jit
def limit_tilt(k_gain, e, u, phi_ff, theta_ff, tilt_max):
    """Bring the attitude command that U2, U3 hold back to the bound ``tilt_max`` (0: none): with
    phi_c = phi_ff - o_1 / K_phi (o_1 the outer errors' terms of U2's row) and theta_c likewise, a
    command whose norm |(phi_c, theta_c)| (at least its tilt acos(cos phi_c cos theta_c)) exceeds the bound
    is scaled to it, U_j moved by K_j (c' - c). Returns whether it was."""
    k_phi, k_theta = k_gain[1, 3], k_gain[2, 4]
    if not (tilt_max > 0.0 and k_phi != 0.0 and k_theta != 0.0):
        return False
    o_phi, o_theta = 0.0, 0.0
    for j in OUTER:
        o_phi += k_gain[1, j] * e[j]
        o_theta += k_gain[2, j] * e[j]
    phi_c, theta_c = phi_ff - o_phi / k_phi, theta_ff - o_theta / k_theta
    tilt = math.sqrt(phi_c * phi_c + theta_c * theta_c)
    if not tilt > tilt_max:
        return False
    shrink = tilt_max / tilt - 1.0  # c' - c = shrink c
    u[1] += k_phi * shrink * phi_c
    u[2] += k_theta * shrink * theta_c
    return True


@jit
def step(params, cfg, state, t, meas, r, f_cmd, diag, work):
    """U = U_ff - K e within the tilt bound, allocated to rotor thrusts within the belief's range; the
    errors, the attitude references, U and both limits into ``diag``."""
    k_gain, e, u = work
    mass, g = cfg[0], cfg[1]
    psi = meas[MS_EULER + 2]
    c, s = math.cos(psi), math.sin(psi)
    theta_ff = (c * r[0, 2] + s * r[1, 2]) / g  # the attitude giving the reference's acceleration
    phi_ff = -(-s * r[0, 2] + c * r[1, 2]) / g
    dx, dy = meas[MS_POS] - r[0, 0], meas[MS_POS + 1] - r[1, 0]
    dvx, dvy = meas[MS_VEL] - r[0, 1], meas[MS_VEL + 1] - r[1, 1]
    e[0], e[1], e[2] = c * dx + s * dy, -s * dx + c * dy, meas[MS_POS + 2] - r[2, 0]
    e[6], e[7], e[8] = c * dvx + s * dvy, -s * dvx + c * dvy, meas[MS_VEL + 2] - r[2, 1]
    e[3], e[4], e[5] = meas[MS_EULER] - phi_ff, meas[MS_EULER + 1] - theta_ff, psi - r[3, 0]
    e[9], e[10], e[11] = meas[MS_EULER_RATE], meas[MS_EULER_RATE + 1], meas[MS_EULER_RATE + 2] - r[3, 1]
    for i in range(4):
        u[i] = 0.0
        for j in range(12):
            u[i] -= k_gain[i, j] * e[j]
    u[0] += mass * (g + r[2, 2])
    limited = limit_tilt(k_gain, e, u, phi_ff, theta_ff, params[LQ_TILT])
    thrusts_from_inputs(u, cfg[2], cfg[3], f_cmd)
    saturated = mix(f_cmd, u, cfg[3], cfg[4], cfg[5], params[LQ_MIXER] == PRIORITISED)
    diag[DG_SATURATED] = 1.0 if saturated else 0.0
    diag[DG_LIMITED] = 1.0 if limited else 0.0
    for i in range(3):
        diag[DG_E + i] = meas[MS_POS + i] - r[i, 0]
        diag[DG_E + 3 + i] = e[3 + i]
    diag[DG_ATT], diag[DG_ATT + 1], diag[DG_ATT + 2] = phi_ff, theta_ff, r[3, 0]
    for i in range(4):
        diag[DG_U + i] = u[i]
    return alive(ST_OK, params, cfg, state, meas, r, f_cmd, diag)
