"""The thesis preset: each stated constant converted right, each derived one meeting the
statements it was derived from (chapters 2, 4 and 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.kinematics import cable_lengths, endpoint_from_spherical
from sim.params import RobotParams
from sim.units import FOOT_M, INCH_M, LBF_N, LBM_KG, foot, inch, lbm

pytestmark = pytest.mark.reference


def test_unit_conversions_are_the_exact_definitions() -> None:
    assert INCH_M == 0.0254
    assert pytest.approx(0.3048, rel=1e-15) == FOOT_M
    assert LBM_KG == 0.45359237
    assert pytest.approx(4.4482216152605, rel=1e-13) == LBF_N


def test_stated_geometry(params: RobotParams) -> None:
    """Rb = 1 ft (ch 2, ch 5 "Base and Layout"); R ≤ 80 in and β ≤ 60° (ch 11); 92 in of
    cable (ch 5 "Winch Drums"); R ≥ 80 − 42 in stroke (ch 5 "Passive Spine and Gimbal")."""
    geo = params.geometry
    assert geo.base_radius_m == pytest.approx(inch(12.0), rel=1e-15)
    assert geo.spine_length_max_m == pytest.approx(inch(80.0), rel=1e-15)
    assert geo.spine_length_min_m == pytest.approx(inch(38.0), rel=1e-15)
    assert geo.spine_angle_max_rad == pytest.approx(math.radians(60.0), rel=1e-15)
    assert geo.cable_capacity_m == pytest.approx(inch(92.0), rel=1e-15)


def test_92_inches_of_cable_cover_the_2_to_8_ft_design_workspace(params: RobotParams) -> None:
    """Ch 5 "Winch Drums": "For a spine length capability of 2 to 8 ft and a spine angle
    capability of 60 degrees it is necessary to store 92 inches of cable." The longest cable
    (8 ft, 60°, away from the tie point) less the shortest (2 ft, 60°, toward it) is 91.7 in;
    stated 92 in, so within 0.5% (the thesis rounds up to whole inches)."""
    rb = params.geometry.base_radius_m
    alphas = np.linspace(0.0, 2.0 * math.pi, 721)
    longest = cable_lengths(endpoint_from_spherical(foot(8.0), math.radians(60.0), alphas), rb)
    shortest = cable_lengths(endpoint_from_spherical(foot(2.0), math.radians(60.0), alphas), rb)
    needed = float(longest.max() - shortest.min())
    assert needed == pytest.approx(inch(92.0), rel=0.005)
    assert needed <= params.geometry.cable_capacity_m
    # the drum is wound full at that shortest cable
    assert params.geometry.cable_length_min_m == pytest.approx(float(shortest.min()), rel=1e-9)


def test_rod_mass_from_its_size_and_steel(params: RobotParams) -> None:
    """3/8 in × 46 in steel rod (ch 5): 5.08 in³ at 0.2836 lbm/in³ = 1.441 lbm."""
    assert params.masses.rod_mass_kg == pytest.approx(lbm(1.441), rel=1e-3)
    assert params.masses.rod_length_m == pytest.approx(inch(46.0), rel=1e-15)


def test_counterweight_balances_spine_at_20_in_of_rod_extension(params: RobotParams) -> None:
    """Ch 4 "Results" and eq 9.4: "counterbalanced for no load at a 20 inch rod extension using
    a 12.5 lb weight" — Mp·Lc1 + Mr·Lc2 − Mcw·d = 0 at R = 38 + 20 = 58 in."""
    m = params.masses
    assert m.counterweight_mass_kg == pytest.approx(lbm(12.5), rel=1e-15)
    r_balance = params.geometry.spine_length_min_m + inch(20.0)
    moment = (
        m.rod_mass_kg * m.rod_cg_m(r_balance)
        + m.cylinder_mass_kg * m.cylinder_cg_m
        - m.counterweight_mass_kg * m.counterweight_offset_m
    )
    assert moment == pytest.approx(0.0, abs=1e-12)


def test_counterweight_adds_20_percent_inertia_at_60_in(params: RobotParams) -> None:
    """Ch 2 "Counterbalance": "The actual inertial increase due to the counterbalance is not
    large, 20% at a spine length of 60 inches." (slender rod and cylinder, point weight)."""
    m = params.masses
    r = inch(60.0)
    rod = m.rod_mass_kg * (m.rod_length_m**2 / 12.0 + m.rod_cg_m(r) ** 2)
    cylinder = m.cylinder_mass_kg * (m.cylinder_length_m**2 / 12.0 + m.cylinder_cg_m**2)
    counterweight = m.counterweight_mass_kg * m.counterweight_offset_m**2
    assert counterweight / (rod + cylinder) == pytest.approx(0.20, rel=1e-9)


def test_derived_counterweight_sits_at_the_cylinders_lower_end(params: RobotParams) -> None:
    """Ch 5: "a 12.5 lb counterbalance on the lower end of the cylinder below the pivot" — the
    cylinder ends 6.5 in below the pivot; the derived weight centre is 6.84 in below it. A check
    the derivation did not use: within 1 in (the weight's own half-length is about that)."""
    m = params.masses
    assert m.counterweight_offset_m == pytest.approx(m.cylinder_pivot_offset_m, abs=inch(1.0))
    assert m.cylinder_mass_kg == pytest.approx(lbm(2.66), rel=0.01)
