"""How well the model's curves take the shapes the thesis reads off its figures ("linear in
spine length", "quadratic in spine angle"): the fits the reference tests and ``spar report``
both judge by, so the two cannot disagree on a reading."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from sim.kinematics import FloatArray

__all__ = ["at_or_above", "line_r_squared", "log_log_slope"]


def line_r_squared(x: npt.ArrayLike, y: npt.ArrayLike) -> float:
    """R² of the least-squares line through (x, y): 1 for a straight line."""
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    fit = np.polyval(np.polyfit(xs, ys, 1), xs)
    return float(1.0 - np.var(ys - fit) / np.var(ys))


def log_log_slope(x: npt.ArrayLike, y: npt.ArrayLike) -> float:
    """The exponent p of the least-squares power law y ∝ xᵖ (slope in log–log)."""
    return float(
        np.polyfit(np.log(np.asarray(x, dtype=float)), np.log(np.asarray(y, dtype=float)), 1)[0]
    )


def at_or_above(values: FloatArray, low: float) -> npt.NDArray[np.bool_]:
    """The grid values at or above ``low``, allowing for a grid's float rounding (1e-9)."""
    mask: npt.NDArray[np.bool_] = values >= low - 1e-9
    return mask
