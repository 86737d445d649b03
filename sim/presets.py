"""Named robots. ``thesis`` is the test robot of the thesis, and the default.

Every constant is converted once from the thesis' inch/lbf/lbm with ``sim.units`` and carries
its source beside it. What the thesis does not state is derived from what it does, by the
small functions below, so that the derivation is code that tests can check.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

import numpy as np

from sim.kinematics import cable_lengths, endpoint_from_spherical
from sim.params import Environment, Geometry, ParameterError, RobotParams, SpineMasses
from sim.units import LBM_KG, STANDARD_GRAVITY_M_S2, foot, inch, lbm

__all__ = [
    "PRESETS",
    "STEEL_DENSITY_KG_M3",
    "SpineMassDerivation",
    "cable_length_max_for_design_workspace",
    "derive_cylinder_and_counterweight",
    "preset",
    "thesis",
]

STEEL_DENSITY_KG_M3: Final = 7850.0
"""Density of carbon steel (0.2836 lbm/in³), a handbook value: the thesis gives the rod's size
and material, not its mass."""


@dataclass(frozen=True, kw_only=True)
class SpineMassDerivation:
    """The cylinder mass and counterweight offset that satisfy the thesis' two statements."""

    cylinder_mass_kg: float
    counterweight_offset_m: float
    balance_spine_length_m: float
    """R at which spine and counterweight balance with no load, m."""
    inertia_increase: float
    """Counterweight inertia over the rest of the spine's, about the pivot, at 60 in."""


def derive_cylinder_and_counterweight(
    *,
    rod_mass_kg: float,
    rod_length_m: float,
    rod_tip_to_endpoint_m: float,
    cylinder_length_m: float,
    cylinder_pivot_offset_m: float,
    counterweight_mass_kg: float,
    balance_spine_length_m: float,
    inertia_spine_length_m: float,
    inertia_increase: float,
) -> SpineMassDerivation:
    """Solve for the cylinder mass Mp and the counterweight offset d below the pivot.

    The thesis states two things about the counterweight Mcw and not the cylinder's mass:

    1. chapter 4 / eq 9.4: spine and counterweight balance with no load at a rod extension of
       20 in: Mr·Lc2(R_bal) + Mp·Lc1 − Mcw·d = 0;
    2. chapter 2, Counterbalance: "the actual inertial increase due to the counterbalance is not
       large, 20% at a spine length of 60 inches": Mcw·d² = 0.20·(I_rod + I_cyl) about the
       pivot, with uniform slender rod and cylinder and a point counterweight.

    Substituting d from (1) into (2) gives a quadratic in Mp, whose positive root is taken.
    """
    mr, mcw = rod_mass_kg, counterweight_mass_kg
    lc1 = 0.5 * cylinder_length_m - cylinder_pivot_offset_m

    def rod_cg(spine_length_m: float) -> float:
        return spine_length_m - rod_tip_to_endpoint_m - 0.5 * rod_length_m

    rod_moment = mr * rod_cg(balance_spine_length_m)
    rod_inertia = mr * (rod_length_m**2 / 12.0 + rod_cg(inertia_spine_length_m) ** 2)
    cyl_inertia_per_kg = cylinder_length_m**2 / 12.0 + lc1**2
    # (rod_moment + lc1·Mp)² / Mcw = k·(rod_inertia + cyl_inertia_per_kg·Mp)
    k = inertia_increase
    a = lc1**2 / mcw
    b = 2.0 * rod_moment * lc1 / mcw - k * cyl_inertia_per_kg
    c = rod_moment**2 / mcw - k * rod_inertia
    roots = np.roots([a, b, c])
    positive = sorted(float(r.real) for r in roots if abs(r.imag) < 1e-12 and r.real > 0.0)
    if not positive:
        raise ParameterError("no positive cylinder mass satisfies both counterweight statements")
    cylinder_mass = positive[0]
    offset = (rod_moment + lc1 * cylinder_mass) / mcw
    return SpineMassDerivation(
        cylinder_mass_kg=cylinder_mass,
        counterweight_offset_m=offset,
        balance_spine_length_m=balance_spine_length_m,
        inertia_increase=inertia_increase,
    )


def cable_length_max_for_design_workspace(
    *,
    base_radius_m: float,
    cable_capacity_m: float,
    design_spine_length_min_m: float,
    design_spine_angle_max_rad: float,
) -> float:
    """The paid-out cable length of a drum that is fully wound at the design workspace's
    shortest cable: the spine at its shortest design length, tilted to the angle limit straight
    toward the tie point (β = βmax, α = 0 for cable I), m."""
    endpoint = endpoint_from_spherical(design_spine_length_min_m, design_spine_angle_max_rad, 0.0)
    shortest = float(cable_lengths(endpoint, base_radius_m)[0])
    return shortest + cable_capacity_m


