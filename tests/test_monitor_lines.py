"""The monitor's count of widened steps (``simulation/monitor.sample``): a step counts when some law's
bound exceeds its funnel rho(t) by more than ``WIDENED_SHARE`` of that channel's rho_inf, on any
channel, and once per step however many channels are widened."""

import numpy as np
import pytest

from quadtrack.core.layout import (
    DG_BOUND,
    DG_RHO,
    FN_DMINUS,
    FN_DPLUS,
    FN_RHO0,
    FN_RHOINF,
    M_WIDENED_STEPS,
    N_DIAG,
    N_FUNNEL,
    N_MEAS,
    N_METRIC,
)
from quadtrack.simulation.monitor import WIDENED_SHARE, init_metrics, sample

RHOINF = np.array([0.2, 0.3, 0.5, 0.05, 0.07, 0.4])  # unequal: a channel's own rho_inf must be used


def _widened_steps(widths):
    """The widened-step count after one sample whose law bounds exceed rho(t) = 1 by ``widths``."""
    m, diag = np.zeros(N_METRIC), np.zeros(N_DIAG)
    init_metrics(m)
    funnel = np.zeros((6, N_FUNNEL))
    funnel[:, FN_RHO0], funnel[:, FN_RHOINF], funnel[:, FN_DPLUS], funnel[:, FN_DMINUS] = 1.0, RHOINF, 1.0, 1.0
    diag[DG_RHO : DG_RHO + 6] = 1.0
    diag[DG_BOUND : DG_BOUND + 6] = 1.0 + np.asarray(widths)
    sample(m, 0, 0.0, np.zeros(N_MEAS), np.zeros((4, 3)), diag, funnel, np.zeros(6, dtype=np.bool_))
    return m[M_WIDENED_STEPS]


@pytest.mark.parametrize("channel", range(6))
def test_a_bound_widened_beyond_its_share_of_rho_inf_counts(channel):
    widths = np.zeros(6)
    widths[channel] = 1.5 * WIDENED_SHARE * RHOINF[channel]
    assert _widened_steps(widths) == 1.0


@pytest.mark.parametrize("channel", range(6))
def test_a_bound_widened_within_its_share_of_rho_inf_does_not_count(channel):
    widths = np.zeros(6)
    widths[channel] = 0.5 * WIDENED_SHARE * RHOINF[channel]
    assert _widened_steps(widths) == 0.0


def test_a_step_counts_once_however_many_channels_are_widened():
    assert _widened_steps(2.0 * WIDENED_SHARE * RHOINF) == 1.0


def test_a_law_without_the_bound_slot_is_not_widened():
    """NaN in DG_BOUND (a law that reports no bound) compares False."""
    assert _widened_steps(np.full(6, np.nan)) == 0.0
