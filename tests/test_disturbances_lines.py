"""The step disturbance (``disturbances.step``) on either side of its switching times, for a short pulse
(t_off within the first second) and for t_off = 0, which means on to the end of the run."""

import pytest

from quadtrack.scenario.disturbances import step


@pytest.mark.parametrize(("t_on", "t_off"), [(0.1, 0.4), (0.0, 0.9), (2.0, 3.5)])
def test_a_step_is_on_from_t_on_until_just_before_t_off(t_on, t_off):
    row = (1.7, t_on, t_off)
    assert step(t_on - 1e-9, row) == 0.0
    assert step(t_on, row) == 1.7
    assert step(0.5 * (t_on + t_off), row) == 1.7
    assert step(t_off - 1e-9, row) == 1.7
    assert step(t_off, row) == 0.0
    assert step(t_off + 5.0, row) == 0.0


def test_a_step_without_t_off_stays_on():
    row = (-0.6, 0.3, 0.0)
    assert step(0.29, row) == 0.0
    assert [step(t, row) for t in (0.3, 1.0, 100.0)] == [-0.6] * 3
