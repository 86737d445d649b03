"""The equivalent serial robot (ch 9, Appendix 9.4, eq 9.15) against Table 9.3 and fig 9.5.

A prediction: the serial robot is built from the parameters calibrated on the parallel robot
(Table 9.2, ``docs/calibration.md``) and never fitted to Table 9.3. The issue's tolerance is
±25%. Four of the six frequencies land inside it; 60 in mode 1 and 80 in mode 2 miss by 30% and
29% (strict xfails below, so a change that moves them shows). Both misses are low, and the
whole table sits 6–30% low. The likely reason: the serial modes are rod-bending modes on the
joint spring Kθ = 1.5·Ka·(R·Rb/L)², so they rest on Kr(R), and the calibrated Kr (the
hardware's overhung rod in series with the soft gimbal mount) is pinned down only through the
parallel robot's modes, whose mode 1 is mostly cable stretch; the thesis does not print its Kr.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sim.flexible import cable_drive_stiffness
from sim.kinematics import jacobian_joint_to_cable
from sim.modes import parallel_modes
from sim.params import RobotParams
from sim.serial import TABLE_9_3_HZ, TABLE_9_3_TOLERANCE, serial_model, serial_modes
from sim.units import inch, lbm

pytestmark = pytest.mark.reference

TABLE = TABLE_9_3_TOLERANCE
LOADED_KG = lbm(2.0)
MISSES = {
    (60.0, 0): "60 in mode 1: 4.36 Hz against 6.2 (−30%), see the module docstring",
    (80.0, 1): "80 in mode 2: 5.49 Hz against 7.7 (−29%), see the module docstring",
}


@pytest.mark.parametrize(
    ("length_in", "mode"),
    [
        pytest.param(
            length,
            mode,
            marks=[pytest.mark.xfail(strict=True, reason=MISSES[(length, mode)])]
            if (length, mode) in MISSES
            else [],
        )
        for length, mode in itertools.product(sorted(TABLE_9_3_HZ), (0, 1))
    ],
)
def test_serial_modes_match_table_9_3(params: RobotParams, length_in: float, mode: int) -> None:
    """Table 9.3, unloaded, ±25%. Model: 60 in 4.36/8.48 Hz, 70 in 3.53/6.69, 80 in 2.92/5.49."""
    modes = serial_modes(params, inch(length_in))
    assert modes[mode].frequency_hz == pytest.approx(TABLE_9_3_HZ[length_in][mode], rel=TABLE)


def test_serial_frequencies_fall_with_spine_length(params: RobotParams) -> None:
    """Table 9.3: both serial modes fall as the spine lengthens (6.2 → 3.1 Hz, 10.0 → 7.7)."""
    by_length = [serial_modes(params, inch(r)) for r in (60.0, 70.0, 80.0)]
    for k in (0, 1):
        freqs = [modes[k].frequency_hz for modes in by_length]
        assert freqs[0] > freqs[1] > freqs[2]


def test_serial_mode_1_moves_every_mass_the_same_way(params: RobotParams) -> None:
    """Fig 9.5 and ch 10: "the serial case always assumes modes where all masses are moving in
    the same direction" — in mode 1 the endpoint swings most (fig 9.5: θ1e 1, θ1 .27–.59) and
    the base the same way; the motor hardly moves behind the loop."""
    for length in (60.0, 70.0, 80.0):
        shape = serial_modes(params, inch(length))[0].shape
        assert shape["theta1e"] == pytest.approx(1.0)
        assert 0.2 < shape["theta1"] < 0.7  # model: 0.56, 0.49, 0.46
        assert abs(shape["theta_m"]) < 0.05


def test_serial_mode_2_swings_endpoint_against_base(params: RobotParams) -> None:
    """Fig 9.5, mode 2: endpoint and base in opposite directions at every length."""
    for length in (60.0, 70.0, 80.0):
        shape = serial_modes(params, inch(length))[1].shape
        assert shape["theta1e"] * shape["theta1"] < 0.0


def test_serial_is_higher_unloaded_and_lower_loaded_than_parallel(params: RobotParams) -> None:
    """Ch 9 after Table 9.3: the serial frequencies "are generally higher than the parallel
    robot for the unloaded case, but are substantially lower than the parallel robot for the
    loaded case" — mode 1, at 60, 70 and 80 in, 2 lbm loaded (model at 70 in: unloaded 3.53
    against 2.59 Hz; loaded 1.52 against 2.18, 30% lower)."""
    for length in (60.0, 70.0, 80.0):
        r = inch(length)
        assert serial_modes(params, r)[0].frequency_hz > parallel_modes(params, r)[0].frequency_hz
        loaded_serial = serial_modes(params, r, load_kg=LOADED_KG)[0].frequency_hz
        loaded_parallel = parallel_modes(params, r, load_kg=LOADED_KG)[0].frequency_hz
        assert loaded_serial < 0.8 * loaded_parallel


def test_joint_stiffness_is_the_cable_stiffness_reflected(params: RobotParams) -> None:
    """Eq 9.15, Kθ = Jcᵀ Ka Jc, with Jc = ∂L/∂θ1 taken from the kinematics (Appendix 3.1) at
    the vertical rather than from the closed form the model uses (to 1e-9)."""
    r = inch(70.0)
    rb = params.geometry.base_radius_m
    jc = jacobian_joint_to_cable(np.array([r, 0.0, np.pi / 2]), rb)[:, 1]
    ka = float(cable_drive_stiffness(params, float(np.hypot(r, rb))))
    model = serial_model(params, r)
    assert model.joint_stiffness_n_m_rad == pytest.approx(float(jc @ jc) * ka, rel=1e-9)
    assert model.stiffness[0, 2] == -model.joint_stiffness_n_m_rad
    assert model.stiffness[2, 2] == pytest.approx(
        model.joint_stiffness_n_m_rad + model.rod_stiffness_n_m_rad
    )
