"""The cascade's verdict when a control law gives up (``cascade._failure``), on errors placed by hand
inside, on and beyond each channel's asymmetric funnel: a non-finite error first, then a funnel-transformed
channel at or past its bound, else a gain about to overflow."""

import math

import numpy as np
import pytest

from quadtrack.control.cascade import _failure
from quadtrack.control.cascade_slots import G_DMINUS, G_DPLUS, N_GAIN
from quadtrack.control.funnel import TR_FUNNEL, TR_RAW
from quadtrack.core.layout import ST_FUNNEL_EXIT, ST_GAIN_OVERFLOW, ST_NONFINITE

RHO = 0.5
DPLUS, DMINUS = 0.6, 0.9  # unequal, so a side swapped in the bound shows


def _gains():
    gains = np.zeros((6, N_GAIN))
    gains[:, G_DPLUS], gains[:, G_DMINUS] = DPLUS, DMINUS
    return gains


def _verdict(channel, e, outer=TR_FUNNEL, inner=TR_FUNNEL):
    errors = np.zeros(6)
    errors[channel] = e
    bound = np.zeros((6, 3))
    bound[:, 0] = RHO
    return _failure(outer, inner, errors, bound, _gains())


@pytest.mark.parametrize("channel", range(6))
def test_an_error_inside_its_funnel_means_a_gain_overflow(channel):
    # just inside either side: e below delta- rho above zero, above -delta+ rho below
    assert _verdict(channel, 0.999 * DMINUS * RHO) == ST_GAIN_OVERFLOW
    assert _verdict(channel, -0.999 * DPLUS * RHO) == ST_GAIN_OVERFLOW


@pytest.mark.parametrize("channel", range(6))
def test_an_error_on_or_past_its_funnel_bound_is_a_funnel_exit(channel):
    for e in (DMINUS * RHO, 1.001 * DMINUS * RHO, -DPLUS * RHO, -1.001 * DPLUS * RHO):
        assert _verdict(channel, e) == ST_FUNNEL_EXIT, e


@pytest.mark.parametrize("channel", range(6))
def test_a_raw_loop_has_no_funnel_to_leave(channel):
    """Only the loop (outer: x, y, z; inner: the angles) whose transform is the funnel is judged by it."""
    outer, inner = (TR_RAW, TR_FUNNEL) if channel < 3 else (TR_FUNNEL, TR_RAW)
    assert _verdict(channel, 2.0 * RHO, outer, inner) == ST_GAIN_OVERFLOW
    assert _verdict(channel, 2.0 * RHO, inner, outer) == ST_FUNNEL_EXIT


@pytest.mark.parametrize("channel", range(6))
def test_a_non_finite_error_is_reported_before_any_funnel_exit(channel):
    for bad in (math.nan, math.inf, -math.inf):
        errors = np.full(6, 2.0 * RHO)  # every other channel out of its funnel
        errors[channel] = bad
        bound = np.full((6, 3), RHO)
        assert _failure(TR_FUNNEL, TR_FUNNEL, errors, bound, _gains()) == ST_NONFINITE
