"""Relative endpoint compliance of the cable manipulator (thesis chapter 8, eqs 8.14–8.17).

With identical actuators of stiffness Ka (eq 8.14: tension per unit of cable stretch, dominated
by the cables), the endpoint deflects under a load by (eqs 8.15–8.16)

    δx_e = (1/Ka) LC (F_e − F_s),   LC = J_xe⁻¹ J_xe⁻ᵀ  (as in the power analysis, eq 8.5).

*Relative endpoint compliance* compares the endpoint with a single cable: Ka times the
deflection over the force, both measured in the same direction. In a unit direction d it is
dᵀ LC d; its extremes are LC's eigenvalues along its eigenvectors (eq 8.17), the semi-axes of
the compliance ellipsoid. Relative stiffness is its inverse. The directions are
:mod:`sim.effectiveness`' i_R, i_β, i_α; the power effectiveness of the link case is
1/√(relative compliance) in the same direction — "compliance is sort of the antithesis of power
consumption". Only the base radius of ``params`` enters; gravity does not.

Signs: the thesis' T_L = Ka δL counts compression as lengthening, so its eq 8.15 is the negative
of the physical deflection. In Spar's signs (``sim.statics``) a cable stretches by t/Ka under
tension t, and the endpoint moves along the force on it: δx_e = LC (F_s·i_R + f_env)/Ka
(:func:`endpoint_deflection`). This linear model leaves out the stiffening by the spine force
itself that fig 8.4 measures (the thesis puts it down to the cables' nonlinear stiffness).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim.effectiveness import (
    DIRECTIONS,
    FIGURE_8_ANGLES_RAD,
    FIGURE_8_LENGTHS_M,
    PrincipalAxes,
    lc_matrix,
    pose_grid,
    principal_axes,
    spine_frame,
)
from sim.kinematics import FloatArray
from sim.params import RobotParams

__all__ = [
    "ComplianceMap",
    "RelativeCompliance",
    "compliance_map",
    "endpoint_deflection",
    "relative_compliance",
]


@dataclass(frozen=True, kw_only=True)
class RelativeCompliance:
    """Relative endpoint compliance at one pose (eq 8.17), dimensionless."""

    endpoint_m: FloatArray
    """The pose, (3,)."""
    directional: dict[str, float]
    """dᵀ LC d by :data:`~sim.effectiveness.DIRECTIONS` key (the same for ±d)."""
    axes: PrincipalAxes
    """Eigen-decomposition of LC: the compliance ellipsoid's semi-axes are the values."""


@dataclass(frozen=True, kw_only=True)
class ComplianceMap:
    """Relative compliance on a spine length × spine angle grid at one base angle (figs
    8.2–8.3)."""

    spine_length_m: FloatArray
    """(n_length,)."""
    spine_angle_rad: FloatArray
    """(n_angle,)."""
    base_angle_rad: float
    directional: dict[str, FloatArray]
    """dᵀ LC d by direction key, each (n_length, n_angle)."""
    axes: PrincipalAxes
    """Values (n_length, n_angle, 3), vectors (n_length, n_angle, 3, 3)."""


def _directional(lc: FloatArray, frame: dict[str, FloatArray]) -> dict[str, FloatArray]:
    return {k: np.einsum("...i,...ij,...j->...", frame[k], lc, frame[k]) for k in DIRECTIONS}


def relative_compliance(params: RobotParams, endpoint_m: npt.ArrayLike) -> RelativeCompliance:
    """Directional and principal relative compliance at one pose (eq 8.17)."""
    x = np.asarray(endpoint_m, dtype=float)
    if x.shape != (3,):
        raise ValueError(f"one endpoint (3,) expected; got shape {x.shape}")
    lc = lc_matrix(params, x)
    directional = {k: float(v) for k, v in _directional(lc, spine_frame(x)).items()}
    return RelativeCompliance(endpoint_m=x, directional=directional, axes=principal_axes(lc))


def compliance_map(
    params: RobotParams,
    *,
    spine_length_m: npt.ArrayLike = FIGURE_8_LENGTHS_M,
    spine_angle_rad: npt.ArrayLike = FIGURE_8_ANGLES_RAD,
    base_angle_rad: float = 0.0,
) -> ComplianceMap:
    """Relative compliance over spine length × spine angle (figs 8.2–8.3), in one vectorised
    pass; the frame is :class:`~sim.effectiveness.PoseGrid`'s."""
    grid = pose_grid(
        spine_length_m=spine_length_m,
        spine_angle_rad=spine_angle_rad,
        base_angle_rad=base_angle_rad,
    )
    lc = lc_matrix(params, grid.endpoint_m)
    return ComplianceMap(
        spine_length_m=grid.spine_length_m,
        spine_angle_rad=grid.spine_angle_rad,
        base_angle_rad=grid.base_angle_rad,
        directional=_directional(lc, grid.frame),
        axes=principal_axes(lc),
    )


def endpoint_deflection(
    params: RobotParams,
    endpoint_m: npt.ArrayLike,
    external_force_n: npt.ArrayLike,
    *,
    actuator_stiffness_n_m: float,
    spine_force_n: float = 0.0,
) -> FloatArray:
    """Endpoint deflection from the cables' unstretched lengths, eq 8.15 in Spar's signs; m.

    δx_e = LC (F_s·i_R + f_env)/Ka with f_env = ``external_force_n`` (the force the environment
    applies to the endpoint, N) and Ka the stiffness of each actuator, N/m. Linear: for small
    deflections, without the spine force's geometric stiffening. Broadcasts over endpoints.
    """
    if not actuator_stiffness_n_m > 0.0:
        raise ValueError("the actuator stiffness must be positive")
    x = np.asarray(endpoint_m, dtype=float)
    lc = lc_matrix(params, x)
    load = spine_force_n * spine_frame(x)["radial"] + np.asarray(external_force_n, dtype=float)
    result: FloatArray = np.einsum("...ij,...j->...i", lc, load) / actuator_stiffness_n_m
    return result
