"""Statics over the workspace: the worst cable tension and spine force on a grid of spine length
and spine angle, as in the thesis' figs 4.2–4.6 (chapter 4, "Results").

At each (R, β) the base angle α is swept around the full circle and the worst case kept: the
largest tension in any cable and the largest minimum spine force (eq 4.5). With no spine force
given, each pose's tensions are taken at its own minimum spine force (the thesis' "minimum
spine force cases"); with one given (a passive spine), at that force, and ``taut`` says whether
it holds every cable taut at every α.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim.kinematics import FloatArray, endpoint_from_spherical
from sim.params import RobotParams
from sim.statics import LoadCase, cable_tensions, min_spine_force

__all__ = ["BASE_ANGLE_SAMPLES", "StaticsMap", "statics_map"]

BASE_ANGLE_SAMPLES = 120
"""Base angles per circle (3° apart, so the tie-point directions and their opposites are on the
grid); tensions vary smoothly with α, so the worst case is found to well under 1%."""


@dataclass(frozen=True, kw_only=True)
class StaticsMap:
    """Worst-case statics on a spine length × spine angle grid."""

    spine_length_m: FloatArray
    """Grid spine lengths, shape (n_length,)."""
    spine_angle_rad: FloatArray
    """Grid spine angles, shape (n_angle,)."""
    max_tension_n: FloatArray
    """Largest cable tension over α and the three cables, shape (n_length, n_angle)."""
    min_spine_force_n: FloatArray
    """Largest eq 4.5 minimum spine force over α, shape (n_length, n_angle)."""
    spine_force_n: float | None
    """The fixed spine force the tensions are for, or None for each pose's minimum."""
    taut: npt.NDArray[np.bool_] | None
    """With a fixed spine force: whether every cable is taut at every α."""


def statics_map(
    params: RobotParams,
    case: LoadCase,
    *,
    spine_length_m: npt.ArrayLike,
    spine_angle_rad: npt.ArrayLike,
    spine_force_n: float | None = None,
    base_angle_samples: int = BASE_ANGLE_SAMPLES,
) -> StaticsMap:
    """Sweep the statics over the grid; see the module docstring."""
    lengths = np.asarray(spine_length_m, dtype=float)
    angles = np.asarray(spine_angle_rad, dtype=float)
    alphas = np.linspace(0.0, 2.0 * np.pi, base_angle_samples, endpoint=False)
    r, beta, alpha = np.meshgrid(lengths, angles, alphas, indexing="ij")
    x = endpoint_from_spherical(r, beta, alpha)
    fs_min = min_spine_force(params, x, case)
    force = fs_min if spine_force_n is None else np.full_like(fs_min, spine_force_n)
    tensions = cable_tensions(params, x, force, case)
    taut = None
    if spine_force_n is not None:
        scale = 1.0 + np.abs(tensions).max(axis=(-1, -2))
        taut = np.all(tensions >= -1e-9 * scale[..., np.newaxis, np.newaxis], axis=(-1, -2))
    return StaticsMap(
        spine_length_m=lengths,
        spine_angle_rad=angles,
        max_tension_n=tensions.max(axis=(-1, -2)),
        min_spine_force_n=fs_min.max(axis=-1),
        spine_force_n=spine_force_n,
        taut=taut,
    )
