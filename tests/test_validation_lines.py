"""``validation.first_nonfinite`` as documented: the flat index of the first NaN or infinity, or -1
when every value is finite (its callers test ``>= 0``, so the -1 itself is only seen here)."""

import numpy as np
import pytest

from quadtrack.core.validation import first_nonfinite


def test_an_all_finite_array_gives_minus_one():
    assert first_nonfinite(np.array([0.0, -1e308, 1e308, 5e-324])) == -1
    assert first_nonfinite(np.zeros((3, 4))) == -1
    assert first_nonfinite(np.zeros(0)) == -1


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_the_first_non_finite_value_is_found_by_its_flat_index(bad):
    a = np.zeros((3, 4))
    a[2, 1], a[1, 3] = np.nan, bad  # flat 9 and 7: the first in flat order is 7
    assert first_nonfinite(a) == 7
    a[0, 0] = bad
    assert first_nonfinite(a) == 0
