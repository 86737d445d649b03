"""The safety gate every motion command passes, and the latches it keeps.

A command is *checked* when it arrives (workspace and cable capacity, cable-tension feasibility
for the present spine force and load, the drive current those tensions need, the e-stop latch,
the control lease) and refused whole with a reason and the nearest feasible point; an accepted
target is then *approached* by the loop, tick by tick, within the speed and acceleration
limits. The e-stop latch and the control lease are small state machines that refuse illegal
transitions. Nothing here knows about HTTP.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim.drives import passive_spine_force
from sim.kinematics import FloatArray
from sim.params import RobotParams
from sim.plant import plant_constants
from sim.statics import LoadCase, cable_tensions, min_spine_force
from sim.workspace import check_workspace

__all__ = ["ControlLease", "EStopLatch", "GateError", "MotionLimits", "SafetyGate", "Verdict"]


class GateError(Exception):
    """A transition the latch or lease refuses."""


@dataclass(frozen=True, kw_only=True)
class MotionLimits:
    """Limits on how the gate moves the setpoint toward an accepted target."""

    max_speed_m_s: float = 0.61
    """Default 2 ft/s: the thesis' fast box (ch 7)."""
    max_accel_m_s2: float = 6.0
    """Above the 5.3 m/s² the fast 4 × 4 × 2 ft box (ch 7) reaches at its prefiltered corners,
    well under what the drives' 10 A peak can give the spine (≈ 23 m/s² over Meq)."""
    deadman_s: float = 0.3
    """Teleop silence after which motion stops (the stop completes well within 0.5 s)."""
    telemetry_rate_hz: float = 50.0
    """The rate ``/ws/telemetry`` streams at when a client does not ask for one."""


@dataclass(frozen=True, kw_only=True)
class Verdict:
    """The gate's answer to one command."""

    accepted: bool
    reason: str | None = None
    detail: str | None = None
    nearest_m: list[float] | None = None
    """For a refused position: the farthest point toward it, from the present target, that
    the gate would accept (None if there is none)."""


class EStopLatch:
    """Engaged by anyone, released only by a deliberate reset."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.engaged = False
        self.reason: str | None = None
        self.engaged_at_s: float | None = None

    def engage(self, reason: str) -> None:
        with self._lock:
            if not self.engaged:
                self.engaged, self.reason, self.engaged_at_s = True, reason, time.time()

    def reset(self) -> None:
        with self._lock:
            if not self.engaged:
                raise GateError("the e-stop is not engaged")
            self.engaged, self.reason, self.engaged_at_s = False, None, None


class ControlLease:
    """One operator holds control at a time; the others observe."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.holder: str | None = None

    def acquire(self, client: str) -> None:
        with self._lock:
            if self.holder not in (None, client):
                raise GateError(f"the control lease is held by {self.holder!r}")
            self.holder = client

    def release(self, client: str) -> None:
        with self._lock:
            if self.holder != client:
                raise GateError(f"{client!r} does not hold the control lease")
            self.holder = None

    def permits(self, client: str | None) -> bool:
        with self._lock:
            return self.holder is None or self.holder == client


