"""Power consumption (chapter 8, eqs 8.1–8.4) and what the minimum-force active spine saves.

Eq 8.2: a drive holding cable tension T dissipates P = I²R = (T/Kw)², with the overall winch
constant Kw = Kt·Gr·Ne/(Rw·√R) (3.49 lbf/√W for the test robot). Eq 8.3/8.4: the total is the
sum over the cable drives plus the spine's own, Pt = Σ (Ti/Kw)² + Ps.

:func:`power_saving` measures it on the simulated robot: each chapter 7 trajectory is run twice,
once with the 25 lbf passive spine (Ps = 0: the accumulator is charged beforehand) and once with
the active spine tracking the eq 4.5 minimum plus its margin (Ps: the spine motors' winding
losses), and the mean winding loss of all drives is compared (conclusions 5 and 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.params import RobotParams
from sim.robot import RobotSettings, SimulatedRobot
from sim.trajectories import Trajectory
from sim.units import lbm

__all__ = [
    "DESIGN_LOAD_POWER_TOLERANCE",
    "DESIGN_LOAD_POWER_W",
    "DESIGN_LOAD_TRAJECTORY",
    "POWER_SAVING_CASES",
    "TRACKING_ERROR_RATIO_MAX",
    "PowerRun",
    "PowerSaving",
    "power_saving",
    "run_power",
    "winch_constant",
]

# Chapter 8 and conclusions 5 and 6, as tests/reference/test_chapter8_power.py and ``spar
# report`` compare them.

DESIGN_LOAD_POWER_W = 16.0
"""Ch 8: "to move the 1 lbm design load around the test robot cable drives use about 16 watts"."""
DESIGN_LOAD_TRAJECTORY = ("box_slow", lbm(1.0))
"""The run the 16 W is read on: the loaded box at the slow speed (fig 7.10, "LOADED ML=1LBM SLOW
.8 FT/S"), with the passive spine — the thesis gives the figure without its conditions."""
DESIGN_LOAD_POWER_TOLERANCE = 0.25
"""Relative tolerance on the 16 W: a figure given without its conditions."""
POWER_SAVING_CASES = (("circle", 0.0), ("box_slow", lbm(1.0)), ("box_fast", lbm(1.0)))
"""(trajectory, load kg) on which conclusions 5 and 6 are checked: the unloaded circle and the
loaded boxes of chapter 7 (the longer spirals add run time, not cases)."""
TRACKING_ERROR_RATIO_MAX = 1.5
"""Conclusion 5: the active spine tracks "equal" to the passive one, read as an RMS endpoint
error within 1.5× the passive's."""


def winch_constant(params: RobotParams) -> float:
    """Kw of eq 8.2: cable tension per √W of winding loss, N/√W."""
    m = params.motor
    return (
        m.torque_constant_n_m_a
        * m.gear_ratio
        * m.gear_efficiency
        / (m.winch_radius_m * math.sqrt(m.resistance_ohm))
    )


@dataclass(frozen=True, kw_only=True)
class PowerRun:
    """Mean powers over one trajectory run, W."""

    motor_w: float
    """The three cable drives' winding losses (eq 8.2 summed)."""
    spine_w: float
    """The spine drive's winding losses (Ps; 0 for the passive spine)."""
    total_w: float
    mean_spine_force_n: float
    tracking_error_rms_m: float


@dataclass(frozen=True, kw_only=True)
class PowerSaving:
    """The passive spine against the minimum-force active spine on one trajectory."""

    trajectory: str
    load_kg: float
    duration_s: float
    passive: PowerRun
    active_minimum: PowerRun

    @property
    def saving(self) -> float:
        """Fraction of the passive spine's total power the active spine saves."""
        return 1.0 - self.active_minimum.total_w / self.passive.total_w


def run_power(
    params: RobotParams, trajectory: Trajectory, settings: RobotSettings, *, settle_s: float = 1.0
) -> PowerRun:
    """Run ``trajectory`` on a fresh robot and average its powers."""
    robot = SimulatedRobot(params, settings=settings, endpoint_m=trajectory.positions_m[0])
    robot.step(settle_s)
    start = robot.t_s
    motor, spine, force, error = [], [], [], []
    for _ in range(round(trajectory.duration_s / robot.control_period_s)):
        robot.set_endpoint_setpoint(trajectory.position_m(robot.t_s - start))
        robot.step()
        sample = robot.sample()
        motor.append(sample["motor_power_w"])
        spine.append(sample["spine_power_w"])
        force.append(sample["spine_force_n"])
        error.append(sample["endpoint_error_m"])
    motor_w, spine_w = float(np.mean(motor)), float(np.mean(spine))
    return PowerRun(
        motor_w=motor_w,
        spine_w=spine_w,
        total_w=motor_w + spine_w,
        mean_spine_force_n=float(np.mean(force)),
        tracking_error_rms_m=float(np.sqrt(np.mean(np.square(error)))),
    )


def power_saving(
    params: RobotParams, trajectories: list[Trajectory], *, load_kg: float = 0.0
) -> list[PowerSaving]:
    """Passive 25 lbf spine against the minimum-force active spine on each trajectory."""
    passive = RobotSettings(spine_mode="passive", load_kg=load_kg)
    active = RobotSettings(spine_mode="active", spine_reference="minimum", load_kg=load_kg)
    return [
        PowerSaving(
            trajectory=trajectory.name,
            load_kg=load_kg,
            duration_s=trajectory.duration_s,
            passive=run_power(params, trajectory, passive),
            active_minimum=run_power(params, trajectory, active),
        )
        for trajectory in trajectories
    ]
