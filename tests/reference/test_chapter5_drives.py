"""The drive constants against the figures chapter 5 derives from them (Appendices 5.1, 6.1)."""

from __future__ import annotations

import pytest

from sim.params import RobotParams
from sim.power import winch_constant
from sim.units import INCH_M, LBF_N

pytestmark = pytest.mark.reference


def test_3_amps_is_28_lbf_of_cable_tension(params: RobotParams) -> None:
    """Ch 5 "Servo Amplifiers": "the 3 amps correspond to 28 lbf cable tension" (Kt·Gr/Rw)."""
    assert 3.0 * params.motor.force_constant_n_a / LBF_N == pytest.approx(28.0, rel=0.01)


def test_continuous_torque_at_stall_from_the_thermal_constants(params: RobotParams) -> None:
    """Ch 5: "maximum continuous torque at zero speed of 4 in lbf which translates to 8 lbf
    cable tension." From Appendix 5.1's 17.1 °C/W and 155 °C (with the winding's resistance at
    temperature): 1.04 A, 3.87 in lbf through the 81%-efficient gears. Within 10% (the
    catalogue rounds its curves)."""
    m = params.motor
    torque = m.continuous_current_a * m.torque_constant_n_m_a * m.gear_ratio * m.gear_efficiency
    assert torque / (LBF_N * INCH_M) == pytest.approx(4.0, rel=0.10)
    assert torque / m.winch_radius_m / LBF_N == pytest.approx(8.0, rel=0.10)


def test_winch_constant_of_eq_8_2(params: RobotParams) -> None:
    """Eq 8.2: Kw = Kt·Gr·Ne/(Rw·√R) = 3.49 lbf/√W."""
    assert winch_constant(params) / LBF_N == pytest.approx(3.49, rel=0.005)


def test_stall_current_at_rated_voltage(params: RobotParams) -> None:
    """Appendix 5.1 items 16, 17, 19 (winding #4): 30.3 V across 4.69 Ω is the 6.46 A stall
    current; ch 5: "max stall current of 6.5 amps"."""
    assert 30.3 / params.motor.resistance_ohm == pytest.approx(6.46, rel=0.005)


def test_drum_mass_is_the_reflected_armature(params: RobotParams) -> None:
    """Appendix 6.1 Mmotor = .020 lbf s²/in against Appendix 5.1's armature inertia
    4.17e-6 kg m² reflected through 11.5:1 to the 0.5 in drum (3.42 kg): within 5%, the drum
    and gears making up the rest."""
    m = params.motor
    reflected = 4.17e-6 * m.gear_ratio**2 / m.winch_radius_m**2
    assert m.drum_mass_kg == pytest.approx(reflected, rel=0.05)
    assert m.drum_mass_kg > reflected
