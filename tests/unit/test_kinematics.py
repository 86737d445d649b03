"""Kinematics invariants over the workspace (thesis chapter 3, Appendices 3.1–3.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

from sim.kinematics import (
    FloatArray,
    KinematicsError,
    cable_lengths,
    endpoint_from_cable_lengths,
    endpoint_from_joint,
    endpoint_from_spherical,
    jacobian_cable_to_endpoint,
    jacobian_endpoint_to_cable,
    jacobian_joint_to_cable,
    jacobian_joint_to_endpoint,
    joint_from_endpoint,
    spine_angles,
    tie_points,
)
from tests.conftest import PARAMS, design_points, numeric_jacobian

RB = PARAMS.geometry.base_radius_m


def test_tie_points_are_on_the_base_circle_120_degrees_apart() -> None:
    points = tie_points(RB)
    np.testing.assert_allclose(points[0], [RB, 0.0, 0.0])  # tie point I on +x (Appendix 3.1)
    np.testing.assert_allclose(np.linalg.norm(points, axis=1), RB)
    np.testing.assert_allclose(points[:, 2], 0.0)
    angles = np.degrees(np.arctan2(points[:, 1], points[:, 0])) % 360.0
    np.testing.assert_allclose(angles, [0.0, 240.0, 120.0])


def test_vertical_spine_is_theta1_zero_theta2_half_pi() -> None:
    x = endpoint_from_joint([1.5, 0.0, math.pi / 2])
    np.testing.assert_allclose(x, [0.0, 0.0, 1.5], atol=1e-15)
    np.testing.assert_allclose(joint_from_endpoint([0.0, 0.0, 1.5]), [1.5, 0.0, math.pi / 2])
    np.testing.assert_allclose(spine_angles([0.0, 0.0, 1.5]), [0.0, 0.0])
    # all three cables equal, √(R² + Rb²)
    np.testing.assert_allclose(cable_lengths([0.0, 0.0, 1.5], RB), math.hypot(1.5, RB))


def test_vertical_is_smooth_in_joint_space_and_angles() -> None:
    """Crossing the vertical in any direction: no NaN and no jump in (R, θ1, θ2) or β."""
    for alpha in np.linspace(0.0, 2.0 * math.pi, 13):
        betas = np.linspace(-1e-6, 1e-6, 201)
        x = endpoint_from_spherical(1.5, np.abs(betas), np.where(betas < 0, alpha + math.pi, alpha))
        q = joint_from_endpoint(x)
        beta = spine_angles(x)[..., 0]
        assert np.all(np.isfinite(q))
        assert np.all(np.isfinite(beta))
        assert np.max(np.abs(np.diff(q, axis=0))) < 1e-7
        assert np.max(np.abs(np.diff(beta))) < 1e-7


@given(design_points())
def test_joint_endpoint_round_trip(x: FloatArray) -> None:
    np.testing.assert_allclose(endpoint_from_joint(joint_from_endpoint(x)), x, atol=1e-12)


@given(design_points())
def test_cable_endpoint_round_trip_closed_form(x: FloatArray) -> None:
    """Appendix 3.2 inverts Appendix 3.1."""
    lengths = cable_lengths(x, RB)
    np.testing.assert_allclose(endpoint_from_cable_lengths(lengths, RB), x, atol=1e-9)


@given(design_points())
def test_printed_appendix_3_2_z_formula_is_right(x: FloatArray) -> None:
    """The printed Ze of Appendix 3.2 (unlike its derivatives) needs no correction."""
    lengths = cable_lengths(x, RB)
    s2, s4 = float(np.sum(lengths**2)), float(np.sum(lengths**4))
    z2 = (
        -(s4 + RB**4) / (6 * RB**2)
        + (s2 - RB**2) ** 2 / (6 * RB**2)
        - (s2 - 3 * RB**2) ** 2 / (9 * RB**2)
    )
    assert z2 == pytest.approx(x[2] ** 2, rel=1e-9, abs=1e-12)


@given(design_points())
def test_spherical_angles_round_trip(x: FloatArray) -> None:
    beta, alpha = spine_angles(x)
    r = float(np.linalg.norm(x))
    np.testing.assert_allclose(endpoint_from_spherical(r, beta, alpha), x, atol=1e-12)


@given(design_points())
def test_joint_to_endpoint_jacobian_matches_finite_differences(x: FloatArray) -> None:
    """Eq 3.4 (corrected: ∂x/∂R and ∂z/∂θ1) against central differences of eq 3.1."""
    q = joint_from_endpoint(x)
    np.testing.assert_allclose(
        jacobian_joint_to_endpoint(q), numeric_jacobian(endpoint_from_joint, q), atol=1e-7
    )


@given(design_points())
def test_joint_to_cable_jacobian_matches_finite_differences(x: FloatArray) -> None:
    """Appendix 3.1 terms of J_L ("Jh") against central differences."""
    q = joint_from_endpoint(x)
    numeric = numeric_jacobian(lambda v: cable_lengths(endpoint_from_joint(v), RB), q)
    np.testing.assert_allclose(jacobian_joint_to_cable(q, RB), numeric, atol=1e-7)
    # and it is the chain J_xe · J_δ (eq 3.6 with eq 3.2)
    chain = jacobian_endpoint_to_cable(x, RB) @ jacobian_joint_to_endpoint(q)
    np.testing.assert_allclose(jacobian_joint_to_cable(q, RB), chain, atol=1e-12)


@given(design_points())
def test_endpoint_to_cable_jacobian_matches_finite_differences(x: FloatArray) -> None:
    """Appendix 3.1 J(L|X) against central differences."""
    numeric = numeric_jacobian(lambda v: cable_lengths(v, RB), x)
    np.testing.assert_allclose(jacobian_endpoint_to_cable(x, RB), numeric, atol=1e-7)


@given(design_points())
def test_cable_to_endpoint_jacobian_matches_finite_differences(x: FloatArray) -> None:
    """Appendix 3.2 J_E (corrected ∂Ze/∂Li) against central differences of the closed form."""
    lengths = cable_lengths(x, RB)
    numeric = numeric_jacobian(lambda v: endpoint_from_cable_lengths(v, RB), lengths)
    np.testing.assert_allclose(jacobian_cable_to_endpoint(lengths, RB), numeric, atol=1e-6)


@given(design_points())
def test_eq_3_9_the_two_cable_jacobians_are_inverses(x: FloatArray) -> None:
    """Eq 3.9: J_xe = INV J_xe⁻¹, computed without inverting anything."""
    lengths = cable_lengths(x, RB)
    product = jacobian_endpoint_to_cable(x, RB) @ jacobian_cable_to_endpoint(lengths, RB)
    np.testing.assert_allclose(product, np.eye(3), atol=1e-9)


def test_printed_eq_3_4_third_row_is_wrong_and_the_correction_is_right() -> None:
    """Eq 3.4 prints ∂z/∂θ1 = −R sinθ1 θ2; the derivative of z = R cosθ1 sinθ2 is
    −R sinθ1 sinθ2, which differs from the printed term away from θ2 = 1 rad."""
    q = np.array([1.5, 0.4, 1.2])
    numeric = numeric_jacobian(endpoint_from_joint, q)
    printed = -q[0] * math.sin(q[1]) * q[2]
    assert abs(numeric[2, 1] - printed) > 0.05
    assert jacobian_joint_to_endpoint(q)[2, 1] == pytest.approx(numeric[2, 1], abs=1e-8)


def test_printed_appendix_3_2_dz_dl2_is_wrong_and_the_correction_is_right() -> None:
    """Appendix 3.2 prints ∂Ze/∂L2 with −2L2² in the numerator; −2L2³ is right."""
    x = endpoint_from_spherical(1.8, 0.5, 0.7)
    l1, l2, l3 = cable_lengths(x, RB)
    numeric = numeric_jacobian(lambda v: endpoint_from_cable_lengths(v, RB), np.array([l1, l2, l3]))
    printed = (-2 * l2**2 + l2 * l1**2 + l2 * l3**2 + 3 * l2 * RB**2) / (9 * RB**2 * x[2])
    assert abs(printed - numeric[2, 1]) > 0.01
    assert jacobian_cable_to_endpoint([l1, l2, l3], RB)[2, 1] == pytest.approx(
        numeric[2, 1], abs=1e-7
    )


def test_cable_lengths_that_do_not_meet_are_refused() -> None:
    with pytest.raises(KinematicsError, match="do not meet at a point"):
        endpoint_from_cable_lengths([0.1, 0.1, 3.0], RB)


def test_endpoint_at_the_pivot_is_refused() -> None:
    with pytest.raises(KinematicsError, match="cannot be at the pivot"):
        joint_from_endpoint([0.0, 0.0, 0.0])


def test_functions_broadcast_over_leading_axes() -> None:
    x = endpoint_from_spherical(np.array([[1.0, 1.5], [2.0, 2.5]]), 0.3, 0.2)
    assert x.shape == (2, 2, 3)
    assert cable_lengths(x, RB).shape == (2, 2, 3)
    assert jacobian_endpoint_to_cable(x, RB).shape == (2, 2, 3, 3)
    assert jacobian_joint_to_endpoint(joint_from_endpoint(x)).shape == (2, 2, 3, 3)
