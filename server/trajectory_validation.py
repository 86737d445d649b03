"""Validating a trajectory before it runs: every sample through the safety gate's rules.

The whole path is checked at once (batched statics): the workspace and cable capacity, the
speed and acceleration limits, cable-tension feasibility for the spine as configured, and the
drive current. Consecutive samples failing for the same reason are reported as one violation
with the time it starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from server.gate import MotionLimits
from sim.drives import passive_spine_force
from sim.params import RobotParams
from sim.plant import plant_constants
from sim.robot import RobotSettings
from sim.statics import LoadCase, cable_tensions, min_spine_force
from sim.trajectories import Trajectory
from sim.workspace import check_workspace

__all__ = ["TrajectoryReport", "validate_trajectory"]

MAX_VIOLATIONS = 50
CHECK_RATE_HZ = 100.0


@dataclass(frozen=True, kw_only=True)
class TrajectoryReport:
    feasible: bool
    violations: list[dict[str, Any]] = field(default_factory=list)
    peak_tension_n: float
    min_tension_n: float
    peak_current_a: float
    peak_speed_m_s: float

    def as_json(self) -> dict[str, Any]:
        return {
            "feasible": self.feasible,
            "violations": self.violations,
            "peak_tension_n": self.peak_tension_n,
            "min_tension_n": self.min_tension_n,
            "peak_current_a": self.peak_current_a,
            "peak_speed_m_s": self.peak_speed_m_s,
        }


def validate_trajectory(
    params: RobotParams,
    trajectory: Trajectory,
    settings: RobotSettings,
    limits: MotionLimits,
    *,
    spine_force_n: np.ndarray | None = None,
) -> TrajectoryReport:
    """Check ``trajectory`` for the robot as configured; see the module docstring."""
    t = np.arange(0.0, trajectory.duration_s + 0.5 / CHECK_RATE_HZ, 1.0 / CHECK_RATE_HZ)
    t = np.clip(t, 0.0, trajectory.duration_s)
    points = trajectory.position_m(t)
    failures: dict[str, np.ndarray] = {}
    details: dict[str, str] = {}

    outside = np.zeros(t.size, dtype=bool)
    for k, point in enumerate(points):
        check = check_workspace(params, point)
        if not check.inside:
            outside[k] = True
            kind = str(check.reason)
            failures.setdefault(kind, np.zeros(t.size, dtype=bool))[k] = True
            details.setdefault(kind, check.detail or "")

    # speed and acceleration of the path the robot is commanded: after the prefilter (a box's
    # corners accelerate without bound before it, not after)
    dt = 1.0 / CHECK_RATE_HZ
    corner = settings.prefilter_rad_s or params.control.prefilter_rad_s
    alpha = 1.0 - np.exp(-corner * dt)
    filtered = points.copy()
    for k in range(1, t.size):
        filtered[k] = filtered[k - 1] + alpha * (points[k] - filtered[k - 1])
    velocity = np.gradient(filtered, dt, axis=0)
    speed = np.linalg.norm(velocity, axis=1)
    accel = np.linalg.norm(np.gradient(velocity, dt, axis=0), axis=1)
    for kind, values, limit, unit in (
        ("speed", speed, limits.max_speed_m_s, "m/s"),
        ("acceleration", accel, limits.max_accel_m_s2, "m/s²"),
    ):
        mask = values > limit * (1.0 + 1e-6)
        if np.any(mask):
            failures[kind] = mask
            details[kind] = f"{float(values.max()):.3g} {unit}, above the {limit:.3g} {unit} limit"

    inside = ~outside
    case = LoadCase.robot(load_mass_kg=settings.load_kg, gravity=settings.gravity)
    needed = np.zeros(t.size)
    tensions = np.zeros((t.size, 3))
    if np.any(inside):
        ok = points[inside]
        needed[inside] = min_spine_force(params, ok, case)
        if settings.spine_mode == "passive":
            constants = plant_constants(params, settings.load_kg)
            force = np.array(
                [passive_spine_force(constants, float(r)) for r in np.linalg.norm(ok, axis=1)]
            )
            available = force
        else:
            available = np.full(ok.shape[0], params.spine.active_force_max_n)
            if settings.spine_reference == "minimum":
                force = np.minimum(needed[inside] + params.spine.min_force_margin_n, available)
            elif spine_force_n is not None:
                force = np.interp(t[inside], trajectory.times_s, spine_force_n)
            else:
                force = np.full(ok.shape[0], settings.spine_force_n)
            force = np.maximum(force, needed[inside])
        infeasible = np.zeros(t.size, dtype=bool)
        infeasible[inside] = needed[inside] > available
        if np.any(infeasible):
            failures["infeasible_tension"] = infeasible
            k = int(np.argmax(infeasible))
            given = float(available[int(np.sum(inside[:k]))])
            details["infeasible_tension"] = (
                f"needs {needed[k]:.4g} N of spine force to keep every cable taut; the "
                f"{settings.spine_mode} spine gives {given:.4g} N"
            )
        tensions[inside] = cable_tensions(params, ok, force, case)
    current = tensions.max(axis=1) / params.motor.force_constant_n_a
    over = current > params.amplifier.continuous_current_a
    if np.any(over):
        failures["motor_current"] = over
        limit = params.amplifier.continuous_current_a
        details["motor_current"] = (
            f"{float(current.max()):.3g} A, above the {limit:.3g} A continuous limit"
        )

    violations: list[dict[str, Any]] = []
    for kind, mask in failures.items():
        starts = np.nonzero(mask & ~np.concatenate([[False], mask[:-1]]))[0]
        for start in starts:
            violations.append({"t_s": float(t[start]), "kind": kind, "detail": details[kind]})
    violations.sort(key=lambda v: v["t_s"])
    held = tensions[inside]
    return TrajectoryReport(
        feasible=not violations,
        violations=violations[:MAX_VIOLATIONS],
        peak_tension_n=float(held.max()) if held.size else 0.0,
        min_tension_n=float(held.min()) if held.size else 0.0,
        peak_current_a=float(current[inside].max()) if np.any(inside) else 0.0,
        peak_speed_m_s=float(speed.max()),
    )
