"""Time-domain behaviour of the nonlinear simulated robot against chapters 7 and 10.

Values are read off the thesis' step-response plots (figs 7.2–7.7, 10.2, 10.3): ±25% unless a
test says otherwise. Each case runs the full plant (drives, limits, friction, flexible spine).
The thesis' numbers live in ``sim.step_response``, shared with ``spar report``.
"""

from __future__ import annotations

import functools
from typing import Literal

import numpy as np
import pytest

from sim.robot import RobotSettings, SpineMode
from sim.step_response import (
    ACTIVE_FORCE_DEVIATION_MAX,
    ACTIVE_LIKE_PASSIVE_MAX,
    ENDPOINT_OVERSHOOT_BAND,
    FORCE_OVERSHOOT,
    FORCE_OVERSHOOT_TOLERANCE,
    FORCE_RISE_TIME_S,
    LOADED_RISE_TIME_60_S,
    NO_OVERSHOOT,
    READ_OFF_PLOT,
    RISE_TIME_60_S,
    SHORTER_SPINE_SHARE_MAX,
    STEP_LOADED_KG,
    StepResponse,
    spine_force_step,
    step_response,
    xe_step_angle_rad,
)
from sim.units import inch
from tests.conftest import PARAMS

pytestmark = pytest.mark.reference

LOADED = STEP_LOADED_KG


@functools.cache
def _step(
    length_in: float,
    load_kg: float = 0.0,
    axis: Literal["x", "z"] = "x",
    spine: SpineMode = "passive",
) -> StepResponse:
    settings = RobotSettings(load_kg=load_kg, spine_mode=spine)
    return step_response(PARAMS, axis=axis, spine_length_m=inch(length_in), settings=settings)


@pytest.mark.parametrize("length_in", [50.0, 70.0])
def test_unloaded_cable_step_no_overshoot_and_60_percent_rise_013_s(length_in: float) -> None:
    """Ch 7: "The unloaded cable controls have no overshoot and 60% rise times in the .13 sec
    range corresponding to the 1 hz bandwidth of the prefiltered input signals." Lands at
    0.152 s at 70 in and 0.158 s at 50 in (the 6.2 rad/s prefilter alone gives 0.148 s);
    overshoot 0.0% (asserted below 1%: "no overshoot" on a plot)."""
    response = _step(length_in)
    assert response.cable_overshoot < NO_OVERSHOOT
    assert response.rise_time_60_s == pytest.approx(RISE_TIME_60_S, rel=READ_OFF_PLOT)


def test_loaded_70_in_endpoint_overshoot_in_the_20_to_35_percent_band() -> None:
    """Ch 7: "The endpoint especially in the 70 inch spine lengths oscillates well beyond where
    the cable length would constrain it ... These overshoots are in the 20% to 35% range at 70
    inch spine lengths". With the 2 lbm load: 32.7% (endpoint magnitude, ch 10 definition)."""
    response = _step(70.0, LOADED)
    low, high = ENDPOINT_OVERSHOOT_BAND
    assert low <= response.endpoint_magnitude <= high
    assert response.cable_overshoot < NO_OVERSHOOT  # the cable loop itself does not overshoot


@pytest.mark.xfail(
    strict=True,
    reason="unloaded, the calibrated model puts the 70 in endpoint near a node of mode 1, so "
    "its first overshoot is 6% (base 20%), under ch 7's 20-35%; reported in the note",
)
def test_unloaded_70_in_endpoint_overshoot_in_the_band() -> None:
    """Ch 7's 20–35% band, unloaded."""
    low, high = ENDPOINT_OVERSHOOT_BAND
    assert low <= _step(70.0).endpoint_magnitude <= high


def test_shorter_spines_overshoot_much_less() -> None:
    """Ch 7: overshoots "much smaller for the shorter spine lengths" (50 in: 10% against 33%
    loaded)."""
    longer = _step(70.0, LOADED).endpoint_magnitude
    assert _step(50.0, LOADED).endpoint_magnitude < SHORTER_SPINE_SHARE_MAX * longer


@pytest.mark.parametrize(("length_in", "load_kg"), [(50.0, 0.0), (70.0, 0.0), (70.0, LOADED)])
def test_parallel_endpoint_oscillates_less_than_the_base(length_in: float, load_kg: float) -> None:
    """Ch 10: "θe is always less than θ1 for the parallel case" — the cables hold the endpoint."""
    response = _step(length_in, load_kg)
    assert response.endpoint_magnitude < response.base_magnitude


@pytest.mark.xfail(
    strict=True,
    reason="with the amplifier's ratings (10 A peak, 3 A continuous) the loaded step peaks at "
    "1.9 A and is never current limited; it rises in 0.154 s, not ch 7's 0.2 s; see the note",
)
def test_loaded_70_in_step_is_slower_and_current_limited() -> None:
    """Ch 7: "The 70 inch loaded spine shows a slower .2 sec. rise time and a slight overshoot
    ... attributed to current limiting in the servo amplifier.\""""
    response = _step(70.0, LOADED)
    assert response.current_limited
    assert response.rise_time_60_s == pytest.approx(LOADED_RISE_TIME_60_S, rel=READ_OFF_PLOT)


def test_active_spine_15_lbf_force_step() -> None:
    """Fig 7.6: "This loop has a 0 to 100 % rise time in the .02 sec range with a 5% overshoot".
    Lands at 0.022 s and 4.8% (overshoot asserted within 5 ± 2.5 points, half a plot grid)."""
    step = spine_force_step(PARAMS, spine_length_m=inch(70.0))
    assert step.rise_time_s == pytest.approx(FORCE_RISE_TIME_S, rel=READ_OFF_PLOT)
    assert step.overshoot == pytest.approx(FORCE_OVERSHOOT, abs=FORCE_OVERSHOOT_TOLERANCE)
    assert step.final_progress == pytest.approx(1.0, abs=0.005)  # settles on its reference


def test_active_spine_holds_25_lbf_within_16_percent_during_a_ze_step() -> None:
    """Figs 7.4/7.5: "The active spine force maintains the 25 lbf spine force smoothly during
    steady state and within ±4 lbf or 16% during the transient." Lands at 13.6%; the cable
    loop does not overshoot; the passive accumulator moves only its 4% over the stroke."""
    active = _step(70.0, axis="z", spine="active")
    assert active.spine_force_deviation <= ACTIVE_FORCE_DEVIATION_MAX
    assert active.cable_overshoot < NO_OVERSHOOT
    passive = _step(70.0, axis="z")
    assert passive.spine_force_deviation <= 0.04 * inch(1.0) / PARAMS.spine.stroke_m + 1e-3


def test_active_spine_with_constant_reference_responds_like_the_passive() -> None:
    """Ch 7 / conclusion 5: with a constant force reference "the cable position loop and
    endpoint behavior are identical to the passive spine transients". The endpoint angles of
    the two Xe steps differ by under 5% of the step."""
    passive, active = _step(70.0), _step(70.0, spine="active")
    step = xe_step_angle_rad(inch(70.0), PARAMS.geometry.base_radius_m)
    difference = np.max(np.abs(passive.theta1e_rad - active.theta1e_rad))
    assert difference < ACTIVE_LIKE_PASSIVE_MAX * step
    assert active.spine_force_deviation < ACTIVE_LIKE_PASSIVE_MAX  # fig 7.7: short and small
