"""Calibration of the structure's two unstated stiffnesses to the thesis' modes (chapter 10,
"Data Match").

The drive compliance (flag blocks, drums, tracking springs) and the cylinder's bending stiffness
are the two structural numbers the thesis neither prints nor lets one derive from the hardware.
They are fitted, in log space, to the six analytic modal frequencies of Table 9.2 (60, 70 and
80 in, unloaded) together with the mode-1 shape the thesis reports ("In the lowest modes there
are nodes at the endpoint and the pivot", chapter 9): the endpoint's angle at most a third of
the base's. Everything else — and the variation of Ka and Kr with spine length — comes from the
hardware. The fit is deterministic; ``tests/reference`` checks that re-running it reproduces
the preset's values.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from sim.modes import parallel_modes
from sim.params import RobotParams
from sim.units import inch

__all__ = [
    "MODE1_AXIAL_SHARE_MAX",
    "MODE1_ENDPOINT_SHARE",
    "NODE_SHARE_MAX",
    "TABLE_9_1_HZ",
    "TABLE_9_1_TOLERANCE",
    "TABLE_9_2_HZ",
    "TABLE_9_2_TOLERANCE",
    "StructureFit",
    "fit_structure",
]

TABLE_9_2_HZ = {60.0: (3.2, 10.0), 70.0: (2.7, 9.5), 80.0: (2.4, 7.3)}
"""Table 9.2, analytic parallel modal frequencies (spine length in → mode 1, mode 2 Hz)."""
TABLE_9_2_TOLERANCE = 0.15
"""Relative tolerance on Table 9.2 (the issue's ±15%)."""
TABLE_9_1_HZ = {60.0: (4.4, 16.6), 70.0: (3.4, 11.6), 80.0: (2.6, 7.1)}
"""Table 9.1, experimental parallel modal frequencies."""
TABLE_9_1_TOLERANCE = 0.25
"""Relative tolerance on Table 9.1 against an analytic model. Ch 9: the analytic modes (Table
9.2) and "the measured modes of table 9.1 show a good correlation especially for the a spine
length of 80 inches"; Table 9.2 is within 21% of Table 9.1 at 70 and 80 in and 27–40% below it
at 60 in, so ±25% is where the thesis' own "good correlation" lies."""

MODE1_ENDPOINT_SHARE = 1.0 / 3.0
"""Largest |θ1e/θ1| in mode 1 counted as "a node at the endpoint" at 70 in (the fit's bound)."""
NODE_SHARE_MAX = 0.5
"""Largest θ1e/θ1 in mode 1 that still reads as the endpoint "near a node" (fig 9.4) at the
lengths the fit does not bound."""
MODE1_AXIAL_SHARE_MAX = 0.01
"""Largest spine-length amplitude |R| in mode 1 (shapes scaled to a largest component of 1): the
cables hold the endpoint, so the spine hardly changes length."""

_SHAPE_WEIGHT = 10.0
"""The shape is a bound, not a target: a large weight makes the fit keep it."""


@dataclass(frozen=True, kw_only=True)
class StructureFit:
    drive_stiffness_n_m: float
    cylinder_bending_stiffness_n_m2: float
    frequency_ratios: dict[float, tuple[float, float]]
    """Model over Table 9.2 for each spine length (in)."""
    mode1_endpoint_share: float
    """|θ1e/θ1| of mode 1 at 70 in."""


def _with_structure(params: RobotParams, drive: float, cylinder: float) -> RobotParams:
    structure = dataclasses.replace(
        params.structure, drive_stiffness_n_m=drive, cylinder_bending_stiffness_n_m2=cylinder
    )
    return dataclasses.replace(params, structure=structure)


def _residuals(x: np.ndarray, params: RobotParams) -> list[float]:
    trial = _with_structure(params, math.exp(x[0]), math.exp(x[1]))
    residuals = []
    for length_in, (f1, f2) in TABLE_9_2_HZ.items():
        modes = parallel_modes(trial, inch(length_in))
        residuals += [math.log(modes[0].frequency_hz / f1), math.log(modes[1].frequency_hz / f2)]
    shape = parallel_modes(trial, inch(70.0))[0].shape
    share = abs(shape["theta1e"] / shape["theta1"])
    residuals.append(_SHAPE_WEIGHT * math.log(max(share / MODE1_ENDPOINT_SHARE, 1.0)))
    return residuals


def fit_structure(params: RobotParams) -> StructureFit:
    """Fit the two stiffnesses of ``params.structure``; every other field is left as it is."""
    start = np.log(
        [params.structure.drive_stiffness_n_m, params.structure.cylinder_bending_stiffness_n_m2]
    )
    solution = least_squares(_residuals, start, args=(params,), x_scale=1.0, xtol=1e-10)
    drive, cylinder = (float(v) for v in np.exp(solution.x))
    fitted = _with_structure(params, drive, cylinder)
    ratios = {}
    for length_in, (f1, f2) in TABLE_9_2_HZ.items():
        modes = parallel_modes(fitted, inch(length_in))
        ratios[length_in] = (modes[0].frequency_hz / f1, modes[1].frequency_hz / f2)
    shape = parallel_modes(fitted, inch(70.0))[0].shape
    return StructureFit(
        drive_stiffness_n_m=drive,
        cylinder_bending_stiffness_n_m2=cylinder,
        frequency_ratios=ratios,
        mode1_endpoint_share=abs(shape["theta1e"] / shape["theta1"]),
    )
