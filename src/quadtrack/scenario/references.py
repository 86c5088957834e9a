"""Reference trajectories with analytic derivatives.

Every reference has the signature ``ref(t, p, out)`` and a code in ``reference``: it writes into ``out``
(4 x 3) the rows x, y, z, psi and the columns value, first and second time derivative. ``p`` holds the
kind's parameters in the order of its registry record (``REFERENCES``); unused slots are ignored. The
last two slots of ``p`` scale whatever the kind gives (``reference``): the excursion from its start and
its clock, one function for every kind.
"""

import math

from ..core.jit import jit
from ..core.layout import RP_LOG_AMPLITUDE, RP_LOG_SPEED
from ..core.piece import Parameter, Piece, Table

_W5, _W10 = math.pi / 5.0, math.pi / 10.0


@jit
def paper(t, p, out):
    """The paper's trajectory [sin(pi t/5), cos(pi t/10) - 1, t + 0.5, psi = 0]; pi/5 = 2 pi/10, so one sine and
    cosine give both harmonics (double-angle formulas)."""
    s10, c10 = math.sin(_W10 * t), math.cos(_W10 * t)
    s5, c5 = 2.0 * s10 * c10, (c10 - s10) * (c10 + s10)
    out[0, 0] = s5
    out[0, 1] = _W5 * c5
    out[0, 2] = -_W5 * _W5 * s5
    out[1, 0] = c10 - 1.0
    out[1, 1] = -_W10 * s10
    out[1, 2] = -_W10 * _W10 * c10
    out[2, 0] = t + 0.5
    out[2, 1] = 1.0
    out[2, 2] = 0.0
    out[3, :] = 0.0


@jit
def hover(t, p, out):
    """Constant point (x, y, z) with constant yaw psi."""
    out[:, 1:] = 0.0
    for i in range(4):
        out[i, 0] = p[i]


@jit
def circle(t, p, out):
    """Circle of radius R at angular rate w about (cx, cy), at height z0 + vz t, constant yaw psi."""
    radius, w, cx, cy, z0, vz, psi = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    c, s = math.cos(w * t), math.sin(w * t)
    out[0, 0], out[0, 1], out[0, 2] = cx + radius * c, -radius * w * s, -radius * w * w * c
    out[1, 0], out[1, 1], out[1, 2] = cy + radius * s, radius * w * c, -radius * w * w * s
    out[2, 0], out[2, 1], out[2, 2] = z0 + vz * t, vz, 0.0
    out[3, 0], out[3, 1], out[3, 2] = psi, 0.0, 0.0


@jit
def figure_eight(t, p, out):
    """Lemniscate x = cx + A sin(w t), y = cy + B sin(2 w t) at height z0, constant yaw psi."""
    ax, by, w, cx, cy, z0, psi = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    s1, c1 = math.sin(w * t), math.cos(w * t)
    s2, c2 = math.sin(2.0 * w * t), math.cos(2.0 * w * t)
    out[0, 0], out[0, 1], out[0, 2] = cx + ax * s1, ax * w * c1, -ax * w * w * s1
    out[1, 0], out[1, 1], out[1, 2] = cy + by * s2, 2.0 * by * w * c2, -4.0 * by * w * w * s2
    out[2, 0], out[2, 1], out[2, 2] = z0, 0.0, 0.0
    out[3, 0], out[3, 1], out[3, 2] = psi, 0.0, 0.0


REF_PAPER, REF_HOVER, REF_CIRCLE, REF_FIGURE_EIGHT = 0, 1, 2, 3


@jit
def _unknown(t, p, out):
    """A reference no record has: NaN (the run ends as non-finite)."""
    out[:, :] = math.nan


def _free(name: str, default: float, unit: str) -> Parameter:
    # a point, a radius or a rate of either sign is a trajectory: every reference parameter is free
    return Parameter(name, default=default, free=True, unit=unit)


_CENTRE = (_free("cx", 0.0, "m"), _free("cy", 0.0, "m"), _free("z0", 0.0, "m"))
REFERENCE = "reference"
REFERENCES = Table(
    REFERENCE,
    (
        Piece(REFERENCE, "paper", REF_PAPER, paper, "the paper's [sin(pi t/5), cos(pi t/10) - 1, t + 0.5], yaw 0"),
        Piece(
            REFERENCE,
            "hover",
            REF_HOVER,
            hover,
            "a constant point (x, y, z) with constant yaw psi",
            (_free("x", 0.0, "m"), _free("y", 0.0, "m"), _free("z", 0.0, "m"), _free("psi", 0.0, "rad")),
        ),
        Piece(
            REFERENCE,
            "circle",
            REF_CIRCLE,
            circle,
            "a circle about (cx, cy), climbing at vz, constant yaw",
            (
                _free("radius", 0.5, "m"),
                _free("omega", 0.5, "rad/s"),
                *_CENTRE,
                _free("vz", 0.0, "m/s"),
                _free("psi", 0.0, "rad"),
            ),
        ),
        Piece(
            REFERENCE,
            "figure_eight",
            REF_FIGURE_EIGHT,
            figure_eight,
            "a lemniscate x = cx + ax sin(w t), y = cy + by sin(2 w t), constant yaw",
            (
                _free("ax", 1.0, "m"),
                _free("by", 0.5, "m"),
                _free("omega", 0.5, "rad/s"),
                *_CENTRE,
                _free("psi", 0.0, "rad"),
            ),
        ),
    ),
    _unknown,
)
"""The registry records of the references, with the value a parameter left out takes. The circle and the
figure-eight lie about the origin and go round at 0.5 rad/s (one lap in 12.6 s); they are small enough that
the default start, (0.2, -0.2, 0) m, is inside the default funnels (|e_x|, |e_y| < 0.7 m at t = 0)."""

_kind = REFERENCES.dispatch


@jit
def reference(code, t, p, out):
    """The reference with code ``code`` at time t (NaN for an unknown code), scaled: with
    A = exp(p[RP_LOG_AMPLITUDE]) and k = exp(p[RP_LOG_SPEED]) and r the kind's reference,

        r_A,k(t) = r(0) + A (r(k t) - r(0)),   r_A,k'(t) = A k r'(k t),   r_A,k''(t) = A k^2 r''(k t)

    on every row (x, y, z, psi): the same start, an excursion A times as large, run k times as fast
    (accelerations A k^2 times as large). Both slots at 0 give the kind's reference bit for bit."""
    la, lk = p[RP_LOG_AMPLITUDE], p[RP_LOG_SPEED]
    scaled = la != 0.0 or lk != 0.0
    a, k = math.exp(la), math.exp(lk)  # k t is t without scaling
    start = (0.0, 0.0, 0.0, 0.0)
    if scaled:
        _kind(code, 0.0, p, out)
        start = (out[0, 0], out[1, 0], out[2, 0], out[3, 0])
    _kind(code, k * t, p, out)
    for i, r0 in enumerate(start):  # every row on every path: out is used after the branches
        out[i, 0] = r0 + a * (out[i, 0] - r0) if scaled else out[i, 0]
        out[i, 1] *= a * k if scaled else 1.0
        out[i, 2] *= a * k * k if scaled else 1.0


REFERENCE_NAMES = REFERENCES.names
"""Names of the references, indexed by their code."""
DEFAULTS = tuple(r.defaults for r in REFERENCES.pieces)
"""Parameters of each reference in slot order, with the value a parameter left out takes."""
PARAMETERS = tuple(r.names for r in REFERENCES.pieces)
"""Parameter names of each reference, in slot order."""
