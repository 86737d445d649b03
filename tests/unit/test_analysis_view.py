"""The Analysis view's computation without a server: bad endpoints, rounding, the cache."""

from __future__ import annotations

import dataclasses

import pytest

from server.analysis_view import AnalysisCache, AnalysisUnavailableError, analyze
from sim.presets import thesis
from sim.robot import RobotSettings

PARAMS = thesis()
SETTINGS = RobotSettings()


@pytest.mark.parametrize(
    ("endpoint", "message"),
    [
        (None, "the latest telemetry has no usable endpoint_m (a finite 3-vector, m): None"),
        (
            [0.0, 0.0],
            "the latest telemetry has no usable endpoint_m (a finite 3-vector, m): [0.0, 0.0]",
        ),
        (
            [0.0, float("nan"), 1.0],
            "the latest telemetry has no usable endpoint_m (a finite 3-vector, m): [0.0, nan, 1.0]",
        ),
        (
            [0.5, 0.0, 0.0],
            "the endpoint [0.5, 0.0, 0.0] m is not above the base plane (z > 0): the chapter 8 "
            "analyses are singular there",
        ),
    ],
)
def test_an_unusable_endpoint_is_refused_with_the_reason(endpoint: object, message: str) -> None:
    with pytest.raises(AnalysisUnavailableError) as refused:
        analyze(PARAMS, SETTINGS, endpoint, AnalysisCache())
    assert str(refused.value) == message


def test_the_spine_length_is_rounded_and_kept_in_range() -> None:
    cache = AnalysisCache()
    near = analyze(PARAMS, SETTINGS, [0.0, 0.0, 1.5012], cache)
    assert near.pose.analysis_spine_length_m == pytest.approx(1.50)
    assert analyze(PARAMS, SETTINGS, [0.0, 0.0, 1.4987], cache).cached["modes"] is True
    short = analyze(PARAMS, SETTINGS, [0.0, 0.0, 0.5], cache)
    assert short.pose.analysis_spine_length_m == PARAMS.geometry.spine_length_min_m
    assert short.modes.spine_length_m == PARAMS.geometry.spine_length_min_m


def test_the_parts_are_cached_by_what_determines_them() -> None:
    cache = AnalysisCache()
    x = [0.2, 0.1, 1.6]
    analyze(PARAMS, SETTINGS, x, cache)
    gravity_off = analyze(PARAMS, dataclasses.replace(SETTINGS, gravity=False), x, cache)
    # gravity is not in the linear models, only in the statics
    assert gravity_off.cached == {"modes": True, "step": True, "statics": False}
    prefilter = analyze(PARAMS, dataclasses.replace(SETTINGS, prefilter_rad_s=20.0), x, cache)
    assert prefilter.cached == {"modes": True, "step": False, "statics": True}
    assert prefilter.step.prefilter_rad_s == 20.0
    moved = analyze(PARAMS, SETTINGS, [0.2, 0.1, 1.3], cache)
    assert moved.cached == {"modes": False, "step": False, "statics": True}


def test_the_active_spine_tracking_the_minimum_keeps_its_margin_until_it_saturates() -> None:
    tracking = dataclasses.replace(SETTINGS, spine_mode="active", spine_reference="minimum")
    result = analyze(PARAMS, tracking, [0.3, 0.0, 1.5], AnalysisCache())
    assert result.statics.slack_anywhere is False
    assert result.statics.worst_margin_n == pytest.approx(PARAMS.spine.min_force_margin_n)
    assert result.pose.spine_force_margin_n == pytest.approx(PARAMS.spine.min_force_margin_n)
    # with a load the longest, most inclined spine needs more than the active spine can push
    loaded = dataclasses.replace(tracking, load_kg=0.45)
    statics = analyze(PARAMS, loaded, [0.3, 0.0, 1.5], AnalysisCache()).statics
    worst_minimum = max(max(c.min_spine_force_n) for c in statics.curves)
    assert worst_minimum > PARAMS.spine.active_force_max_n
    assert statics.worst_margin_n == pytest.approx(PARAMS.spine.active_force_max_n - worst_minimum)
    assert statics.curves[-1].slack[-1] is True
