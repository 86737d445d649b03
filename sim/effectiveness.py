"""Power effectiveness of the link and the cable manipulator (thesis chapter 8, eqs 8.5–8.12).

A drive holding cable tension T dissipates (T/Kw)² at stall (eq 8.2). With J_xe = ∂L/∂x_e the
statics of eq 4.3 give the thesis' tensions T_L = J_xe⁻ᵀ(F_e − F_s), so the cable drives
dissipate

    Σ (T_i/Kw)² = (F_e − F_s)ᵀ LC (F_e − F_s) / Kw²,   LC = J_xe⁻¹ J_xe⁻ᵀ = J_E J_Eᵀ   (eq 8.5)

with J_E = ∂x_e/∂L of eq 3.8. *Power effectiveness* is the force per √W a manipulator applies to
its environment over the best its winches could do, |F_e| / (Kw √P) (eq 8.7), a dimensionless
number (Kw cancels). Two manipulators are compared:

- the **link case** (no spine; the cables replaced by links that can push): in a unit direction
  d it is 1/√(dᵀ LC d); its extremes are 1/√eig(LC) along LC's eigenvectors, the semi-axes of
  the power ellipsoid (eqs 8.6–8.7);
- the **cable case** with the best active spine, which exerts just the minimum spine force that
  keeps every cable taut, F_s = R_f·|F_e| along the spine (eqs 4.5, 8.8), and whose own winding
  losses count: 1/√ABC with (eq 8.9)

      ABC = dᵀLCd − 2 R_f dᵀLC i_R + R_f² i_RᵀLC i_R + (R_f Km/Ks)².

Directions at a pose (fig 2.1; ``docs/conventions.md``, "Chapter 8 directions"), for spine angle
β from the vertical and base angle α:

- ``radial``  i_R = x_e/R, outward along the spine;
- ``beta``    i_β = (cosβ cosα, cosβ sinα, −sinβ): in the vertical plane of the spine,
  perpendicular to it, toward increasing spine angle. At the vertical the base angle is taken as
  0 (as :func:`sim.kinematics.spine_angles` does), so i_β = +x there;
- ``alpha``   i_α = (−sinα, cosα, 0): horizontal, perpendicular to that plane, toward
  increasing base angle. (i_R, i_β, i_α) is right-handed.

A signed key such as ``"+beta"`` names the direction of F_e, the force the *manipulator* exerts
on the environment (the thesis' sign); the environment's force on the endpoint (Spar's
``external_force_n``) is the opposite. The link case is the same for ±d; the cable case is not
("−radial", pulling in, needs no spine force and equals the link case; "+radial", pushing out, is
done by the spine alone).

Everything here is for zero gravity, as figs 8.1–8.3 are: gravity is neither in LC nor in the
spine force ratio R_f, whatever ``params.environment`` says. Only the base radius of ``params``
enters. Kw itself (eq 8.2, 3.49 lbf/√W) is :func:`sim.power.winch_constant` (not imported here:
that module loads the simulated robot); it cancels from every number of this module.

Two spine models appear in the thesis and they differ. Eq 8.9 defines the spine torque constant
"somewhat arbitrarily" as Ks = 3 Kw "to match all three cable winches" — three winches' forces
add, so the spine loses (F_s/3Kw)²: :data:`SPINE_CONSTANT_RATIO`. Eq 8.12 instead takes the spine
to be three motors identical to the cable motors, each supplying F_s/3, so their losses add too:
3·(F_s/3)²/Kw² = F_s²/(√3 Kw)², an effective Ks = √3 Kw (:data:`THREE_MOTOR_SPINE_RATIO`), used
by :func:`spine_power_ratio`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from sim.kinematics import (
    FloatArray,
    KinematicsError,
    endpoint_from_spherical,
    jacobian_endpoint_to_cable,
)
from sim.params import RobotParams
from sim.statics import LoadCase, min_spine_force
from sim.units import inch

__all__ = [
    "DIRECTIONS",
    "FIGURE_8_ANGLES_RAD",
    "FIGURE_8_LENGTHS_M",
    "LONG_SPINE_POWER_RATIO",
    "RADIAL_EIGENVALUE_LIMIT",
    "SIGNED_DIRECTIONS",
    "SPINE_CONSTANT_RATIO",
    "THREE_MOTOR_SPINE_RATIO",
    "EffectivenessMap",
    "PoseGrid",
    "PowerEffectiveness",
    "PrincipalAxes",
    "effectiveness_map",
    "lc_matrix",
    "pose_grid",
    "power_effectiveness",
    "principal_axes",
    "spine_force_ratio",
    "spine_frame",
    "spine_power_ratio",
]

DIRECTIONS: Final = ("radial", "beta", "alpha")
"""The pose's directions i_R, i_β, i_α (module docstring)."""
SIGNED_DIRECTIONS: Final = ("+radial", "-radial", "+beta", "-beta", "+alpha", "-alpha")
"""Directions of F_e, the force the manipulator exerts on the environment."""
SPINE_CONSTANT_RATIO: Final = 3.0
"""Ks/Km of eq 8.9: "Ks = spine torque constant somewhat arbitrarily defined as 3 Kw to match all
three cable winches"."""
THREE_MOTOR_SPINE_RATIO: Final = math.sqrt(3.0)
"""The effective Ks/Km of eq 8.12's spine: three motors identical to the cable motors, each
supplying a third of the spine force (losses 3·(F_s/3)²/Km²)."""
FIGURE_8_LENGTHS_M: Final = tuple(inch(float(v)) for v in range(20, 81, 10))
"""Figs 8.1–8.3: "spine lengths of 20 to 80 inches" (here every 10 in)."""
FIGURE_8_ANGLES_RAD: Final = tuple(math.radians(float(d)) for d in range(0, 61, 10))
"""Figs 8.1–8.3: "spine angles up to 60 degrees" (here every 10°), at base angle 0."""
RADIAL_EIGENVALUE_LIMIT: Final = 1.0 / 3.0
"""Eq 8.12: "for very long spines the eigenvalue corresponding to the radial direction for all
spine angles is approaching 1/3"."""
LONG_SPINE_POWER_RATIO: Final = 2.0 / 3.0
"""Eq 8.12: Pt = 2/3·F_s²/Km² for long spines — "twice that of just the spine alone"."""


