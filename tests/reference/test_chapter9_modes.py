"""Modes of the closed-loop flexible robot (eq 9.13) against Tables 9.2 and 9.1 and fig 9.4.

Table 9.2 is the thesis' own calibrated analytic model; the issue sets ±15%. Table 9.1 is the
measurement, ±25% (``sim.calibration.TABLE_9_1_TOLERANCE``). The structure's two
unstated stiffnesses were fitted to it (``sim.calibration``), so these tests guard the fit and
the physics that carries it from one spine length to the next.
"""

from __future__ import annotations

import pytest

from sim.calibration import (
    MODE1_AXIAL_SHARE_MAX,
    MODE1_ENDPOINT_SHARE,
    NODE_SHARE_MAX,
    TABLE_9_1_HZ,
    TABLE_9_1_TOLERANCE,
    TABLE_9_2_HZ,
    TABLE_9_2_TOLERANCE,
    fit_structure,
)
from sim.modes import parallel_modes
from sim.params import RobotParams
from sim.units import inch

pytestmark = pytest.mark.reference


@pytest.mark.parametrize(("length_in", "table_hz"), sorted(TABLE_9_2_HZ.items()))
def test_modes_match_table_9_2(
    params: RobotParams, length_in: float, table_hz: tuple[float, float]
) -> None:
    """Table 9.2, unloaded. Lands at 60 in: 3.23/11.45 Hz; 70 in: 2.59/9.11; 80 in: 2.13/7.53."""
    modes = parallel_modes(params, inch(length_in))
    assert modes[0].frequency_hz == pytest.approx(table_hz[0], rel=TABLE_9_2_TOLERANCE)
    assert modes[1].frequency_hz == pytest.approx(table_hz[1], rel=TABLE_9_2_TOLERANCE)


def test_mode_frequencies_fall_with_spine_length(params: RobotParams) -> None:
    """Table 9.2 (and 9.1): both modes fall as the spine lengthens; Ka and Kr vary with R by
    the physics alone, no per-length refit."""
    by_length = [parallel_modes(params, inch(r)) for r in (60.0, 70.0, 80.0)]
    for k in (0, 1):
        freqs = [modes[k].frequency_hz for modes in by_length]
        assert freqs[0] > freqs[1] > freqs[2]


def test_mode_1_shape_endpoint_near_a_node_spine_bows_outward(params: RobotParams) -> None:
    """Fig 9.4 and conclusion 9: in mode 1 the endpoint is near a node ("nodes at the endpoint
    and the pivot", ch 9) and "the midpoint of the spine bends outward in relation to the
    endpoint": the base body swings further than the endpoint line, in the same direction.
    At 70 in, where the thesis matched the measured shapes, |θ1e| ≤ |θ1|/3 (the bound the
    calibration enforces by a penalty, met to 1%); at 60 and 80 in the physics carries it to
    0.37 and 0.31, under the half that still reads as "near a node"."""
    for length in (60.0, 70.0, 80.0):
        shape = parallel_modes(params, inch(length))[0].shape
        share = shape["theta1e"] / shape["theta1"]
        assert 0.0 < share < NODE_SHARE_MAX
        if length == 70.0:
            assert share <= MODE1_ENDPOINT_SHARE * 1.01
        # the cables hold the endpoint: the spine hardly changes length in this mode
        assert abs(shape["R"]) < MODE1_AXIAL_SHARE_MAX


@pytest.mark.parametrize("length_in", [70.0, 80.0])
def test_modes_correlate_with_table_9_1(params: RobotParams, length_in: float) -> None:
    """Ch 9: the analytic modes and "the measured modes of table 9.1 show a good correlation
    especially for the a spine length of 80 inches" (±25%, where the thesis' own Table 9.2
    lies). Lands at 70 in: −24%/−21%; 80 in: −18%/+6%."""
    modes = parallel_modes(params, inch(length_in))
    measured = TABLE_9_1_HZ[length_in]
    assert modes[0].frequency_hz == pytest.approx(measured[0], rel=TABLE_9_1_TOLERANCE)
    assert modes[1].frequency_hz == pytest.approx(measured[1], rel=TABLE_9_1_TOLERANCE)


@pytest.mark.xfail(
    strict=True,
    reason="at 60 in the model, fitted to Table 9.2, is 27% and 31% below the measured Table 9.1 "
    "modes, as Table 9.2 itself is (27%, 40%): the thesis' correlation holds at 70 and 80 in",
)
def test_modes_correlate_with_table_9_1_at_60_in(params: RobotParams) -> None:
    """Table 9.1 at 60 in: 4.4 and 16.6 Hz measured."""
    modes = parallel_modes(params, inch(60.0))
    measured = TABLE_9_1_HZ[60.0]
    assert modes[0].frequency_hz == pytest.approx(measured[0], rel=TABLE_9_1_TOLERANCE)
    assert modes[1].frequency_hz == pytest.approx(measured[1], rel=TABLE_9_1_TOLERANCE)


def test_mode_2_shape_endpoint_swings_against_the_base(params: RobotParams) -> None:
    """Fig 9.4: in mode 2 the endpoint moves most, the base the other way."""
    shape = parallel_modes(params, inch(70.0))[1].shape
    assert abs(shape["theta1e"]) == pytest.approx(1.0)
    assert shape["theta1"] * shape["theta1e"] < 0.0


def test_loaded_modes_are_lower(params: RobotParams) -> None:
    """Ch 9: the loaded frequencies are substantially lower than unloaded (the load is an
    endpoint mass)."""
    unloaded = parallel_modes(params, inch(70.0))
    loaded = parallel_modes(params, inch(70.0), load_kg=0.907)
    assert loaded[0].frequency_hz < unloaded[0].frequency_hz
    assert loaded[1].frequency_hz < 0.8 * unloaded[1].frequency_hz


def test_calibration_reproduces_the_preset(params: RobotParams) -> None:
    """Re-running the Table 9.2 fit from the preset lands on the preset's stiffnesses (to
    0.5%: the fit's own convergence), so the stored numbers are the fit's, not hand-tuned."""
    fit = fit_structure(params)
    s = params.structure
    assert fit.drive_stiffness_n_m == pytest.approx(s.drive_stiffness_n_m, rel=0.005)
    assert fit.cylinder_bending_stiffness_n_m2 == pytest.approx(
        s.cylinder_bending_stiffness_n_m2, rel=0.005
    )
