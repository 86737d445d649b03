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
from sim.params import (
    Amplifier,
    CableControl,
    Environment,
    Friction,
    Geometry,
    Motor,
    ParameterError,
    RobotParams,
    Spine,
    SpineMasses,
    Structure,
)
from sim.units import INCH_M, LBF_N, LBM_KG, STANDARD_GRAVITY_M_S2, foot, inch, lbf, lbm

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


_CALIBRATED_DRIVE_STIFFNESS_N_M: Final = 46158.4  # 263.6 lbf/in
_CALIBRATED_CYLINDER_EI_N_M2: Final = 541.97
_CALIBRATED_CABLE_DAMPING_S: Final = 0.004
_CALIBRATED_ROD_DAMPING_S: Final = 0.008
_ACTIVE_FORCE_GAIN_A_N: Final = 0.1834
_ACTIVE_TACH_GAIN_A_S_M: Final = 25.16


def _pittman_gm9434_winding_4() -> Motor:
    """Pittman GM9434, winding #4, 11.5:1 gearbox, 1 in drum (Appendix 5.1, ch 5, App. 6.1)."""
    return Motor(
        torque_constant_n_m_a=45.9e-3,  # Appendix 5.1 item 18a (6.50 oz-in/A = .406 in lbf/A)
        back_emf_v_s_rad=0.0459,  # Appendix 5.1 item 20
        resistance_ohm=4.69,  # Appendix 5.1 item 19
        gear_ratio=11.5,  # ch 5 Motors; Appendix 6.1 Gr
        gear_efficiency=0.81,  # Appendix 5.1 torque ratings; eq 8.1 Ne
        winch_radius_m=inch(0.5),  # ch 5 Winch Drums: 1 in diameter; Appendix 6.1 Rw
        drum_mass_kg=0.020 * LBF_N / INCH_M,  # Appendix 6.1 Mmotor = .020 lbf s²/in
        # (armature 4.17e-6 kg m², item 10a, × Gr²/Rw² = 3.42 kg; the drum adds the rest)
        viscous_damping_n_s_m=0.13 * LBF_N / INCH_M,  # Appendix 6.1 Beq = .13 lbf s/in
        thermal_resistance_c_w=17.1,  # Appendix 5.1 item 14
        thermal_time_constant_s=12.0 * 60.0,  # Appendix 5.1 item 13: 12.0 min
        winding_temp_max_c=155.0,  # Appendix 5.1 item 15
        winding_temp_fault_margin_c=10.0,  # not in the thesis: trip 10 °C short of the maximum
        ambient_temp_c=25.0,  # not in the thesis: a laboratory
        copper_temp_coefficient_1_c=0.00393,  # copper (handbook): winding resistance vs °C
    )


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
        motor=_pittman_gm9434_winding_4(),
        amplifier=Amplifier(
            transconductance_a_v=1.2,  # ch 5 Servo Amplifiers: "1.2 amps/volts"; Appendix 6.1 Ksa
            supply_voltage_v=30.0,  # ch 5: Aerotech 3010 "rated at ±30 volts"
            peak_current_a=10.0,  # ch 5: "±10 amps peak"
            continuous_current_a=3.0,  # ch 5: "±3 amps continuous" (28 lbf of cable tension)
            # Not in the thesis: the time over which the amplifier's RMS current is judged
            # against its continuous rating (a typical linear-amplifier I²t window).
            foldback_time_constant_s=2.0,
        ),
        friction=Friction(
            cable_static_n=lbf(3.2),  # Table 4.1, "motor alone ±3.2 lbf"
            # Not in the thesis as a number: ch 6 "The static friction force decreases as the
            # arm starts to move"; sliding friction taken as 3/4 of breakaway.
            cable_sliding_n=0.75 * lbf(3.2),
            spine_static_n=lbf(1.5),  # Table 4.1, "spine alone ±1.5 lbf"
            spine_sliding_n=0.75 * lbf(1.5),
            stick_speed_m_s=1.0e-4,  # 0.1 mm/s: far below any commanded motion
        ),
        control=CableControl(
            position_amplifier_gain=1000.0,  # Appendix 6.1 K02 (the "open loop gain 1000")
            rate_amplifier_gain=446.0,  # Appendix 6.1 K03
            position_sensor_v_m=0.297 / INCH_M,  # Appendix 6.1 Klv = .297 V/in
            tachometer_v_s_m=0.016 / INCH_M,  # Appendix 6.1 Kv = .016 V/(in/s)
            equivalent_mass_kg=0.094 * LBF_N / INCH_M,  # Appendix 6.1 Meq = .094 lbf s²/in
            prefilter_rad_s=6.2,  # ch 6: "single pole filter at 6.2 r/s (1hz)"
        ),
        spine=Spine(
            passive_force_n=lbf(25.0),  # ch 4, ch 7: the 25 lbf passive spine
            passive_reference_extension_m=inch(20.0),  # Table 4.1 operating point
            passive_force_change=0.04,  # ch 5: "pressure difference ... between full extend
            # and retract is 4%"
            stroke_m=stroke,
            # Not in the thesis as a limit: ch 5 puts the rod's Euler buckling load at 40 lbf at
            # full extension; the active spine's force reference stops 5 lbf short of it.
            active_force_max_n=lbf(35.0),
            active_drum_mass_kg=2.0 * 0.020 * LBF_N / INCH_M,  # ch 5: two drive motors on one
            # drum, each Appendix 6.1 Mmotor = .020 lbf s²/in
            # Not in the thesis: the spine cable's stiffness and the force loop's two gains.
            # Calibrated on the nonlinear plant at 70 in (docs/calibration.md) to the three
            # things the thesis measured of this loop: fig 7.6's 15 lbf force step (0–100% rise
            # ≈ .02 s, ≈ 5% overshoot) and figs 7.4/7.5's 25 lbf held within ±16% (±4 lbf)
            # during a Ze step, where the tachometer fights the slewing spine.
            active_cable_stiffness_n_m=59030.0,
            active_force_gain=_ACTIVE_FORCE_GAIN_A_N,
            active_tachometer_gain_a_s_m=_ACTIVE_TACH_GAIN_A_S_M,
            # Not in the thesis: the minimum-force reference's margin over eq 4.5. The smallest
            # whole-lbf margin with which the fast 4 × 4 × 2 ft box (2 ft/s), unloaded and with
            # the 1 lbm load, tracks within 1.2× the RMS error of the 25 lbf passive spine
            # (sim.power; 5 lbf suffices unloaded, the load needs 7).
            min_force_margin_n=lbf(7.0),
        ),
        structure=Structure(
            rod_youngs_modulus_pa=200.0e9,  # steel (handbook); ch 5: "The rod is steel"
            rod_diameter_m=rod_diameter,
            endpoint_rod_fraction=0.23,  # Appendix 9.2: "load and 23% of the rod mass"
            # ch 5 Cable: 1/32 in 7×7 stainless aircraft cable. Handbook: metallic area 48% of
            # the circle (3.68e-4 in²), strand modulus 12e6 psi: EA = 4420 lbf.
            cable_axial_stiffness_n=lbf(4420.0),
            cable_lead_m=foot(1.0),  # ch 5 Base and Layout: winches "about a foot" from blocks
            # Calibrated (sim.calibration, docs/calibration.md), as ch 10 "Data Match" did:
            # fitted to Table 9.2's six modal frequencies; Ka and Kr then vary with R by the
            # physics alone.
            drive_stiffness_n_m=_CALIBRATED_DRIVE_STIFFNESS_N_M,
            cylinder_bending_stiffness_n_m2=_CALIBRATED_CYLINDER_EI_N_M2,
            cable_damping_time_s=_CALIBRATED_CABLE_DAMPING_S,
            rod_damping_time_s=_CALIBRATED_ROD_DAMPING_S,
        ),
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