def thesis() -> RobotParams:
    """The thesis' 3 DOF test robot (chapters 2, 4, 5 and 9; Appendix 3.1). SI units.

    Geometry
        Rb = 12 in (ch 2 guideline 4; ch 5 "Base and Layout": flag blocks at 1 ft radius).
        R ≤ 80 in (ch 11: "a maximum spine length of 80 inches"; Table 9.1). R ≥ 38 in: the rod
        fully retracted, 80 in less the 42 in stroke (ch 5 "Passive Spine and Gimbal").
        β ≤ 60° (ch 11; ch 4 "Results"). 92 in of cable per drum (ch 5 "Winch Drums"), sized
        for a spine of 2 to 8 ft at 60°: fully wound at the shortest cable of that design
        workspace (R = 2 ft, β = 60° toward the tie point: 14.87 in), fully paid out at
        106.87 in; the longest design-workspace cable (R = 8 ft, β = 60° away from the tie
        point) is 106.6 in, so the 92 in are just enough, as chapter 5 says.

    Masses (ch 5 "Passive Spine and Gimbal"; ch 4 "Results")
        Rod: steel, 3/8 in diameter × 46 in → 0.6536 kg (1.441 lbm) at 7850 kg/m³.
        Cylinder: 1 1/8 in × 42 in stroke, "84 inches long fully extended" → a 42 in body;
        pivot 6.5 in up the cylinder, so the body spans −6.5 in to +35.5 in and its centroid
        Lc1 is 14.5 in above the pivot. The rod tip then reaches 35.5 + 42 = 77.5 in (the
        thesis' "6.5 feet"); the 2.5 in to the stated 80 in maximum is taken as the endpoint
        fitting that ties the cables (rod tip to endpoint), so R = 38 in + rod extension.
        Counterbalance 12.5 lbm (ch 4, ch 5) on the lower end of the cylinder. The cylinder's
        mass and the counterweight's offset are not printed; they follow from the balance at
        20 in of rod extension (R = 58 in) and the 20% inertia increase at 60 in (ch 2), see
        :func:`derive_cylinder_and_counterweight`: Mp = 1.21 kg (2.66 lbm, with the gimbal),
        counterweight 6.8 in below the pivot — at the cylinder's lower end (6.5 in), as
        chapter 5 describes it.
        Design load 1 lbm (ch 2 guideline 2).

    Environment
        Standard gravity; the space case is ``environment.gravity_m_s2 = 0``.
    """
    base_radius = inch(12.0)  # ch 2 guideline 4; ch 5 Base and Layout; Appendix 3.1
    stroke = inch(42.0)  # ch 5 Passive Spine and Gimbal: "42 inch stroke"
    spine_length_max = inch(80.0)  # ch 11 conclusions; Table 9.1
    angle_max = math.radians(60.0)  # ch 11 conclusions; ch 4 Results
    cable_capacity = inch(92.0)  # ch 5 Winch Drums: "necessary to store 92 inches of cable"

    rod_diameter = inch(3.0 / 8.0)  # ch 5: "The rod is steel, 3/8 in diameter"
    rod_length = inch(46.0)  # ch 5: "46 inches long"
    rod_mass = STEEL_DENSITY_KG_M3 * math.pi / 4.0 * rod_diameter**2 * rod_length
    cylinder_length = inch(84.0) - stroke  # ch 5: "84 inches long fully extended"
    pivot_offset = inch(6.5)  # ch 5: "pivot at 6.5 inches up the cylinder"
    rod_tip_reach = cylinder_length - pivot_offset + stroke  # 77.5 in, ch 5 "6.5 feet"
    tip_to_endpoint = spine_length_max - rod_tip_reach  # 2.5 in endpoint fitting (derived)
    counterweight = lbm(12.5)  # ch 4 Results; ch 5: "12.5 lb counterbalance"
    derivation = derive_cylinder_and_counterweight(
        rod_mass_kg=rod_mass,
        rod_length_m=rod_length,
        rod_tip_to_endpoint_m=tip_to_endpoint,
        cylinder_length_m=cylinder_length,
        cylinder_pivot_offset_m=pivot_offset,
        counterweight_mass_kg=counterweight,
        # ch 4: "counterbalanced for no load at a 20 inch rod extension"
        balance_spine_length_m=spine_length_max - stroke + inch(20.0),
        # ch 2 Counterbalance: "20% at a spine length of 60 inches"
        inertia_spine_length_m=inch(60.0),
        inertia_increase=0.20,
    )
    return RobotParams(
        name="thesis",
        geometry=Geometry(
            base_radius_m=base_radius,
            spine_length_min_m=spine_length_max - stroke,
            spine_length_max_m=spine_length_max,
            spine_angle_max_rad=angle_max,
            cable_capacity_m=cable_capacity,
            cable_length_max_m=cable_length_max_for_design_workspace(
                base_radius_m=base_radius,
                cable_capacity_m=cable_capacity,
                design_spine_length_min_m=foot(2.0),  # ch 5 Winch Drums: "2 to 8 ft"
                design_spine_angle_max_rad=angle_max,
            ),
        ),
        masses=SpineMasses(
            rod_mass_kg=rod_mass,
            rod_length_m=rod_length,
            rod_tip_to_endpoint_m=tip_to_endpoint,
            cylinder_mass_kg=derivation.cylinder_mass_kg,
            cylinder_length_m=cylinder_length,
            cylinder_pivot_offset_m=pivot_offset,
            counterweight_mass_kg=counterweight,
            counterweight_offset_m=derivation.counterweight_offset_m,
            design_load_kg=LBM_KG * 1.0,  # ch 2 guideline 2: "1 lbm inertial design load"
        ),
        environment=Environment(gravity_m_s2=STANDARD_GRAVITY_M_S2),
    )


PRESETS: Final[dict[str, Callable[[], RobotParams]]] = {"thesis": thesis}
"""Preset constructors by name."""


def preset(name: str) -> RobotParams:
    """The preset called ``name``; raises :class:`ParameterError` for an unknown name."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ParameterError(
            f"unknown preset {name!r}: available {', '.join(sorted(PRESETS))}"
        ) from None
