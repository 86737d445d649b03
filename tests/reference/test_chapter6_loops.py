"""The cable-length loops of chapter 6 and Appendix 6.1, computed with python-control.

Tolerance ±10%, as the issue sets for figs 6.3, 6.5 and 6.6 (values read off Bode plots and a
root locus, or printed to two figures). The thesis' numbers live in ``sim.loop_analysis``.
"""

from __future__ import annotations

import math

import pytest

from sim.flexible import cable_position_gain, cable_rate_gain
from sim.loop_analysis import (
    APPENDIX_6_1_GAIN_TOLERANCE,
    APPENDIX_6_1_POSITION_GAIN_N_M,
    APPENDIX_6_1_RATE_GAIN_N_S_M,
    LOOP_TOLERANCE,
    PD_CLOSED_LOOP_POLES_RAD_S,
    PD_CROSSOVER_RAD_S,
    PD_PHASE_MARGIN_DEG,
    PREFILTER_HZ,
    PROPORTIONAL_DAMPING,
    PROPORTIONAL_POLE_RAD_S,
    analyze_loops,
)
from sim.params import RobotParams

pytestmark = pytest.mark.reference


def test_appendix_6_1_gains(params: RobotParams) -> None:
    """Appendix 6.1: Kps = Kol·Klv = 3328 lbf/in; the PD loop's rate gain Kol·Kfv =
    K03·Kv·Ksa·Kf = 80 lbf/(in/s) (the appendix's Kvs = 177 uses K02 for K03; see
    ``sim.flexible.cable_rate_gain``). Both to 1%: the appendix rounds to three figures."""
    assert cable_position_gain(params) == pytest.approx(
        APPENDIX_6_1_POSITION_GAIN_N_M, rel=APPENDIX_6_1_GAIN_TOLERANCE
    )
    assert cable_rate_gain(params) == pytest.approx(
        APPENDIX_6_1_RATE_GAIN_N_S_M, rel=APPENDIX_6_1_GAIN_TOLERANCE
    )


def test_proportional_loop_poles_near_188_rad_s(params: RobotParams) -> None:
    """Fig 6.3 / ch 6: at open-loop gain 1000 "wild underdamped poles at a 188 rad/sec"."""
    result = analyze_loops(params)
    assert result.proportional_natural_frequency_rad_s == pytest.approx(
        PROPORTIONAL_POLE_RAD_S, rel=LOOP_TOLERANCE
    )
    for pole in result.proportional_poles:
        assert abs(pole) == pytest.approx(PROPORTIONAL_POLE_RAD_S, rel=LOOP_TOLERANCE)
        assert pole.real < 0.0  # stable, if barely


@pytest.mark.xfail(
    strict=True,
    reason="ch 6 prints a damping ratio of .04; Appendix 6.1's Meq = .094 lbf s²/in and "
    "Beq = .13 lbf s/in give Beq/(2·√(Kps·Meq)) = 0.0037 — ten times less; reported in the note",
)
def test_proportional_loop_damping_ratio_0_04(params: RobotParams) -> None:
    """Fig 6.3: "with a damping ratio of .04"."""
    assert analyze_loops(params).proportional_damping == pytest.approx(
        PROPORTIONAL_DAMPING, rel=LOOP_TOLERANCE
    )


def test_pd_loop_crossover_and_phase_margin(params: RobotParams) -> None:
    """Fig 6.5: "crossover frequency and bandwidth of about 44 rad/s (7 hz). The system is
    overdamped with 90 degrees phase margin." Lands at 41.5 rad/s and 87.2°."""
    result = analyze_loops(params)
    assert result.pd_crossover_rad_s == pytest.approx(PD_CROSSOVER_RAD_S, rel=LOOP_TOLERANCE)
    assert result.pd_phase_margin_deg == pytest.approx(PD_PHASE_MARGIN_DEG, rel=LOOP_TOLERANCE)


def test_pd_loop_closed_loop_real_poles(params: RobotParams) -> None:
    """Fig 6.6: "the closed loop bandwidth appears as two real poles at 44 r/s and 790 r/s".
    Lands at 43.8 and 808.8 rad/s."""
    slow, fast = analyze_loops(params).pd_closed_loop_poles
    assert slow.imag == 0.0
    assert fast.imag == 0.0
    assert -slow.real == pytest.approx(PD_CLOSED_LOOP_POLES_RAD_S[0], rel=LOOP_TOLERANCE)
    assert -fast.real == pytest.approx(PD_CLOSED_LOOP_POLES_RAD_S[1], rel=LOOP_TOLERANCE)


def test_prefilter_corner_is_one_hertz(params: RobotParams) -> None:
    """Ch 6: "a single pole filter at 6.2 r/s (1hz)"."""
    assert params.control.prefilter_rad_s == pytest.approx(2.0 * math.pi * PREFILTER_HZ, rel=0.02)