@dataclass(frozen=True, kw_only=True)
class PrincipalAxes:
    """Eigen-decomposition of LC (eqs 8.6, 8.7, 8.17).

    For one pose ``values`` has shape (3,) and ``vectors`` (3, 3); over a grid both gain the
    grid's leading axes. Each eigenvector's largest-magnitude component is positive; where two
    eigenvalues coincide (the two tangential ones at the vertical) any orthonormal pair of that
    plane may be returned.
    """

    values: FloatArray
    """Eigenvalues of LC, ascending (dimensionless)."""
    vectors: FloatArray
    """Unit eigenvectors as columns, base frame: ``vectors[..., :, k]`` belongs to ``values[k]``."""


@dataclass(frozen=True, kw_only=True)
class PowerEffectiveness:
    """Power effectiveness at one pose (eqs 8.7 and 8.9), dimensionless."""

    endpoint_m: FloatArray
    """The pose, (3,)."""
    link: dict[str, float]
    """Link case, 1/√(dᵀ LC d), by :data:`SIGNED_DIRECTIONS` key (the same for ±d)."""
    cable: dict[str, float]
    """Cable case with the minimum-force active spine (eq 8.9), by the same keys."""
    spine_force_ratio: dict[str, float]
    """R_f of eq 8.8: minimum spine force per unit of F_e in each direction."""
    axes: PrincipalAxes
    """Eigen-decomposition of LC: the link ellipsoid's semi-axes are 1/√values."""


@dataclass(frozen=True, kw_only=True)
class EffectivenessMap:
    """Power effectiveness on a spine length × spine angle grid at one base angle (fig 8.1)."""

    spine_length_m: FloatArray
    """Grid spine lengths, (n_length,)."""
    spine_angle_rad: FloatArray
    """Grid spine angles, (n_angle,)."""
    base_angle_rad: float
    link: dict[str, FloatArray]
    """Link case by :data:`SIGNED_DIRECTIONS` key, each (n_length, n_angle)."""
    cable: dict[str, FloatArray]
    """Cable case (eq 8.9) by the same keys, each (n_length, n_angle)."""
    spine_force_ratio: dict[str, FloatArray]
    """R_f (eq 8.8) by the same keys, each (n_length, n_angle)."""
    axes: PrincipalAxes
    """LC's eigen-decomposition: values (n_length, n_angle, 3), vectors (..., 3, 3)."""
    spine_power_ratio: FloatArray
    """:func:`spine_power_ratio` on the grid, (n_length, n_angle)."""
    spine_constant_ratio: float
    """Ks/Km used for the cable case."""


