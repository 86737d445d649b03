"""Statics over the workspace: the worst cable tension and spine force on a grid of spine length
and spine angle, as in the thesis' figs 4.2–4.6 (chapter 4, "Results").

At each (R, β) the base angle α is swept around the full circle and the worst case kept: the
largest tension in any cable and the largest minimum spine force (eq 4.5). With no spine force
given, each pose's tensions are taken at its own minimum spine force (the thesis' "minimum
spine force cases"); with one given (a passive spine), at that force, and ``taut`` says whether
it holds every cable taut at every α.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim.kinematics import FloatArray, endpoint_from_spherical
from sim.params import RobotParams
from sim.statics import LoadCase, cable_tensions, min_spine_force
from sim.units import foot, inch, lbf

__all__ = [
    "BALANCE_ROD_EXTENSION_M",
    "BALANCE_TENSION_MAX_N",
    "BASE_ANGLE_SAMPLES",
    "COUNTERBALANCE_SPINE_FORCE_REDUCTION_N",
    "COUNTERBALANCE_TENSION_REDUCTION_N",
    "DESIGN_SPINE_FORCE_N",
    "DESIGN_TENSION_N",
    "FIGURE_4_ANGLES_RAD",
    "FIGURE_4_LENGTHS_M",
    "LOADED_DESIGN_REACH_M",
    "PASSIVE_LOADED_REACH_M",
    "PASSIVE_SPINE_FORCE_N",
    "PRELIMINARY_MIN_SPINE_FORCE_N",
    "PRELIMINARY_SPINE_ANGLE_RAD",
    "PRELIMINARY_SPINE_LENGTH_RB",
    "PRELIMINARY_TENSION_N",
    "READ_OFF_PLOT",
    "ZERO_G_FROM_LENGTH_M",
    "ZERO_G_MAX_TENSION_N",
    "StaticsMap",
    "spine_force_reach_m",
    "statics_map",
]

BASE_ANGLE_SAMPLES = 120
"""Base angles per circle (3° apart, so the tie-point directions and their opposites are on the
grid); tensions vary smoothly with α, so the worst case is found to well under 1%."""

# The thesis' chapter 4 "Results" (figs 4.2–4.6) and chapter 2 "Counterbalance", as the reference
# tests (tests/reference/test_chapter4_statics.py) and ``spar report`` compare them.

READ_OFF_PLOT = 0.25
"""Relative tolerance on a value read off one of the thesis' plots (figs 4.2–4.6)."""
FIGURE_4_LENGTHS_M = tuple(float(v) for v in np.linspace(foot(2.0), foot(8.0), 25))
"""Figs 4.2–4.6: spine lengths 2–8 ft ("spine lengths to 8 feet"), every 3 in."""
FIGURE_4_ANGLES_RAD = tuple(math.radians(float(d)) for d in range(0, 61, 5))
"""Figs 4.2–4.6: "spine angles up to 60 degrees", every 5°."""
BALANCE_ROD_EXTENSION_M = inch(20.0)
"""Ch 4 "Results": "The spine is counterbalanced for no load at a 20 inch rod extension"."""
BALANCE_TENSION_MAX_N = lbf(1.0)
"""Item 1's minimum at the balance length, read as a tension close to zero: under 1 lbf."""
COUNTERBALANCE_TENSION_REDUCTION_N = {"loaded": lbf(15.0), "unloaded": lbf(30.0)}
"""Item 2: "For the minimum spine force cases at a spine angle of 60 degrees the tension
reductions are approximately 15 lbf loaded and 30 lbf unloaded" (read at 8 ft)."""
COUNTERBALANCE_SPINE_FORCE_REDUCTION_N = lbf(25.0)
"""Item 3: "For both the loaded and unloaded case the difference is about 25 lbf"."""
PASSIVE_SPINE_FORCE_N = lbf(25.0)
"""Item 4: "A constant passive spine force of 25 lb will work over the entire work space for the
unloaded case ..."."""
PASSIVE_LOADED_REACH_M = foot(5.0)
"""Item 4: "... and over all but extensions over 5 feet at 60 deg spine angle for the loaded
case"."""
DESIGN_TENSION_N = {"unloaded": lbf(10.0), "loaded": lbf(15.0)}
"""Item 5: "The design cable tension will be 10 lb for the unloaded case and 15 lb for the loaded
case"."""
DESIGN_SPINE_FORCE_N = lbf(30.0)
"""Item 5: "The design spine force is 30 lbf"."""
LOADED_DESIGN_REACH_M = foot(6.0)
"""Item 5's loaded figures are read over the workspace item 4 leaves the loaded robot: out to
6 ft (the grid length past item 4's crossing at 60°). A reading, not a thesis number."""
ZERO_G_MAX_TENSION_N = lbf(10.0)
"""Item 6 (fig 4.6): "For a spine force of 25 lbf and spine lengths above 3 feet the maximum
tensions are below 10 lbf for all spine angles"."""
ZERO_G_FROM_LENGTH_M = foot(3.0)
"""Item 6: "... spine lengths above 3 feet"."""
PRELIMINARY_SPINE_LENGTH_RB = 8.0
"""Ch 2 "Counterbalance": "a massless spine of normalized length 8" (in base radii) ..."""
PRELIMINARY_SPINE_ANGLE_RAD = math.radians(60.0)
"""... "at 60 degrees spine angle"."""
PRELIMINARY_MIN_SPINE_FORCE_N = {1.0: lbf(30.0), 2.0: lbf(60.0)}
"""Ch 2, by endpoint mass in lbm: the 1 lbm design load needs "a minimum spine force of 30 lbf";
with "1 lbm at the endpoint" more, "60 lbf spine force"."""
PRELIMINARY_TENSION_N = {1.0: lbf(10.0), 2.0: lbf(20.0)}
"""Ch 2, the same two cases: "maximum cable tension of 10 lbf" and "20 lbf cable tension"."""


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


def spine_force_reach_m(
    params: RobotParams,
    case: LoadCase,
    spine_force_n: float,
    *,
    spine_angle_rad: float,
    low_m: float,
    high_m: float,
    base_angle_samples: int = BASE_ANGLE_SAMPLES,
) -> float | None:
    """The spine length in [low, high] at which the eq 4.5 minimum spine force, worst over the
    base angle at ``spine_angle_rad``, reaches ``spine_force_n`` — how far a constant spine
    force holds every cable taut (ch 4 item 4); None when it does not cross in the range."""
    from scipy.optimize import brentq

    alphas = np.linspace(0.0, 2.0 * math.pi, base_angle_samples, endpoint=False)

    def excess(length_m: float) -> float:
        x = endpoint_from_spherical(length_m, spine_angle_rad, alphas)
        return float(min_spine_force(params, x, case).max()) - spine_force_n

    if excess(low_m) * excess(high_m) > 0.0:
        return None
    return float(brentq(excess, low_m, high_m))
