"""Power on the chapter 7 trajectories: the passive spine against the minimum-force active spine
(eqs 8.2–8.4, conclusions 5 and 6). Runs the full simulated robot along each path."""

from __future__ import annotations

import functools

import pytest

from sim.power import (
    DESIGN_LOAD_POWER_TOLERANCE,
    DESIGN_LOAD_POWER_W,
    DESIGN_LOAD_TRAJECTORY,
    POWER_SAVING_CASES,
    TRACKING_ERROR_RATIO_MAX,
    PowerSaving,
    power_saving,
)
from sim.trajectories import chapter7_trajectories
from tests.conftest import PARAMS

pytestmark = pytest.mark.reference

PATHS = {t.name: t for t in chapter7_trajectories()}


@functools.cache
def _compare(name: str, load_kg: float) -> PowerSaving:
    return power_saving(PARAMS, [PATHS[name]], load_kg=load_kg)[0]


def test_moving_the_design_load_takes_about_16_watts() -> None:
    """Ch 8: "to move the 1 lbm design load around the test robot cable drives use about 16
    watts" — the loaded box at the slow speed (fig 7.10, "LOADED ML=1LBM SLOW .8 FT/S") with
    the passive spine: 16.0 W (±25%, a figure given without its conditions)."""
    result = _compare(*DESIGN_LOAD_TRAJECTORY)
    assert result.passive.motor_w == pytest.approx(
        DESIGN_LOAD_POWER_W, rel=DESIGN_LOAD_POWER_TOLERANCE
    )


@pytest.mark.parametrize(("name", "load_kg"), POWER_SAVING_CASES)
def test_minimum_force_active_spine_saves_power_and_still_tracks(name: str, load_kg: float) -> None:
    """Conclusions 5 and 6: an active spine held to the minimum force (eq 4.5 plus its margin)
    costs less power than the 25 lbf passive spine, spine motors included, while tracking as
    well (RMS endpoint error within 1.5× the passive's). Saves 30% on the unloaded circle, 10%
    on the loaded slow box and 2% on the loaded fast box, where the load and the spine's own
    motors take back most of it."""
    result = _compare(name, load_kg)
    assert result.active_minimum.total_w < result.passive.total_w
    assert result.active_minimum.spine_w > 0.0
    assert result.passive.spine_w == 0.0
    assert result.active_minimum.mean_spine_force_n < result.passive.mean_spine_force_n
    passive_error = result.passive.tracking_error_rms_m
    assert result.active_minimum.tracking_error_rms_m < TRACKING_ERROR_RATIO_MAX * passive_error