def _frame_from_angles(
    spine_angle_rad: npt.ArrayLike, base_angle_rad: npt.ArrayLike
) -> dict[str, FloatArray]:
    beta, alpha = np.broadcast_arrays(
        np.asarray(spine_angle_rad, dtype=float), np.asarray(base_angle_rad, dtype=float)
    )
    sb, cb, sa, ca = np.sin(beta), np.cos(beta), np.sin(alpha), np.cos(alpha)
    return {
        "radial": np.stack([sb * ca, sb * sa, cb], axis=-1),
        "beta": np.stack([cb * ca, cb * sa, -sb], axis=-1),
        "alpha": np.stack([-sa, ca, np.zeros_like(beta)], axis=-1),
    }


def spine_frame(endpoint_m: npt.ArrayLike) -> dict[str, FloatArray]:
    """The unit vectors i_R, i_β, i_α at a pose, keys ``"radial"``, ``"beta"``, ``"alpha"``.

    Broadcasts over leading axes (each value has the endpoint's shape). On the vertical the base
    angle is 0, so i_β = +x and i_α = +y there (no NaN); see the module docstring. Raises
    :class:`~sim.kinematics.KinematicsError` for the pivot itself.
    """
    x = np.asarray(endpoint_m, dtype=float)
    r = np.linalg.norm(x, axis=-1)
    if np.any(r == 0.0):
        raise KinematicsError("the endpoint cannot be at the pivot (spine length 0)")
    rho = np.hypot(x[..., 0], x[..., 1])
    vertical = rho == 0.0
    alpha = np.where(vertical, 0.0, np.arctan2(x[..., 1], x[..., 0]))  # ±0.0 must not give π
    frame = _frame_from_angles(np.arctan2(rho, x[..., 2]), alpha)
    frame["radial"] = x / r[..., np.newaxis]  # exact, not through the angles
    return frame


