"""``metrics.succeeded``, the one definition of success: an ok status and no channel's late funnel figure
(|e| / prescribed bound once the funnel has closed) at 1 or above; a channel without the figure (None)
does not count against it."""

import pytest

from quadtrack.core.layout import STATUS_NAMES
from quadtrack.simulation.metrics import succeeded


def test_an_ok_run_inside_its_funnels_succeeds():
    assert succeeded(0, [0.0, 0.5, 0.999, None, None, 0.2])
    assert succeeded(0, [None] * 6)
    assert succeeded(0, [])


@pytest.mark.parametrize("late", [1.0, 1.0001, 7.0])
def test_an_ok_run_with_a_channel_at_or_past_its_funnel_fails(late):
    assert not succeeded(0, [0.1, None, late, 0.2, 0.3, 0.4])


@pytest.mark.parametrize("status", range(1, len(STATUS_NAMES)))
def test_a_run_that_stopped_fails_even_inside_its_funnels(status):
    assert not succeeded(status, [0.1] * 6)