class SafetyGate:
    """Checks commands and shapes the setpoint's motion (see the module docstring)."""

    def __init__(self, params: RobotParams, limits: MotionLimits | None = None) -> None:
        self.params = params
        self.limits = limits or MotionLimits()
        self.estop = EStopLatch()
        self.lease = ControlLease()

    # -------------------------------------------------------------------------- checking
    def check_position(
        self,
        target_m: npt.ArrayLike,
        *,
        spine_mode: str,
        spine_force_n: float,
        load_kg: float,
        gravity: bool,
        from_m: npt.ArrayLike,
    ) -> Verdict:
        """Is ``target_m`` reachable and holdable? If not, why, and the nearest that is."""
        target = np.asarray(target_m, dtype=float)
        if target.shape != (3,) or not np.all(np.isfinite(target)):
            return Verdict(accepted=False, reason="malformed", detail="three finite numbers, m")
        problem = self._problem(target, spine_mode, spine_force_n, load_kg, gravity)
        if problem is None:
            return Verdict(accepted=True)
        reason, detail = problem
        nearest = self._nearest(
            np.asarray(from_m, dtype=float), target, spine_mode, spine_force_n, load_kg, gravity
        )
        return Verdict(
            accepted=False,
            reason=reason,
            detail=detail,
            nearest_m=None if nearest is None else [float(v) for v in nearest],
        )

    def _problem(
        self, x: FloatArray, spine_mode: str, spine_force_n: float, load_kg: float, gravity: bool
    ) -> tuple[str, str] | None:
        check = check_workspace(self.params, x)
        if not check.inside:
            return str(check.reason), check.detail or ""
        case = LoadCase.robot(load_mass_kg=load_kg, gravity=gravity)
        needed = float(min_spine_force(self.params, x, case))
        if spine_mode == "passive":
            available = float(
                passive_spine_force(plant_constants(self.params, load_kg), float(np.linalg.norm(x)))
            )
        else:
            available = self.params.spine.active_force_max_n
        if needed > available:
            return (
                "infeasible_tension",
                f"holding this point needs {needed:.4g} N of spine force to keep every cable "
                f"taut; the {spine_mode} spine gives {available:.4g} N",
            )
        force = max(spine_force_n, needed) if spine_mode == "active" else available
        tension = cable_tensions(self.params, x, force, case)
        current = float(np.max(tension)) / self.params.motor.force_constant_n_a
        limit = self.params.amplifier.continuous_current_a
        if current > limit:
            return (
                "motor_current",
                f"cable tension {float(np.max(tension)):.4g} N needs {current:.3g} A, above the "
                f"{limit:.3g} A continuous limit",
            )
        return None

    def _nearest(
        self,
        start: FloatArray,
        target: FloatArray,
        spine_mode: str,
        spine_force_n: float,
        load_kg: float,
        gravity: bool,
    ) -> FloatArray | None:
        """Bisect along start → target for the last acceptable point (20 halvings: ~1e-6 of
        the distance)."""
        if self._problem(start, spine_mode, spine_force_n, load_kg, gravity) is not None:
            return None
        low, high = 0.0, 1.0
        for _ in range(20):
            mid = 0.5 * (low + high)
            point = start + mid * (target - start)
            if self._problem(point, spine_mode, spine_force_n, load_kg, gravity) is None:
                low = mid
            else:
                high = mid
        result: FloatArray = start + low * (target - start)
        return result

    # -------------------------------------------------------------------------- shaping
    def approach(
        self, position_m: FloatArray, velocity_m_s: FloatArray, target_m: FloatArray, dt_s: float
    ) -> tuple[FloatArray, FloatArray, bool]:
        """One tick of motion toward ``target_m`` within the speed and acceleration limits.

        Returns the new setpoint, its velocity and whether a limit cut the motion. The setpoint
        decelerates so that it stops on the target (v² = 2·a·d).
        """
        limits = self.limits
        offset = target_m - position_m
        distance = float(np.linalg.norm(offset))
        speed = float(np.linalg.norm(velocity_m_s))
        allowed = limits.max_accel_m_s2 * dt_s
        if distance < 1e-9 and speed <= allowed:
            return target_m.copy(), np.zeros(3), False
        direction = offset / distance if distance > 0.0 else np.zeros(3)
        stopping_speed = math.sqrt(2.0 * limits.max_accel_m_s2 * distance)
        wanted_speed = min(limits.max_speed_m_s, stopping_speed, distance / dt_s)
        change = direction * wanted_speed - velocity_m_s
        step = float(np.linalg.norm(change))
        clamped = wanted_speed < distance / dt_s
        if step > allowed:
            change *= allowed / step
            clamped = True
        velocity = velocity_m_s + change
        position = position_m + velocity * dt_s
        # arrived (or would pass it) at a speed it can shed in one tick: stop on the target
        remaining = float(np.dot(target_m - position, direction))
        if remaining <= 1e-9 and float(np.linalg.norm(velocity)) <= 2.0 * allowed:
            return target_m.copy(), np.zeros(3), clamped
        return position, velocity, clamped
