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
from sim.units import inch, lbf, lbm

__all__ = [
    "ACTIVE_FORCE_DEVIATION_MAX",
    "ACTIVE_LIKE_PASSIVE_MAX",
    "ENDPOINT_OVERSHOOT_BAND",
    "FORCE_OVERSHOOT",
    "FORCE_OVERSHOOT_TOLERANCE",
    "FORCE_RISE_TIME_S",
    "FORCE_STEP_N",
    "LOADED_RISE_TIME_60_S",
    "NO_OVERSHOOT",
    "READ_OFF_PLOT",
    "RISE_TIME_60_S",
    "SHORTER_SPINE_SHARE_MAX",
    "STEP_LOADED_KG",
    "ForceStep",
    "StepResponse",
    "overshoot_magnitude",
    "spine_force_step",
    "step_response",
    "xe_step_angle_rad",
]

Axis = Literal["x", "z"]
CABLE_STEP_M = inch(1.0)
"""The nominal step of chapter 10: 1 in of cable."""

# Chapter 7 "Step Response" and "Active Spine", as tests/reference/test_chapter7_responses.py
# and ``spar report`` compare them.

READ_OFF_PLOT = 0.25
"""Relative tolerance on a value read off the thesis' step-response plots (figs 7.2–7.7)."""
STEP_LOADED_KG = lbm(2.0)
"""Ch 7 "Step Response": steps at "70 or 50 inch spine lengths; and unloaded or with a 2 lbm
load"."""
RISE_TIME_60_S = 0.13
"""Ch 7: "The unloaded cable controls have no overshoot and 60% rise times in the .13 sec
range"."""
NO_OVERSHOOT = 0.01
""""No overshoot" read off a plot: under 1% of the step."""
ENDPOINT_OVERSHOOT_BAND = (0.20, 0.35)
"""Ch 7: the endpoint's "overshoots are in the 20% to 35% range at 70 inch spine lengths"."""
SHORTER_SPINE_SHARE_MAX = 0.5
"""Ch 7: "... and much smaller for the shorter spine lengths", read as under half."""
LOADED_RISE_TIME_60_S = 0.2
"""Ch 7: "The 70 inch loaded spine shows a slower .2 sec. rise time and a slight overshoot ...
attributed to current limiting in the servo amplifier"."""
FORCE_STEP_N = (lbf(10.0), lbf(25.0))
"""Fig 7.6: "a 15 lbf step in force command", here from 10 to the 25 lbf of figs 7.4/7.5."""
FORCE_RISE_TIME_S = 0.02
"""Fig 7.6: "This loop has a 0 to 100 % rise time in the .02 sec range ..."."""
FORCE_OVERSHOOT = 0.05
"""Fig 7.6: "... with a 5% overshoot"."""
FORCE_OVERSHOOT_TOLERANCE = 0.025
"""Absolute tolerance on the force overshoot: half a grid division of fig 7.6."""
ACTIVE_FORCE_DEVIATION_MAX = 0.16
"""Figs 7.4/7.5: "The active spine force maintains the 25 lbf spine force smoothly during
steady state and within ±4 lbf or 16% during the transient"."""
ACTIVE_LIKE_PASSIVE_MAX = 0.05
"""Ch 7 / conclusion 5: with a constant force reference "the cable position loop and endpoint
behavior are identical to the passive spine transients", read as the endpoint angles within 5%
of the step; fig 7.7's spine force disturbance "short", under 5%."""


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
        angle = xe_step_angle_rad(r, rb)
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
        endpoint_magnitude=overshoot_magnitude(theta1e, angle),
        base_magnitude=overshoot_magnitude(theta1, angle),
        spine_force_deviation=float(np.max(np.abs(force - force0)) / force0) if force0 else 0.0,
        current_limited=limited,
    )


def xe_step_angle_rad(spine_length_m: float, base_radius_m: float) -> float:
    """The spine-angle step of the Xe step: the tilt toward tie point I that shortens L1 by
    1 in from the vertical, rad."""
    r, rb = spine_length_m, base_radius_m
    return CABLE_STEP_M * math.hypot(r, rb) / (r * rb)  # ∂L1/∂θ1 = −R·Rb/L (Appendix 3.1)


def overshoot_magnitude(series: FloatArray, step: float) -> float:
    """The first oscillation's peak past ``step``, over ``step`` (0 for a step of 0)."""
    if step == 0.0:
        return 0.0
    return float(max(series.max() - step, 0.0) / step)


@dataclass(frozen=True, kw_only=True)
class ForceStep:
    """A step in the active spine's force reference (fig 7.6)."""

    t_s: FloatArray
    """Time since the step, s."""
    progress: FloatArray
    """(F − F0)/(Fref − F0): 0 before, 1 on the new reference."""
    rise_time_s: float
    """When the force first reaches the new reference (0 to 100%), s; inf if it never does."""
    overshoot: float
    """Largest progress past 1."""
    final_progress: float
    """Progress at the end of the run."""


def spine_force_step(
    params: RobotParams,
    *,
    spine_length_m: float,
    from_n: float = FORCE_STEP_N[0],
    to_n: float = FORCE_STEP_N[1],
    settle_s: float = 1.0,
    duration_s: float = 0.3,
) -> ForceStep:
    """Hold the active spine at ``from_n`` with the spine vertical at ``spine_length_m``, then step
    its force reference to ``to_n`` and follow the force."""
    robot = SimulatedRobot(
        params,
        settings=RobotSettings(spine_mode="active", spine_force_n=from_n),
        endpoint_m=[0.0, 0.0, spine_length_m],
    )
    robot.step(settle_s)
    start_t, start_f = robot.t_s, robot.sample()["spine_force_n"]
    robot.set_spine_force_setpoint(to_n)
    t, f = [], []
    for _ in range(round(duration_s / robot.control_period_s)):
        robot.step()
        sample = robot.sample()
        t.append(sample["t_s"] - start_t)
        f.append(sample["spine_force_n"])
    times = np.array(t)
    progress = (np.array(f) - start_f) / (to_n - start_f)
    reached = np.nonzero(progress >= 1.0)[0]
    return ForceStep(
        t_s=times,
        progress=progress,
        rise_time_s=float(times[reached[0]]) if reached.size else math.inf,
        overshoot=float(max(progress.max() - 1.0, 0.0)),
        final_progress=float(progress[-1]),
    )
