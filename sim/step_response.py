"""Step responses of the simulated robot (chapters 7 and 10, "Measurement Definitions").

A step starts from rest with the spine vertical at length R and commands, through the
prefilter, the endpoint position whose cable L1 is 1 in shorter (axis ``x``: the Xe step of
figs 7.2/7.3, a tilt toward tie point I) or whose spine is 1 in longer (axis ``z``: the Ze step
of figs 7.4/7.5). The metrics:

- ``rise_time_60_s``: when the moved cable first covers 60% of its commanded change (ch 7);
- ``cable_overshoot``: the cable's largest excursion past its command, over the change;
- ``endpoint_magnitude`` / ``base_magnitude``: the first oscillation of θ1e / θ1 past the
  commanded spine angle, over the step in spine angle (ch 10 "Measurement Definitions");
- ``spine_force_deviation``: the spine force's largest departure from its value before the
  step, over that value (figs 7.4–7.7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from sim.kinematics import FloatArray, cable_lengths
from sim.params import RobotParams
from sim.robot import RobotSettings, SimulatedRobot
from sim.units import inch

__all__ = ["StepResponse", "step_response"]

Axis = Literal["x", "z"]
CABLE_STEP_M = inch(1.0)
"""The nominal step of chapter 10: 1 in of cable."""


@dataclass(frozen=True, kw_only=True)
class StepResponse:
    """Time series and metrics of one step."""

    axis: Axis
    spine_length_m: float
    t_s: FloatArray
    cable_length_m: FloatArray
    """The moved cable (L1 for x, all three move alike for z)."""
    cable_command_m: FloatArray
    theta1_rad: FloatArray
    theta1e_rad: FloatArray
    spine_length_series_m: FloatArray
    spine_force_n: FloatArray
    motor_current_a: FloatArray
    rise_time_60_s: float
    cable_overshoot: float
    endpoint_magnitude: float
    base_magnitude: float
    spine_force_deviation: float
    current_limited: bool
    """Whether any drive's current limit or supply voltage cut its current during the step."""


def step_response(
    params: RobotParams,
    *,
    axis: Axis = "x",
    spine_length_m: float,
    settings: RobotSettings | None = None,
    duration_s: float = 2.0,
    settle_s: float = 0.5,
) -> StepResponse:
    """Simulate one step on the nonlinear plant and measure it."""
    robot = SimulatedRobot(params, settings=settings, endpoint_m=[0.0, 0.0, spine_length_m])
    robot.step(settle_s)
    before = robot.sample()
    r, rb = spine_length_m, params.geometry.base_radius_m
    if axis == "x":
        # ∂L1/∂θ1 = −R·Rb/L at the vertical (Appendix 3.1)
        angle = CABLE_STEP_M * math.hypot(r, rb) / (r * rb)
        target = np.array([r * math.sin(angle), 0.0, r * math.cos(angle)])
    else:
        length = math.hypot(r, rb) + CABLE_STEP_M  # ∂L/∂R = R/L: a 1 in longer cable
        angle = 0.0
        target = np.array([0.0, 0.0, math.sqrt(length**2 - rb**2)])
    robot.set_endpoint_setpoint(target)
    samples = []
    for _ in range(round(duration_s / robot.control_period_s)):
        robot.step()
        samples.append(robot.sample())
    t = np.array([s["t_s"] for s in samples]) - before["t_s"]
    cable = np.array([s["cable_length_m"][0] for s in samples])
    command = np.array([s["cable_length_cmd_m"][0] for s in samples])
    start = before["cable_length_m"][0]
    final_command = float(cable_lengths(target, rb)[0])
    change = final_command - start
    progress = (cable - start) / change
    reached = np.nonzero(progress >= 0.6)[0]
    theta1 = np.array([s["theta1_rad"] for s in samples])
    theta1e = np.array([s["theta1e_rad"] for s in samples])
    force = np.array([s["spine_force_n"] for s in samples])
    force0 = before["spine_force_n"]
    limited = any(any(s["current_limited"]) or any(s["voltage_saturated"]) for s in samples)
    return StepResponse(
        axis=axis,
        spine_length_m=spine_length_m,
        t_s=t,
        cable_length_m=cable,
        cable_command_m=command,
        theta1_rad=theta1,
        theta1e_rad=theta1e,
        spine_length_series_m=np.array([s["spine_length_m"] for s in samples]),
        spine_force_n=force,
        motor_current_a=np.array([s["motor_current_a"] for s in samples]),
        rise_time_60_s=float(t[reached[0]]) if reached.size else math.inf,
        cable_overshoot=float(max(progress.max() - 1.0, 0.0)),
        endpoint_magnitude=_magnitude(theta1e, angle),
        base_magnitude=_magnitude(theta1, angle),
        spine_force_deviation=float(np.max(np.abs(force - force0)) / force0) if force0 else 0.0,
        current_limited=limited,
    )


def _magnitude(series: FloatArray, step: float) -> float:
    """The first oscillation's peak past ``step``, over ``step`` (0 for a step of 0)."""
    if step == 0.0:
        return 0.0
    return float(max(series.max() - step, 0.0) / step)
