"""Time-domain behaviour of the nonlinear simulated robot against chapters 7 and 10.

Values are read off the thesis' step-response plots (figs 7.2–7.7, 10.2, 10.3): ±25% unless a
test says otherwise. Each case runs the full plant (drives, limits, friction, flexible spine).
"""

from __future__ import annotations

import functools
from typing import Literal

import numpy as np
import pytest

from sim.params import RobotParams
from sim.robot import RobotSettings, SimulatedRobot, SpineMode
from sim.step_response import StepResponse, step_response
from sim.units import inch, lbf, lbm
from tests.conftest import PARAMS

pytestmark = pytest.mark.reference

READ_OFF_PLOT = 0.25
LOADED = lbm(2.0)  # ch 7 "Step Response": "unloaded or with a 2 lbm load"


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
    assert response.cable_overshoot < 0.01
    assert response.rise_time_60_s == pytest.approx(0.13, rel=READ_OFF_PLOT)


def test_loaded_70_in_endpoint_overshoot_in_the_20_to_35_percent_band() -> None:
    """Ch 7: "The endpoint especially in the 70 inch spine lengths oscillates well beyond where
    the cable length would constrain it ... These overshoots are in the 20% to 35% range at 70
    inch spine lengths". With the 2 lbm load: 32.7% (endpoint magnitude, ch 10 definition)."""
    response = _step(70.0, LOADED)
    assert 0.20 <= response.endpoint_magnitude <= 0.35
    assert response.cable_overshoot < 0.01  # the cable loop itself still does not overshoot


@pytest.mark.xfail(
    strict=True,
    reason="unloaded, the calibrated model puts the 70 in endpoint near a node of mode 1, so "
    "its first overshoot is 6% (base 20%), under ch 7's 20-35%; reported in the note",
)
def test_unloaded_70_in_endpoint_overshoot_in_the_band() -> None:
    """Ch 7's 20–35% band, unloaded."""
    assert 0.20 <= _step(70.0).endpoint_magnitude <= 0.35


def test_shorter_spines_overshoot_much_less() -> None:
    """Ch 7: overshoots "much smaller for the shorter spine lengths" (50 in: 10% against 33%
    loaded)."""
    assert _step(50.0, LOADED).endpoint_magnitude < 0.5 * _step(70.0, LOADED).endpoint_magnitude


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
    assert response.rise_time_60_s == pytest.approx(0.2, rel=READ_OFF_PLOT)


def _force_step(params: RobotParams) -> tuple[np.ndarray, np.ndarray, float]:
    robot = SimulatedRobot(
        params,
        settings=RobotSettings(spine_mode="active", spine_force_n=lbf(10.0)),
        endpoint_m=[0.0, 0.0, inch(70.0)],
    )
    robot.step(1.0)
    start_t, start_f = robot.t_s, robot.sample()["spine_force_n"]
    robot.set_spine_force_setpoint(lbf(25.0))
    t, f = [], []
    for _ in range(150):
        robot.step()
        sample = robot.sample()
        t.append(sample["t_s"] - start_t)
        f.append(sample["spine_force_n"])
    return np.array(t), (np.array(f) - start_f) / (lbf(25.0) - start_f), start_f


def test_active_spine_15_lbf_force_step() -> None:
    """Fig 7.6: "This loop has a 0 to 100 % rise time in the .02 sec range with a 5% overshoot".
    Lands at 0.022 s and 4.8% (overshoot asserted within 5 ± 2.5 points, half a plot grid)."""
    t, progress, _ = _force_step(PARAMS)
    rise = float(t[np.argmax(progress >= 1.0)])
    assert rise == pytest.approx(0.02, rel=READ_OFF_PLOT)
    assert progress.max() - 1.0 == pytest.approx(0.05, abs=0.025)
    assert progress[-1] == pytest.approx(1.0, abs=0.005)  # settles on its reference


def test_active_spine_holds_25_lbf_within_16_percent_during_a_ze_step() -> None:
    """Figs 7.4/7.5: "The active spine force maintains the 25 lbf spine force smoothly during
    steady state and within ±4 lbf or 16% during the transient." Lands at 13.6%; the cable
    loop does not overshoot; the passive accumulator moves only its 4% over the stroke."""
    active = _step(70.0, axis="z", spine="active")
    assert active.spine_force_deviation <= 0.16
    assert active.cable_overshoot < 0.01
    passive = _step(70.0, axis="z")
    assert passive.spine_force_deviation <= 0.04 * inch(1.0) / PARAMS.spine.stroke_m + 1e-3


def test_active_spine_with_constant_reference_responds_like_the_passive() -> None:
    """Ch 7 / conclusion 5: with a constant force reference "the cable position loop and
    endpoint behavior are identical to the passive spine transients". The endpoint angles of
    the two Xe steps differ by under 5% of the step."""
    passive, active = _step(70.0), _step(70.0, spine="active")
    step = (
        inch(1.0)
        * np.hypot(inch(70.0), PARAMS.geometry.base_radius_m)
        / (inch(70.0) * PARAMS.geometry.base_radius_m)
    )
    assert np.max(np.abs(passive.theta1e_rad - active.theta1e_rad)) < 0.05 * step
    assert active.spine_force_deviation < 0.05  # fig 7.7: a short, small disturbance