def _checked_endpoints(endpoint_m: npt.ArrayLike) -> FloatArray:
    x = np.asarray(endpoint_m, dtype=float)
    if x.shape[-1:] != (3,):
        raise ValueError(f"an endpoint has 3 coordinates; got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("endpoint coordinates must be finite")
    if np.any(x[..., 2] <= 0.0):
        raise KinematicsError(
            "the endpoint must be above the base plane (z > 0): on it the cables are coplanar "
            "and J_xe is singular"
        )
    return x


def lc_matrix(params: RobotParams, endpoint_m: npt.ArrayLike) -> FloatArray:
    """LC = J_xe⁻¹ J_xe⁻ᵀ of eq 8.5 (= J_E J_Eᵀ with J_E = ∂x_e/∂L, eq 3.8); shape (..., 3, 3).

    Dimensionless: J_xe's rows are unit vectors. Symmetric positive definite above the base
    plane; raises :class:`~sim.kinematics.KinematicsError` on or below it.
    """
    x = _checked_endpoints(endpoint_m)
    inverse = np.linalg.inv(jacobian_endpoint_to_cable(x, params.geometry.base_radius_m))
    lc = inverse @ np.swapaxes(inverse, -1, -2)
    result = 0.5 * (lc + np.swapaxes(lc, -1, -2))  # exactly symmetric for eigh
    return np.asarray(result, dtype=np.float64)


def principal_axes(lc: npt.ArrayLike) -> PrincipalAxes:
    """Eigenvalues (ascending) and unit eigenvectors of LC, over leading axes."""
    values, vectors = np.linalg.eigh(np.asarray(lc, dtype=float))
    largest = np.argmax(np.abs(vectors), axis=-2)[..., np.newaxis, :]
    signs = np.sign(np.take_along_axis(vectors, largest, axis=-2))
    oriented: FloatArray = vectors * signs
    return PrincipalAxes(values=values, vectors=oriented)


def _quadratic(lc: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """aᵀ LC b over leading axes."""
    result: FloatArray = np.einsum("...i,...ij,...j->...", a, lc, b)
    return result


def _link(lc: FloatArray, d: FloatArray) -> FloatArray:
    result: FloatArray = 1.0 / np.sqrt(_quadratic(lc, d, d))  # eq 8.7 along d
    return result


def _cable(
    lc: FloatArray, d: FloatArray, radial: FloatArray, ratio: FloatArray, spine_constant: float
) -> FloatArray:
    # Eq 8.9's first three terms of ABC are (d − R_f i_R)ᵀ LC (d − R_f i_R), written so that the
    # outward radial case (d = i_R, R_f = 1) is exactly zero instead of a cancellation.
    rest = d - ratio[..., np.newaxis] * radial
    abc = _quadratic(lc, rest, rest) + (ratio / spine_constant) ** 2
    result: FloatArray = 1.0 / np.sqrt(abc)
    return result


def _spine_power(lc: FloatArray, radial: FloatArray) -> FloatArray:
    # Eq 8.11 with the three-motor spine of eq 8.12: the cables carry F_s along i_R
    # (i_Rᵀ LC i_R F_s²/Km²) and the spine motors lose 3·(F_s/3)²/Km².
    result: FloatArray = _quadratic(lc, radial, radial) + 1.0 / THREE_MOTOR_SPINE_RATIO**2
    return result


def _signed(frame: dict[str, FloatArray], key: str) -> FloatArray:
    sign = 1.0 if key[0] == "+" else -1.0
    return sign * frame[key[1:]]


def spine_force_ratio(
    params: RobotParams, endpoint_m: npt.ArrayLike, direction: npt.ArrayLike
) -> FloatArray:
    """R_f of eq 8.8: the minimum spine force (eq 4.5, zero gravity) per newton of F_e along the
    unit ``direction`` (the force the manipulator exerts), at each endpoint; dimensionless.

    Computed by :func:`sim.statics.min_spine_force` with the environment's force −direction·1 N
    on the endpoint. Finite above the base plane: the spine alone tensions all three cables
    (J_xe⁻ᵀ i_R = L/(3R) > 0), so some spine force always makes them taut.
    """
    d = np.asarray(direction, dtype=float)
    case = LoadCase(
        external_force_n=(float(-d[0]), float(-d[1]), float(-d[2])),
        spine_gravity=False,
        load_gravity=False,
        counterbalance=False,
    )
    return min_spine_force(params, _checked_endpoints(endpoint_m), case)


def _single_point(endpoint_m: npt.ArrayLike) -> FloatArray:
    x = _checked_endpoints(endpoint_m)
    if x.shape != (3,):
        raise ValueError(f"one endpoint (3,) expected; got shape {x.shape}")
    return x


def power_effectiveness(
    params: RobotParams,
    endpoint_m: npt.ArrayLike,
    *,
    spine_constant_ratio: float = SPINE_CONSTANT_RATIO,
) -> PowerEffectiveness:
    """Link (eq 8.7) and cable (eq 8.9) power effectiveness at one pose in the six directions.

    ``spine_constant_ratio`` is Ks/Km of eq 8.9 (default 3, the thesis' choice).
    """
    if not (spine_constant_ratio > 0.0 and math.isfinite(spine_constant_ratio)):
        raise ValueError("the spine constant ratio Ks/Km must be a positive number")
    x = _single_point(endpoint_m)
    lc = lc_matrix(params, x)
    frame = spine_frame(x)
    link: dict[str, float] = {}
    cable: dict[str, float] = {}
    ratios: dict[str, float] = {}
    for key in SIGNED_DIRECTIONS:
        d = _signed(frame, key)
        ratio = spine_force_ratio(params, x, d)
        link[key] = float(_link(lc, d))
        cable[key] = float(_cable(lc, d, frame["radial"], ratio, spine_constant_ratio))
        ratios[key] = float(ratio)
    return PowerEffectiveness(
        endpoint_m=x, link=link, cable=cable, spine_force_ratio=ratios, axes=principal_axes(lc)
    )


def spine_power_ratio(params: RobotParams, endpoint_m: npt.ArrayLike) -> float:
    """P_t·Km²/F_s² with no load (eqs 8.11–8.12): the total winding loss of the cable drives and
    a three-motor spine holding spine force F_s, per F_s²/Km²; dimensionless.

    Equals i_Rᵀ LC i_R + 1/3 (the cable part along the spine direction itself, where eq 8.11
    writes LC's radial eigenvalue). Above the base plane i_Rᵀ LC i_R = (1 + (Rb/R)²)/3 exactly
    (the spine alone loads the cables in proportion to their lengths), so the ratio falls to
    eq 8.12's 2/3 for long spines and rises for short ones.
    """
    x = _single_point(endpoint_m)
    return float(_spine_power(lc_matrix(params, x), spine_frame(x)["radial"]))


@dataclass(frozen=True, kw_only=True)
class PoseGrid:
    """Poses on a spine length × spine angle grid at one base angle, with their frames."""

    spine_length_m: FloatArray
    """(n_length,)."""
    spine_angle_rad: FloatArray
    """(n_angle,)."""
    base_angle_rad: float
    endpoint_m: FloatArray
    """(n_length, n_angle, 3)."""
    frame: dict[str, FloatArray]
    """i_R, i_β, i_α by :data:`DIRECTIONS` key, each (n_length, n_angle, 3). On the β = 0 row
    the frame is the limit along the grid's base angle (i_β points along it), where the row's
    neighbours lead — not :func:`spine_frame`'s base angle 0."""


def pose_grid(
    *,
    spine_length_m: npt.ArrayLike = FIGURE_8_LENGTHS_M,
    spine_angle_rad: npt.ArrayLike = FIGURE_8_ANGLES_RAD,
    base_angle_rad: float = 0.0,
) -> PoseGrid:
    """The grid of figs 8.1–8.3 (by default) or another: lengths > 0, angles in [0, π/2)."""
    lengths = np.atleast_1d(np.asarray(spine_length_m, dtype=float))
    angles = np.atleast_1d(np.asarray(spine_angle_rad, dtype=float))
    if lengths.ndim != 1 or angles.ndim != 1:
        raise ValueError("grid spine lengths and angles must be 1-D")
    if not (np.all(lengths > 0.0) and np.all(np.isfinite(lengths))):
        raise ValueError("grid spine lengths must be positive")
    if not np.all((angles >= 0.0) & (angles < 0.5 * math.pi)):
        raise ValueError("grid spine angles must be from 0 to below π/2 (above the base plane)")
    if not math.isfinite(base_angle_rad):
        raise ValueError("the base angle must be finite")
    x = endpoint_from_spherical(lengths[:, np.newaxis], angles[np.newaxis, :], base_angle_rad)
    frame = {
        k: np.broadcast_to(v, x.shape).copy()
        for k, v in _frame_from_angles(angles, base_angle_rad).items()
    }
    return PoseGrid(
        spine_length_m=lengths,
        spine_angle_rad=angles,
        base_angle_rad=float(base_angle_rad),
        endpoint_m=x,
        frame=frame,
    )


def effectiveness_map(
    params: RobotParams,
    *,
    spine_length_m: npt.ArrayLike = FIGURE_8_LENGTHS_M,
    spine_angle_rad: npt.ArrayLike = FIGURE_8_ANGLES_RAD,
    base_angle_rad: float = 0.0,
    spine_constant_ratio: float = SPINE_CONSTANT_RATIO,
) -> EffectivenessMap:
    """Power effectiveness over spine length × spine angle at one base angle (fig 8.1).

    LC, its eigen-decomposition and both cases are computed for the whole grid at once; R_f
    (eq 4.5) once per spine angle and direction for all lengths (the frame depends on the angles
    only). The frame is :class:`PoseGrid`'s.
    """
    if not (spine_constant_ratio > 0.0 and math.isfinite(spine_constant_ratio)):
        raise ValueError("the spine constant ratio Ks/Km must be a positive number")
    grid = pose_grid(
        spine_length_m=spine_length_m,
        spine_angle_rad=spine_angle_rad,
        base_angle_rad=base_angle_rad,
    )
    x, frame = grid.endpoint_m, grid.frame
    lc = lc_matrix(params, x)
    link: dict[str, FloatArray] = {}
    cable: dict[str, FloatArray] = {}
    ratios: dict[str, FloatArray] = {}
    for key in SIGNED_DIRECTIONS:
        d = _signed(frame, key)
        # The direction is the same all along a column of constant spine angle.
        columns = [spine_force_ratio(params, x[:, j], d[0, j]) for j in range(x.shape[1])]
        ratio = np.stack(columns, axis=-1)
        link[key] = _link(lc, d)
        cable[key] = _cable(lc, d, frame["radial"], ratio, spine_constant_ratio)
        ratios[key] = ratio
    return EffectivenessMap(
        spine_length_m=grid.spine_length_m,
        spine_angle_rad=grid.spine_angle_rad,
        base_angle_rad=grid.base_angle_rad,
        link=link,
        cable=cable,
        spine_force_ratio=ratios,
        axes=principal_axes(lc),
        spine_power_ratio=_spine_power(lc, frame["radial"]),
        spine_constant_ratio=float(spine_constant_ratio),
    )
