"""Exact conversions from the thesis' inch/lbf/lbm units to SI.

The thesis works in inch, lbf, lbm and seconds; presets convert once with these factors and
tests compare in either system explicitly.
"""

from typing import Final

INCH_M: Final = 0.0254
"""One inch in metres (exact by definition)."""
FOOT_M: Final = 12 * INCH_M
"""One foot in metres."""
LBM_KG: Final = 0.45359237
"""One pound-mass in kilograms (exact by definition)."""
STANDARD_GRAVITY_M_S2: Final = 9.80665
"""Standard gravity in m/s² (exact by definition); the weight of 1 lbm is 1 lbf."""
LBF_N: Final = LBM_KG * STANDARD_GRAVITY_M_S2
"""One pound-force in newtons (4.4482216152605 N)."""


def inch(value: float) -> float:
    """Return ``value`` inches in metres."""
    return value * INCH_M


def foot(value: float) -> float:
    """Return ``value`` feet in metres."""
    return value * FOOT_M


def lbm(value: float) -> float:
    """Return ``value`` pounds-mass in kilograms."""
    return value * LBM_KG


def lbf(value: float) -> float:
    """Return ``value`` pounds-force in newtons."""
    return value * LBF_N
