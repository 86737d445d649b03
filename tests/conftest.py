"""Shared fixtures and hypothesis strategies: the thesis preset and points of its workspace."""

from __future__ import annotations

import math
import os
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from sim.kinematics import FloatArray, endpoint_from_spherical
from sim.params import RobotParams
from sim.presets import thesis
from sim.units import foot

# CI runs the same examples every time (a red build is reproducible); locally hypothesis explores.
settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture(scope="session")
def params() -> RobotParams:
    """The thesis test robot."""
    return thesis()


PARAMS = thesis()
"""The thesis preset for strategies, which cannot take fixtures."""


@st.composite
def design_points(draw: st.DrawFn) -> FloatArray:
    """Endpoints over the chapter 4 design workspace: R 2–8 ft, β 0–60°, any base angle α."""
    r = draw(st.floats(foot(2.0), foot(8.0)))
    beta = draw(st.floats(0.0, math.radians(60.0)))
    alpha = draw(st.floats(-math.pi, math.pi))
    return endpoint_from_spherical(r, beta, alpha)


@st.composite
def workspace_points(draw: st.DrawFn) -> FloatArray:
    """Endpoints inside the thesis robot's workspace (its own spine length range)."""
    geo = PARAMS.geometry
    r = draw(st.floats(geo.spine_length_min_m, geo.spine_length_max_m))
    beta = draw(st.floats(0.0, geo.spine_angle_max_rad))
    alpha = draw(st.floats(-math.pi, math.pi))
    return endpoint_from_spherical(r, beta, alpha)


def numeric_jacobian(
    f: Callable[[FloatArray], FloatArray], x: FloatArray, step: float = 1e-6
) -> FloatArray:
    """Central-difference Jacobian ∂f/∂x of a function of a 3-vector."""
    columns = []
    for k in range(3):
        dx = np.zeros(3)
        dx[k] = step
        columns.append((f(x + dx) - f(x - dx)) / (2.0 * step))
    return np.stack(columns, axis=-1)
