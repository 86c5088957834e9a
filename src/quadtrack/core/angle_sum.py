"""Sine and cosine of a sum of angles by the addition theorem, for the core's hot loops: from (cos a,
sin a) and a small delta, (cos, sin) of a + delta costs a few multiplications instead of two calls.
"""

import math

from .jit import jit

SMALL_ANGLE = 0.03
"""rad: below it the series of sin and cos below are exact to double round-off (next terms < 1e-19)."""


@jit
def add_angle(c, s, delta):
    """(cos, sin) of angle + delta from (c, s) of the angle, by the addition theorem; cos delta and
    sin delta by their Taylor series when delta is small."""
    if abs(delta) < SMALL_ANGLE:
        d2 = delta * delta
        sd = delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)))
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)))
    else:
        cd, sd = math.cos(delta), math.sin(delta)
    return c * cd - s * sd, s * cd + c * sd
