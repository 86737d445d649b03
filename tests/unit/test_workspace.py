"""Workspace membership reports the first limit a point violates."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

from sim.kinematics import FloatArray, endpoint_from_spherical
from sim.params import RobotParams, with_overrides
from sim.workspace import OutsideReason, check_workspace
from tests.conftest import PARAMS, workspace_points


@given(workspace_points())
def test_points_of_the_workspace_are_inside(x: FloatArray) -> None:
    assert check_workspace(PARAMS, x).inside


@pytest.mark.parametrize(
    ("endpoint", "reason", "detail"),
    [
        (
            [0.5, 0.0, -0.1],
            OutsideReason.BELOW_BASE_PLANE,
            "z = -0.1 m is not above the base plane",
        ),
        ([0.0, 0.0, 0.5], OutsideReason.SPINE_TOO_SHORT, "spine length 0.5 m is below the minimum"),
        ([0.0, 0.0, 2.2], OutsideReason.SPINE_TOO_LONG, "spine length 2.2 m exceeds the maximum"),
        (
            list(endpoint_from_spherical(1.5, math.radians(65.0), 0.0)),
            OutsideReason.ANGLE_OVER_LIMIT,
            "spine angle 65° exceeds the limit 60°",
        ),
    ],
)
def test_each_limit_has_its_reason(
    params: RobotParams, endpoint: list[float], reason: OutsideReason, detail: str
) -> None:
    check = check_workspace(params, endpoint)
    assert not check.inside
    assert check.reason is reason
    assert check.detail is not None
    assert check.detail.startswith(detail)


def test_cable_capacity_limits_both_ways(params: RobotParams) -> None:
    """With the spine allowed to 8 ft, the far cable at 60° needs 106.6 in — inside the
    106.87 in a drum pays out; with 2 in less cable on the drum it is over capacity."""
    long_spine = with_overrides(params, {"geometry.spine_length_max_m": 2.4384})
    far = endpoint_from_spherical(2.4384, math.radians(60.0), math.pi)  # away from tie point I
    assert check_workspace(long_spine, far).inside
    short_drum = with_overrides(
        long_spine, {"geometry.cable_length_max_m": params.geometry.cable_length_max_m - 0.0508}
    )
    check = check_workspace(short_drum, far)
    assert check.reason is OutsideReason.CABLE_OVER_CAPACITY
    assert check.detail is not None
    assert check.detail.startswith("cable 1 needs 2.707 m, more than")
    # and too short: a drum that cannot wind in far enough for the near cable
    stubby = with_overrides(params, {"geometry.cable_capacity_m": 1.0})
    near = endpoint_from_spherical(params.geometry.spine_length_min_m, math.radians(60.0), 0.0)
    check = check_workspace(stubby, near)
    assert check.reason is OutsideReason.CABLE_OVER_CAPACITY
    assert check.detail is not None
    assert "fully wound" in check.detail


def test_vertical_spine_is_inside(params: RobotParams) -> None:
    assert check_workspace(params, np.array([0.0, 0.0, 1.5])).inside
