"""Workspace membership: whether the robot can put its endpoint at a point, and if not, why.

The workspace of the thesis robot (chapters 2–5) is bounded by the base plane, the spine's
length range, the spine-angle limit and the cable each drum stores. :func:`check_workspace`
tests those limits in that order and reports the first one a point violates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import numpy.typing as npt

from sim.kinematics import cable_lengths, spine_angles
from sim.params import RobotParams

__all__ = ["OutsideReason", "WorkspaceCheck", "check_workspace"]

_SLACK_M = 1e-9
"""Allowance on every length limit (and, as rad, the angle limit) so that a point computed
exactly at a limit is not refused for the last bits of its floating-point value."""


class OutsideReason(StrEnum):
    """Why a point is outside the workspace (stable codes for scripts and the API)."""

    BELOW_BASE_PLANE = "below_base_plane"
    SPINE_TOO_SHORT = "spine_too_short"
    SPINE_TOO_LONG = "spine_too_long"
    ANGLE_OVER_LIMIT = "angle_over_limit"
    CABLE_OVER_CAPACITY = "cable_over_capacity"


@dataclass(frozen=True, kw_only=True)
class WorkspaceCheck:
    """The verdict for one point."""

    inside: bool
    reason: OutsideReason | None = None
    detail: str | None = None
    """A sentence with the offending value and its limit, for people."""


def check_workspace(params: RobotParams, endpoint: npt.ArrayLike) -> WorkspaceCheck:
    """Check one endpoint position (m, base frame) against the workspace limits."""
    x = np.asarray(endpoint, dtype=float)
    geo = params.geometry
    if x[2] <= 0.0:
        return WorkspaceCheck(
            inside=False,
            reason=OutsideReason.BELOW_BASE_PLANE,
            detail=f"z = {x[2]:.4g} m is not above the base plane z = 0",
        )
    length = float(np.linalg.norm(x))
    if length < geo.spine_length_min_m - _SLACK_M:
        return WorkspaceCheck(
            inside=False,
            reason=OutsideReason.SPINE_TOO_SHORT,
            detail=(
                f"spine length {length:.4g} m is below the minimum {geo.spine_length_min_m:.4g} m"
            ),
        )
    if length > geo.spine_length_max_m + _SLACK_M:
        return WorkspaceCheck(
            inside=False,
            reason=OutsideReason.SPINE_TOO_LONG,
            detail=(
                f"spine length {length:.4g} m exceeds the maximum {geo.spine_length_max_m:.4g} m"
            ),
        )
    beta = float(spine_angles(x)[0])
    if beta > geo.spine_angle_max_rad + _SLACK_M:
        return WorkspaceCheck(
            inside=False,
            reason=OutsideReason.ANGLE_OVER_LIMIT,
            detail=(
                f"spine angle {math.degrees(beta):.4g}° exceeds the limit "
                f"{math.degrees(geo.spine_angle_max_rad):.4g}°"
            ),
        )
    lengths = cable_lengths(x, geo.base_radius_m)
    for number, cable in enumerate(lengths, start=1):
        if cable > geo.cable_length_max_m + _SLACK_M:
            return WorkspaceCheck(
                inside=False,
                reason=OutsideReason.CABLE_OVER_CAPACITY,
                detail=(
                    f"cable {number} needs {cable:.4g} m, more than the "
                    f"{geo.cable_length_max_m:.4g} m its drum pays out"
                ),
            )
        if cable < geo.cable_length_min_m - _SLACK_M:
            return WorkspaceCheck(
                inside=False,
                reason=OutsideReason.CABLE_OVER_CAPACITY,
                detail=(
                    f"cable {number} needs {cable:.4g} m, shorter than the "
                    f"{geo.cable_length_min_m:.4g} m left with its drum fully wound"
                ),
            )
    return WorkspaceCheck(inside=True)
