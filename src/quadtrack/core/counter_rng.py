"""Counter-based standard normals: draw i of step k of a run is a pure function of (run seed, k, i).

Philox4x32-10 (Salmon et al., "Parallel random numbers: as easy as 1, 2, 3", SC 2011) of the counter
(k, i // 4, stream) under the key (seed low word, seed high word) gives four 32-bit words, turned into four
normals by Box-Muller on two pairs of 32-bit uniforms, as cuRAND's ``curand_normal4`` does with the same
generator. No generator state is carried, so a run draws the same numbers alone or in a batch, on any
thread, in any chunk; the stream word keeps the measurement noise (0) and the wind (1) apart. The 32-bit
products fit in 64 bits, so the same code runs compiled and as plain Python without overflow.

A uniform (w + 1/2) 2^-32 of a word w lies in (0, 1), so the logarithm is finite and a pair's radius is at
most sqrt(66 ln 2) = 6.76 (a true normal pair's exceeds it with probability 2^-33 = 1.2e-10). The angle
2 pi u of Box-Muller is split into one of 256 table angles (the word's top 8 bits) and a remainder below
2 pi / 256, added by ``angle_sum.add_angle``: its cosine and sine equal math.cos and math.sin of 2 pi u to
round-off, for a fraction of their cost.
"""

import math

import numpy as np

from .angle_sum import add_angle
from .jit import jit

_M0, _M1 = np.uint64(0xD2511F53), np.uint64(0xCD9E8D57)  # Philox multipliers
_W0, _W1 = np.uint64(0x9E3779B9), np.uint64(0xBB67AE85)  # Weyl key increments
_MASK = np.uint64(0xFFFFFFFF)
_32, _24 = np.uint64(32), np.uint64(24)
_LOW24 = np.uint64(0xFFFFFF)
_2_M32, _2_M24 = 1.0 / 4294967296.0, 1.0 / 16777216.0
_STEP = 2.0 * math.pi / 256.0
_COS = np.cos(_STEP * np.arange(256))
_SIN = np.sin(_STEP * np.arange(256))


@jit
def philox(c0, c1, c2, c3, k0, k1):
    """Philox4x32-10 of the counter (c0..c3) under the key (k0, k1); every word is a uint64 < 2^32."""
    for _ in range(10):
        p0, p1 = _M0 * c0, _M1 * c2
        c0, c1, c2, c3 = ((p1 >> _32) ^ c1 ^ k0), p1 & _MASK, ((p0 >> _32) ^ c3 ^ k1), p0 & _MASK
        k0, k1 = (k0 + _W0) & _MASK, (k1 + _W1) & _MASK
    return c0, c1, c2, c3


@jit
def polar(radius_word, angle_word):
    """Box-Muller: two independent standard normals from two uniform 32-bit words."""
    radius = math.sqrt(-2.0 * math.log((float(radius_word) + 0.5) * _2_M32))
    i = int(angle_word >> _24)
    c, s = add_angle(_COS[i], _SIN[i], _STEP * ((float(angle_word & _LOW24) + 0.5) * _2_M24))
    return radius * c, radius * s


@jit
def normal_quad(seed, k, quad, stream=0):
    """Four independent standard normals, draws 4 quad to 4 quad + 3 of step k of the run ``seed`` on
    ``stream``."""
    s = np.uint64(seed)
    r0, r1, r2, r3 = philox(
        np.uint64(k) & _MASK, np.uint64(k) >> _32, np.uint64(quad), np.uint64(stream), s & _MASK, s >> _32
    )
    n0, n1 = polar(r0, r1)
    n2, n3 = polar(r2, r3)
    return n0, n1, n2, n3
