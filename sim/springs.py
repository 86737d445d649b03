"""The two springs of the flexible model as functions of spine geometry (chapter 9).

One definition, numba-compiled, serves both the linear analysis (``sim.flexible``) and the
nonlinear plant (``sim.plant``); ``sim.flexible``'s module docstring gives the physics.
"""

from __future__ import annotations

from numba import njit

__all__ = ["MIN_SUPPORT_M", "cable_drive_stiffness", "rod_bending_stiffness"]

MIN_SUPPORT_M = 0.01
"""Shortest rod length kept between gland and piston (the piston's own width), m."""


@njit(cache=True)
def cable_drive_stiffness(
    cable_length_m: float, lead_m: float, axial_stiffness_n: float, drive_stiffness_n_m: float
) -> float:
    """Ka: the cable's E·A over tie-point length plus lead, in series with the drive, N/m."""
    return 1.0 / ((cable_length_m + lead_m) / axial_stiffness_n + 1.0 / drive_stiffness_n_m)


@njit(cache=True)
def rod_bending_stiffness(
    spine_length_m: float,
    cylinder_top_m: float,
    rod_length_m: float,
    rod_tip_offset_m: float,
    rod_ei_n_m2: float,
    cylinder_ei_n_m2: float,
) -> float:
    """Kr: moment about the pivot per radian of endpoint-over-base angle, N·m/rad.

    R² over the endpoint's lateral compliance: the rod overhung on gland and piston,
    l²(l + s)/(3 EI), in series with the cylinder's bending, (a³/3 + a²l + a l²)/EI_c.
    """
    a = cylinder_top_m
    out = max(spine_length_m - a, 0.0)
    inside = max(rod_length_m - (spine_length_m - rod_tip_offset_m - a), MIN_SUPPORT_M)
    rod = out * out * (out + inside) / (3.0 * rod_ei_n_m2)
    cylinder = (a * a * a / 3.0 + a * a * out + a * out * out) / cylinder_ei_n_m2
    return spine_length_m * spine_length_m / (rod + cylinder)
