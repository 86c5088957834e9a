"""Search ranges of the gains, and the ranges shared by the gains that play the same role.

A named controller's record (controllers.py) gives the range of every gain the tuner varies; gains of
the same role get the same range in every controller, so the search is equally wide for all of them.
Outer loop in m and m/s, inner loop in rad and rad/s.
"""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Range:
    """Search range [lo, hi] of one gain; ``log`` maps the unit interval to it log-uniformly."""

    lo: float
    hi: float
    log: bool = True

    def value(self, u: float) -> float:
        """The gain at unit coordinate u in [0, 1]."""
        if self.log:
            return math.exp(math.log(self.lo) + u * (math.log(self.hi) - math.log(self.lo)))
        return self.lo + u * (self.hi - self.lo)

    def unit(self, v: float) -> float:
        """The unit coordinate of gain v, clipped to [0, 1] (the inverse of ``value`` inside the range)."""
        if self.log:
            u = (math.log(v) - math.log(self.lo)) / (math.log(self.hi) - math.log(self.lo))
        else:
            u = (v - self.lo) / (self.hi - self.lo)
        return min(max(u, 0.0), 1.0)

    def __contains__(self, v: float) -> bool:
        return self.lo <= v <= self.hi


SLOPE = {"outer": Range(0.3, 20.0), "inner": Range(2.0, 200.0)}
"""Surface slope c (1/s) of s = e' + c e (c3 of the terminal surface), per loop."""
OBSERVER = {"outer": Range(0.1, 300.0), "inner": Range(0.1, 300.0)}
"""Observer gain L (1/s), per loop."""
STA1 = {"outer": Range(0.1, 50.0), "inner": Range(0.5, 500.0)}
"""Super-twisting k1 (kp1 with k = 1), per loop."""
STA2 = {"outer": Range(0.1, 500.0), "inner": Range(1.0, 1.0e4)}
"""Super-twisting k2 (kp2 with k = 1), per loop."""
KAPPA_MAX = Range(1.0, 20.0)
"""Cap kappa_max of a bounded exponential gain (1: constant gain), both loops."""
INDI_CUTOFF = Range(5.0, 300.0)
"""Cutoff (rad/s) of the INDI inner loop's low-pass on the body rates and torques (design.Indi)."""
REACHING = {"outer": Range(0.01, 50.0), "inner": Range(0.05, 500.0)}
"""The gains of the EERL and IFPRRL reaching laws, per loop."""
LOOPS = ("outer", "inner")
"""The two loops of every controller, in the order the tuner lays out their gains."""


def space(outer: dict, inner: dict) -> dict:
    """A controller's search space, loop -> gain -> Range: the slope ``c`` and observer gain ``L`` every
    controller has, then its own gains (``outer``, ``inner``: gain -> Range)."""
    own = {"outer": outer, "inner": inner}
    return {lp: {"c": SLOPE[lp], "L": OBSERVER[lp], **own[lp]} for lp in LOOPS}
