"""Counter-based standard normals: draw i of step k of a run is a pure function of (run seed, k, i).

Philox4x32-10 (Salmon et al., "Parallel random numbers: as easy as 1, 2, 3", SC 2011) of the counter
(k, i // 2, stream) under the key (seed low word, seed high word), turned into two normals by Box-Muller.
No generator state is carried, so a run draws the same numbers alone or in a batch, on any thread, in any
chunk; the stream word keeps the measurement noise (0) and the wind (1) apart. The 32-bit products fit
in 64 bits, so the same code runs compiled and as plain Python without overflow.
"""

import math

import numpy as np

from .jit import jit

_M0, _M1 = np.uint64(0xD2511F53), np.uint64(0xCD9E8D57)  # Philox multipliers
_W0, _W1 = np.uint64(0x9E3779B9), np.uint64(0xBB67AE85)  # Weyl key increments
_MASK = np.uint64(0xFFFFFFFF)
_32, _5, _6 = np.uint64(32), np.uint64(5), np.uint64(6)
_2_26 = 67108864.0
_2_M53 = 1.0 / 9007199254740992.0


@jit
def philox(c0, c1, c2, c3, k0, k1):
    """Philox4x32-10 of the counter (c0..c3) under the key (k0, k1); every word is a uint64 < 2^32."""
    for _ in range(10):
        p0, p1 = _M0 * c0, _M1 * c2
        c0, c1, c2, c3 = ((p1 >> _32) ^ c1 ^ k0), p1 & _MASK, ((p0 >> _32) ^ c3 ^ k1), p0 & _MASK
        k0, k1 = (k0 + _W0) & _MASK, (k1 + _W1) & _MASK
    return c0, c1, c2, c3


@jit
def normal_pair(seed, k, pair, stream=0):
    """Two independent standard normals, draws 2 pair and 2 pair + 1 of step k of the run ``seed`` on
    ``stream``."""
    s = np.uint64(seed)
    r0, r1, r2, r3 = philox(
        np.uint64(k) & _MASK, np.uint64(k) >> _32, np.uint64(pair), np.uint64(stream), s & _MASK, s >> _32
    )
    # 53-bit uniforms in (0, 1), so the logarithm is finite
    u1 = ((r0 >> _5) * _2_26 + (r1 >> _6) + 0.5) * _2_M53
    u2 = ((r2 >> _5) * _2_26 + (r3 >> _6) + 0.5) * _2_M53
    radius = math.sqrt(-2.0 * math.log(u1))
    return radius * math.cos(2.0 * math.pi * u2), radius * math.sin(2.0 * math.pi * u2)
