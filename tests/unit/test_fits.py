"""``sim.fits``: the readings of the thesis' figures the tests and the report share."""

from __future__ import annotations

import numpy as np
import pytest

from sim.fits import at_or_above, line_r_squared, log_log_slope


def test_a_line_fits_a_line_exactly_and_a_parabola_does_not() -> None:
    x = np.linspace(0.0, 1.0, 11)
    assert line_r_squared(x, 3.0 * x - 2.0) == pytest.approx(1.0)
    assert line_r_squared(x, (x - 0.5) ** 2) == pytest.approx(0.0, abs=1e-12)  # symmetric


def test_at_or_above_keeps_the_grid_value_a_rounding_error_below() -> None:
    grid = np.array([0.1, 0.2 - 1e-12, 0.3])
    assert at_or_above(grid, 0.2).tolist() == [False, True, True]


def test_log_log_slope_is_the_power_law_exponent() -> None:
    x = np.linspace(1.0, 3.0, 9)
    assert log_log_slope(x, 5.0 * x**2) == pytest.approx(2.0)
    assert log_log_slope(x, 1.0 / x) == pytest.approx(-1.0)
