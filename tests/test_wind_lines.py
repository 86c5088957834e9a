"""The turbulence switch of ``model/wind.py``: a row has turbulence exactly when one of its three
intensities is positive, whichever axis it is on; without it ``hold`` leaves the filter states as they
were (nothing is stepped)."""

import numpy as np
import pytest

from quadtrack.core.layout import N_TRUTH, P_GUST_LENGTH, P_GUST_SIGMA, P_WIND
from quadtrack.model import wind
from quadtrack.model.plants import N_PLANT_STATE
from quadtrack.model.rigid_body_slots import PS_GUST, PS_WIND


def _row(sigma):
    p = np.zeros(N_TRUTH)
    p[P_GUST_SIGMA : P_GUST_SIGMA + 3] = sigma
    p[P_GUST_LENGTH : P_GUST_LENGTH + 3] = 50.0
    p[P_WIND : P_WIND + 3] = (1.0, -2.0, 0.5)
    return p


def test_a_row_without_intensities_has_no_turbulence():
    assert not wind.gusts_on(_row((0.0, 0.0, 0.0)))


@pytest.mark.parametrize("axis", range(3))
def test_one_positive_intensity_on_any_axis_is_turbulence(axis):
    sigma = np.zeros(3)
    sigma[axis] = 1e-3
    assert wind.gusts_on(_row(sigma))


def test_without_turbulence_the_wind_is_the_mean_and_the_filters_stay_untouched():
    """The filter states are marked with NaN: a filter stepped on a calm row would overwrite them."""
    ps = np.zeros(N_PLANT_STATE)
    ps[PS_GUST : PS_GUST + 6] = np.nan
    wind.hold(ps, _row((0.0, 0.0, 0.0)), 7, 3, 0.01)
    np.testing.assert_array_equal(ps[PS_WIND : PS_WIND + 3], (1.0, -2.0, 0.5))
    assert np.isnan(ps[PS_GUST : PS_GUST + 6]).all()
