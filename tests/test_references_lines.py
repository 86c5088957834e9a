"""Each of the reference's two scales alone (``references.reference``): an amplitude A with the speed
at 1, and a speed k with the amplitude at 1, give r(0) + A (r(k t) - r(0)), A k r'(k t) and
A k^2 r''(k t) against the kind's own reference; a scale of 1 on one slot must not switch the other off."""

import math

import numpy as np
import pytest

from quadtrack.core.layout import N_REF, RP_LOG_AMPLITUDE, RP_LOG_SPEED
from quadtrack.simulation import entry, registry

REFERENCES = registry.table("reference").pieces
SCALES = [(0.5, 1.0), (1.8, 1.0), (1.0, 0.6), (1.0, 1.5)]  # (A, k): one of them at 1


def _own(piece, t, p):
    out = np.full((4, 3), np.nan)
    piece.function(t, p, out)
    return out


@pytest.mark.parametrize(("a", "k"), SCALES)
@pytest.mark.parametrize("piece", REFERENCES, ids=lambda p: p.name)
def test_one_scale_alone_scales_the_reference(piece, a, k):
    p = np.zeros(N_REF)
    p[: len(piece.parameters)] = [0.7 + 0.3 * i for i in range(len(piece.parameters))]  # all non-zero
    p[RP_LOG_AMPLITUDE], p[RP_LOG_SPEED] = math.log(a), math.log(k)
    start = _own(piece, 0.0, p)[:, 0]
    for t in (0.4, 3.1):
        got = np.full((4, 3), np.nan)
        entry.reference_at(piece.code, t, p, got)
        own = _own(piece, k * t, p)
        np.testing.assert_allclose(got[:, 0], start + a * (own[:, 0] - start), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(got[:, 1], a * k * own[:, 1], rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(got[:, 2], a * k * k * own[:, 2], rtol=1e-13, atol=1e-13)
