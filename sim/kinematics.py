"""Kinematics between joint space, end space and cable space (thesis chapter 3, Appendices 3.1–3.2).

Coordinates, as in the thesis (eq 3.1, fig 3.1):

- joint space ``q = (R, θ1, θ2)``: spine length R (pivot O to endpoint E) and the two gimbal
  angles; the vertical spine is θ1 = 0, θ2 = π/2. The order is that of eq 3.3's columns.
- end space ``x = (x, y, z)`` of E in the base frame, ``x = R sinθ1 sinθ2, y = −R cosθ2,
  z = R cosθ1 sinθ2``.
- cable space ``L = (L1, L2, L3)``, the straight-line lengths from tie points I, II, III to E.

The gimbal coordinates are regular at the vertical (where spherical coordinates are not); they
are singular only for a horizontal spine along ±y (sinθ2 = 0), far outside any workspace, where
θ1 is taken as 0. All functions broadcast over leading axes: a point is an array whose last axis
has length 3.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = [
    "KinematicsError",
    "cable_lengths",
    "endpoint_from_cable_lengths",
    "endpoint_from_joint",
    "endpoint_from_spherical",
    "jacobian_cable_to_endpoint",
    "jacobian_endpoint_to_cable",
    "jacobian_joint_to_cable",
    "jacobian_joint_to_endpoint",
    "joint_from_endpoint",
    "spine_angles",
    "tie_points",
]

FloatArray = npt.NDArray[np.float64]
"""An array of float64; a point, joint vector or cable-length vector has a last axis of 3."""

_SQRT3 = float(np.sqrt(3.0))


class KinematicsError(ValueError):
    """A kinematic conversion that has no solution (e.g. cable lengths that do not meet)."""


def tie_points(base_radius_m: float) -> FloatArray:
    """Tie points I, II, III as the rows of a (3, 3) array, m (Appendix 3.1)."""
    rb = base_radius_m
    return np.array(
        [[rb, 0.0, 0.0], [-0.5 * rb, -0.5 * _SQRT3 * rb, 0.0], [-0.5 * rb, 0.5 * _SQRT3 * rb, 0.0]]
    )


def endpoint_from_joint(joint: npt.ArrayLike) -> FloatArray:
    """Endpoint position x_e from joint coordinates (R, θ1, θ2), eq 3.1; m."""
    q = np.asarray(joint, dtype=float)
    r, t1, t2 = q[..., 0], q[..., 1], q[..., 2]
    return np.stack(
        [r * np.sin(t1) * np.sin(t2), -r * np.cos(t2), r * np.cos(t1) * np.sin(t2)], axis=-1
    )


def joint_from_endpoint(endpoint: npt.ArrayLike) -> FloatArray:
    """Joint coordinates (R m, θ1 rad, θ2 rad) of an endpoint, inverting eq 3.1.

    θ2 ∈ [0, π] and θ1 ∈ (−π, π]; both come from ``arctan2`` so they are smooth through the
    vertical. Raises :class:`KinematicsError` for the pivot itself (R = 0).
    """
    x = np.asarray(endpoint, dtype=float)
    r = np.linalg.norm(x, axis=-1)
    if np.any(r == 0.0):
        raise KinematicsError("the endpoint cannot be at the pivot (spine length 0)")
    horizontal = np.hypot(x[..., 0], x[..., 2])  # = R sinθ2 ≥ 0
    theta2 = np.arctan2(horizontal, -x[..., 1])
    theta1 = np.arctan2(x[..., 0], x[..., 2])  # arctan2(0, 0) = 0 on the ±y singularity
    return np.stack([r, theta1, theta2], axis=-1)


def spine_angles(endpoint: npt.ArrayLike) -> FloatArray:
    """Spine angle β from the vertical and base angle α in the XY plane (fig 2.1), rad.

    Returns an array whose last axis is (β, α). β = arctan2(√(x² + y²), z) is exact near the
    vertical (arccos(z/R) loses precision there); α = arctan2(y, x) is 0 for the vertical spine,
    where it is undefined.
    """
    x = np.asarray(endpoint, dtype=float)
    beta = np.arctan2(np.hypot(x[..., 0], x[..., 1]), x[..., 2])
    alpha = np.arctan2(x[..., 1], x[..., 0])
    return np.stack([beta, alpha], axis=-1)


def endpoint_from_spherical(
    spine_length_m: npt.ArrayLike, spine_angle_rad: npt.ArrayLike, base_angle_rad: npt.ArrayLike
) -> FloatArray:
    """Endpoint from spine length R, spine angle β and base angle α (fig 2.1), broadcast; m."""
    r, beta, alpha = np.broadcast_arrays(
        np.asarray(spine_length_m, dtype=float),
        np.asarray(spine_angle_rad, dtype=float),
        np.asarray(base_angle_rad, dtype=float),
    )
    s = np.sin(beta)
    result: FloatArray = np.stack(
        [r * s * np.cos(alpha), r * s * np.sin(alpha), r * np.cos(beta)], axis=-1
    )
    return result


def cable_lengths(endpoint: npt.ArrayLike, base_radius_m: float) -> FloatArray:
    """Cable lengths L1, L2, L3 from tie points I, II, III to the endpoint, m (Appendix 3.1)."""
    x = np.asarray(endpoint, dtype=float)
    result: FloatArray = np.linalg.norm(x[..., np.newaxis, :] - tie_points(base_radius_m), axis=-1)
    return result


def endpoint_from_cable_lengths(lengths: npt.ArrayLike, base_radius_m: float) -> FloatArray:
    """Endpoint above the base plane from the three cable lengths, closed form (Appendix 3.2); m.

    With S = L1² + L2² + L3², the Appendix 3.2 expressions are
    x = (−2L1² + L2² + L3²)/(6Rb), y = (L2² − L3²)/(2√3 Rb), and
    z² = −(ΣLi⁴ + Rb⁴)/(6Rb²) + (S − Rb²)²/(6Rb²) − (S − 3Rb²)²/(9Rb²), which equals
    |x|² − x² − y² with |x|² = (S − 3Rb²)/3 (the form evaluated here). Raises
    :class:`KinematicsError` when the lengths do not meet at a point (z² < 0).
    """
    lengths_arr = np.asarray(lengths, dtype=float)
    rb = base_radius_m
    sq = lengths_arr**2
    l1, l2, l3 = sq[..., 0], sq[..., 1], sq[..., 2]
    x = (-2.0 * l1 + l2 + l3) / (6.0 * rb)
    y = (l2 - l3) / (2.0 * _SQRT3 * rb)
    r2 = (l1 + l2 + l3 - 3.0 * rb**2) / 3.0
    z2 = r2 - x**2 - y**2
    # Lengths computed from a point on the base plane can give z² of order −1e-16 by rounding.
    tolerance = 64.0 * np.finfo(float).eps * np.maximum(r2, rb**2)
    if np.any(z2 < -tolerance):
        raise KinematicsError(
            "cable lengths do not meet at a point: the three spheres around the tie points "
            "have no common point"
        )
    return np.stack([x, y, np.sqrt(np.maximum(z2, 0.0))], axis=-1)


def jacobian_joint_to_endpoint(joint: npt.ArrayLike) -> FloatArray:
    """J_δ = ∂x_e/∂(R, θ1, θ2) (eqs 3.2–3.4); rows x, y, z.

    Corrections to the printed eq 3.4, from differentiating eq 3.1:
    ∂x/∂R = sinθ1 sinθ2 (printed sinθ1 cosθ2) and, in the third row, ∂z/∂θ1 = −R sinθ1 sinθ2
    (printed −R sinθ1 θ2, a dropped sine).
    """
    q = np.asarray(joint, dtype=float)
    r, t1, t2 = q[..., 0], q[..., 1], q[..., 2]
    s1, c1, s2, c2 = np.sin(t1), np.cos(t1), np.sin(t2), np.cos(t2)
    zero = np.zeros_like(r)
    rows = [
        [s1 * s2, r * c1 * s2, r * s1 * c2],
        [-c2, zero, r * s2],
        [c1 * s2, -r * s1 * s2, r * c1 * c2],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def jacobian_joint_to_cable(joint: npt.ArrayLike, base_radius_m: float) -> FloatArray:
    """J_L = ∂L/∂(R, θ1, θ2) from the Appendix 3.1 terms ("Jacobian Jh", eq 3.6)."""
    q = np.asarray(joint, dtype=float)
    r, t1, t2 = q[..., 0], q[..., 1], q[..., 2]
    rb = base_radius_m
    s1, c1, s2, c2 = np.sin(t1), np.cos(t1), np.sin(t2), np.cos(t2)
    lengths = cable_lengths(endpoint_from_joint(q), rb)
    l1, l2, l3 = lengths[..., 0], lengths[..., 1], lengths[..., 2]
    h = 0.5 * _SQRT3 * rb
    rows = [
        [(r - rb * s1 * s2) / l1, -(r * rb * c1 * s2) / l1, -(r * rb * s1 * c2) / l1],
        [
            (r + 0.5 * rb * s1 * s2 - h * c2) / l2,
            (0.5 * rb * r * c1 * s2) / l2,
            (0.5 * rb * r * s1 * c2 + h * r * s2) / l2,
        ],
        [
            (r + 0.5 * rb * s1 * s2 + h * c2) / l3,
            (0.5 * rb * r * c1 * s2) / l3,
            (0.5 * rb * r * s1 * c2 - h * r * s2) / l3,
        ],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def jacobian_endpoint_to_cable(endpoint: npt.ArrayLike, base_radius_m: float) -> FloatArray:
    """J_xe = ∂L/∂x_e (eq 3.6, Appendix 3.1 "J(L|X)"): row i is the unit vector from tie point i
    toward the endpoint."""
    x = np.asarray(endpoint, dtype=float)
    d = x[..., np.newaxis, :] - tie_points(base_radius_m)
    result: FloatArray = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return result


def jacobian_cable_to_endpoint(lengths: npt.ArrayLike, base_radius_m: float) -> FloatArray:
    """J_xe⁻¹ = ∂x_e/∂L in closed form (eq 3.8, Appendix 3.2 "J_E"); rows x, y, z.

    Derived from x, y and |x|² = (ΣLi² − 3Rb²)/3: z ∂z/∂Li = Li/3 − x ∂x/∂Li − y ∂y/∂Li, so

    - ∂z/∂L1 = L1 (3Rb² − 2L1² + L2² + L3²) / (9Rb² z)
    - ∂z/∂L2 = L2 (3Rb² + L1² − 2L2² + L3²) / (9Rb² z)
    - ∂z/∂L3 = L3 (3Rb² + L1² + L2² − 2L3²) / (9Rb² z)

    Corrections to the printed Appendix 3.2: the ∂z/∂L2 and ∂z/∂L3 numerators print −2L2² and
    −2L3² where −2L2³ and −2L3³ are right; ∂z/∂L1's denominator 3Rb(AA + BB + CC)^½ prints
    CC = −(ΣLi² − 3Rb²)^.5 where the square −(ΣLi² − 3Rb²)² is right, and with it
    3Rb(AA + BB + CC)^½ = 9Rb² z, the denominator of the other two. Singular on the base plane
    (z = 0).
    """
    lengths_arr = np.asarray(lengths, dtype=float)
    rb = base_radius_m
    z = endpoint_from_cable_lengths(lengths_arr, rb)[..., 2]
    l1, l2, l3 = lengths_arr[..., 0], lengths_arr[..., 1], lengths_arr[..., 2]
    q1, q2, q3 = l1**2, l2**2, l3**2
    zero = np.zeros_like(l1)
    dz = 9.0 * rb**2 * z
    rows = [
        [-2.0 * l1 / (3.0 * rb), l2 / (3.0 * rb), l3 / (3.0 * rb)],
        [zero, l2 / (_SQRT3 * rb), -l3 / (_SQRT3 * rb)],
        [
            l1 * (3.0 * rb**2 - 2.0 * q1 + q2 + q3) / dz,
            l2 * (3.0 * rb**2 + q1 - 2.0 * q2 + q3) / dz,
            l3 * (3.0 * rb**2 + q1 + q2 - 2.0 * q3) / dz,
        ],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)
