"""The robot loop: one thread, a fixed tick, one telemetry sample per tick.

Each tick the loop takes the newest accepted command (commands arrive from any thread through
:meth:`RobotLoop.command`, which checks them with the safety gate first and changes nothing if
the gate refuses), moves the setpoint one tick toward it within the gate's limits, steps the
robot one control period, and pushes the sample into the ring. It never waits on a client. The
tick's timing (period, jitter, compute time, overruns) goes into the sample; a streak of
overruns, a robot fault or a silent teleop operator stops motion.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from hardware_bridge.backend import RobotBackend
from server.gate import GateError, SafetyGate, Verdict
from server.telemetry import TelemetryRing
from sim.kinematics import FloatArray
from sim.robot import SimulatedRobot
from sim.trajectories import Trajectory

__all__ = ["CommandError", "RobotLoop"]

Source = Literal["rest", "teleop", "trajectory"]
OVERRUN_STREAK_ESTOP = 50
"""Consecutive overrun ticks (0.1 s at 500 Hz) after which the loop latches the e-stop."""


class CommandError(Exception):
    """A command the console refuses; ``status`` is the HTTP code that fits it."""

    def __init__(self, status: int, reason: str, detail: str, nearest_m: list[float] | None = None):
        super().__init__(detail)
        self.status, self.reason, self.detail, self.nearest_m = status, reason, detail, nearest_m


@dataclass
class _Run:
    """A trajectory in progress: first the approach to its start, then the path itself."""

    trajectory_id: str
    trajectory: Trajectory
    spine_force_n: FloatArray | None
    following: bool = False
    started_t_s: float = 0.0
    paused_at_t_s: float | None = None
    """Robot time the run was paused at (None: running)."""
    resume_from_s: float = 0.0
    """Where along the path following starts (after a pause), s."""


@dataclass
class _Command:
    target_m: FloatArray
    source: Source
    client: str | None
    spine_force_n: float | None = None
    received_s: float = field(default_factory=time.monotonic)


class RobotLoop:
    """Runs a :class:`SimulatedRobot` at ``tick_hz`` behind a :class:`SafetyGate`."""

    def __init__(
        self,
        robot: RobotBackend,
        gate: SafetyGate,
        ring: TelemetryRing,
        *,
        tick_hz: float = 500.0,
    ) -> None:
        if isinstance(robot, SimulatedRobot) and abs(1 / tick_hz - robot.control_period_s) > 1e-12:
            robot = _retimed(robot, 1.0 / tick_hz)
        self.robot: RobotBackend = robot
        self.gate, self.ring = gate, ring
        self.tick_hz = tick_hz
        self.period_s = 1.0 / tick_hz
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._running = threading.Event()
        start = robot.sample()["reference_m"]
        self._setpoint = np.array(start, dtype=float)
        self._velocity = np.zeros(3)
        self._command: _Command | None = None
        self._run: _Run | None = None
        self._progress: float | None = None
        self._overruns = 0
        self._streak = 0
        self._last_tick_s: float | None = None
        self._gate_reason: str | None = None
        self.started_s = time.monotonic()

    # -------------------------------------------------------------------------- lifecycle
    def start(self) -> None:
        if self._thread is not None:
            return
        self._running.set()
        self._thread = threading.Thread(
            target=self._serve_ticks, name="spar-robot-loop", daemon=True
        )
        self._thread.start()

    def stop(self) -> None:
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    # -------------------------------------------------------------------------- commands
    def command(
        self,
        position_m: list[float],
        *,
        source: Source,
        client: str | None,
        spine_force_n: float | None = None,
    ) -> dict[str, Any]:
        """Check and accept a target; raises :class:`CommandError` (nothing changes) if not."""
        if self.gate.estop.engaged:
            raise CommandError(409, "estopped", f"e-stop engaged: {self.gate.estop.reason}")
        if not self.gate.lease.permits(client):
            raise CommandError(
                409, "lease", f"the control lease is held by {self.gate.lease.holder!r}"
            )
        with self._lock:
            if self._run is not None:
                raise CommandError(
                    409,
                    "trajectory",
                    f"trajectory {self._run.trajectory_id} is running; stop it first",
                )
            settings = self.robot.settings
            if spine_force_n is not None and settings.spine_mode != "active":
                raise CommandError(
                    422, "spine_force", "a spine force setpoint needs the active spine"
                )
            limit = self.robot.params.spine.active_force_max_n
            if spine_force_n is not None and not (0.0 <= spine_force_n <= limit):
                raise CommandError(
                    422, "spine_force", f"spine_force_n must be within 0 to {limit:.4g} N"
                )
            verdict: Verdict = self.gate.check_position(
                position_m,
                spine_mode=settings.spine_mode,
                spine_force_n=spine_force_n
                if spine_force_n is not None
                else settings.spine_force_n,
                load_kg=settings.load_kg,
                gravity=settings.gravity,
                from_m=self._setpoint,
            )
            if not verdict.accepted:
                self._gate_reason = verdict.reason
                raise CommandError(
                    422, verdict.reason or "refused", verdict.detail or "", verdict.nearest_m
                )
            self._command = _Command(
                target_m=np.asarray(position_m, dtype=float),
                source=source,
                client=client,
                spine_force_n=spine_force_n,
            )
            if spine_force_n is not None:
                self.robot.configure(spine_force_n=spine_force_n)
            self._gate_reason = None
        return {"position_m": [float(v) for v in position_m], "spine_force_n": spine_force_n}

    def run_trajectory(
        self, trajectory_id: str, trajectory: Trajectory, spine_force_n: FloatArray | None
    ) -> None:
        """Start a validated trajectory: approach its start within the limits, then follow it."""
        if self.gate.estop.engaged:
            raise CommandError(409, "estopped", f"e-stop engaged: {self.gate.estop.reason}")
        with self._lock:
            if self._run is not None:
                raise CommandError(
                    409, "trajectory", f"trajectory {self._run.trajectory_id} is running"
                )
            self._run = _Run(trajectory_id, trajectory, spine_force_n)
            self._command = _Command(
                target_m=trajectory.positions_m[0].copy(), source="trajectory", client=None
            )
            self._progress = 0.0

    def pause_trajectory(self) -> None:
        """Brake the running trajectory to rest where it is; :meth:`resume_trajectory` goes on."""
        with self._lock:
            run = self._trajectory_required()
            if run.paused_at_t_s is None:
                run.paused_at_t_s = self.robot.t_s
                self._command = self._stop_command()
                self._command.source = "trajectory"

    def resume_trajectory(self) -> None:
        """Go back to where the path was paused (within the limits), then follow on from there."""
        if self.gate.estop.engaged:
            raise CommandError(409, "estopped", f"e-stop engaged: {self.gate.estop.reason}")
        with self._lock:
            run = self._trajectory_required()
            if run.paused_at_t_s is None:
                raise CommandError(409, "not_paused", "the trajectory is not paused")
            elapsed = run.paused_at_t_s - run.started_t_s if run.following else 0.0
            resume_point = run.trajectory.position_m(elapsed)
            run.paused_at_t_s = None
            run.following = False
            run.resume_from_s = elapsed
            self._command = _Command(
                target_m=np.asarray(resume_point, dtype=float), source="trajectory", client=None
            )

    def _trajectory_required(self) -> _Run:
        if self._run is None:
            raise CommandError(409, "no_trajectory", "no trajectory is running")
        return self._run

    def keepalive(self, client: str) -> None:
        """A teleop operator's heartbeat: the deadman restarts its count."""
        with self._lock:
            if self._command is not None and self._command.client == client:
                self._command.received_s = time.monotonic()

    def controlled_stop(self) -> None:
        """Stop where the setpoint can stop (a running trajectory too): the gate brakes it."""
        with self._lock:
            self._run = None
            self._progress = None
            self._command = self._stop_command()

    def _stop_command(self) -> _Command:
        """A command to the point the setpoint reaches braking at the acceleration limit."""
        speed = float(np.linalg.norm(self._velocity))
        stopping = speed**2 / (2.0 * self.gate.limits.max_accel_m_s2)
        direction = self._velocity / speed if speed > 0.0 else np.zeros(3)
        return _Command(target_m=self._setpoint + direction * stopping, source="rest", client=None)

    def engage_estop(self, reason: str) -> None:
        """Latch the e-stop and hold the endpoint where it is."""
        self.gate.estop.engage(reason)
        with self._lock:
            self.robot.on_estop()
            here = np.asarray(self.robot.endpoint_m, dtype=float)
            self._command = None
            self._run = None
            self._progress = None
            self._setpoint, self._velocity = here, np.zeros(3)
            self.robot.set_endpoint_setpoint(here)

    def reset_estop(self) -> None:
        try:
            self.gate.estop.reset()
        except GateError as exc:
            raise CommandError(409, "not_estopped", str(exc)) from None
        with self._lock:
            self.robot.on_estop_reset()

    def configure(self, **changes: Any) -> None:
        """Apply robot settings atomically (the robot validates them all first)."""
        with self._lock:
            self.robot.configure(**changes)

    # -------------------------------------------------------------------------- the loop
    def _serve_ticks(self) -> None:
        next_tick = time.perf_counter()
        while self._running.is_set():
            began = time.perf_counter()
            period = 0.0 if self._last_tick_s is None else began - self._last_tick_s
            self._last_tick_s = began
            self._tick(period, began)
            next_tick += self.period_s
            delay = next_tick - time.perf_counter()
            if delay > 0.0:
                time.sleep(delay)
            else:
                next_tick = time.perf_counter()  # do not try to catch up a lost tick

    def _tick(self, period_s: float, began_s: float) -> None:
        with self._lock:
            command = self._command
            mode = "idle"
            clamped = False
            if self.gate.estop.engaged:
                mode = "estopped"
            elif command is not None:
                silent = time.monotonic() - command.received_s
                if command.source == "teleop" and silent > self.gate.limits.deadman_s:
                    command = self._command = self._stop_command()  # deadman: brake to rest
                else:
                    mode = command.source if command.source != "rest" else "idle"
            run = self._run
            if (
                not self.gate.estop.engaged
                and run is not None
                and run.following
                and run.paused_at_t_s is None
            ):
                self._follow(run)
            elif not self.gate.estop.engaged:
                target = command.target_m if command is not None else self._setpoint
                self._setpoint, self._velocity, clamped = self.gate.approach(
                    self._setpoint, self._velocity, target, self.period_s
                )
                self.robot.set_endpoint_setpoint(self._setpoint)
                if (
                    run is not None
                    and run.paused_at_t_s is None
                    and np.array_equal(self._setpoint, target)
                ):
                    run.following = True
                    run.started_t_s = self.robot.t_s - run.resume_from_s
            self.robot.step()
            sample = self.robot.sample()
        if sample["faults"] and not self.gate.estop.engaged:
            self.engage_estop("fault: " + ", ".join(sample["faults"]))
            mode = "fault"
        compute = time.perf_counter() - began_s
        if compute > self.period_s:
            self._overruns += 1
            self._streak += 1
            if self._streak >= OVERRUN_STREAK_ESTOP and not self.gate.estop.engaged:
                self.engage_estop(f"loop overran {self._streak} ticks in a row")
        else:
            self._streak = 0
        sample.update(
            mode=mode,
            setpoint_m=self._setpoint.tolist(),
            estop=self.gate.estop.engaged,
            estop_reason=self.gate.estop.reason,
            lease_holder=self.gate.lease.holder,
            loop_period_ms=1000.0 * period_s,
            loop_jitter_ms=1000.0 * abs(period_s - self.period_s) if period_s else 0.0,
            loop_compute_ms=1000.0 * compute,
            loop_overruns=self._overruns,
            gate_clamped=clamped,
            gate_reason=self._gate_reason,
            trajectory_id=None if self._run is None else self._run.trajectory_id,
            trajectory_progress=self._progress,
            trajectory_paused=self._run is not None and self._run.paused_at_t_s is not None,
        )
        self.ring.push(sample)

    def _follow(self, run: _Run) -> None:
        """One tick along a running trajectory (validated, so not reshaped by the gate)."""
        elapsed = self.robot.t_s - run.started_t_s + self.period_s
        duration = run.trajectory.duration_s
        point = run.trajectory.position_m(min(elapsed, duration))
        self._velocity = (point - self._setpoint) / self.period_s
        self._setpoint = point
        self.robot.set_endpoint_setpoint(point)
        if run.spine_force_n is not None and self.robot.settings.spine_mode == "active":
            force = float(np.interp(elapsed, run.trajectory.times_s, run.spine_force_n))
            self.robot.configure(spine_force_n=force)
        self._progress = min(elapsed / duration, 1.0) if duration > 0.0 else 1.0
        if elapsed >= duration:
            self._run = None
            self._velocity = np.zeros(3)
            self._command = _Command(target_m=point.copy(), source="rest", client=None)


def _retimed(robot: SimulatedRobot, control_period_s: float) -> SimulatedRobot:
    """The same robot with another control period (the tick)."""
    return SimulatedRobot(
        robot.params,
        settings=robot.settings,
        endpoint_m=robot.endpoint_m,
        physics_step_s=robot.physics_step_s,
        control_period_s=control_period_s,
    )
