"""``RobotBackend``, the one interface the robot loop drives, and ``BridgeBackend``, a real (or
emulated) controller behind the wire protocol.

The interface is what the loop needs of a robot each tick: take an endpoint setpoint, step one
control period, give one telemetry sample, and take settings. ``sim.robot.SimulatedRobot``
implements it in process. ``BridgeBackend`` implements it over a link: the console side keeps
the thesis' *computer* (prefilter, kinematics, the active spine's force reference) and sends
cable-length and spine-force references; the controller closes the loops (``docs/protocol.md``
says why). Quantities the controller does not measure are estimated and the sample says so in
``estimated``: the endpoint (forward kinematics of the measured cable lengths, Appendix 3.2),
the cable tensions (statics at that pose and the measured spine force, eq 4.2) and the winding
temperatures (the Appendix 5.1 thermal model on the measured currents).
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
import urllib.parse
from dataclasses import replace
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from hardware_bridge.emulator import FAULT_ESTOP, FAULT_THERMAL, FAULT_WATCHDOG
from hardware_bridge.link import Link, LinkError, handshake
from hardware_bridge.protocol import PROTOCOL_VERSION, MessageType
from hardware_bridge.transports import open_stream
from sim.kinematics import (
    FloatArray,
    KinematicsError,
    cable_lengths,
    endpoint_from_cable_lengths,
    joint_from_endpoint,
)
from sim.params import RobotParams
from sim.robot import RobotSettings
from sim.statics import LoadCase, cable_tensions, min_spine_force

__all__ = ["FEEDBACK_TIMEOUT_S", "BridgeBackend", "RobotBackend"]

FEEDBACK_TIMEOUT_S = 0.05
"""Feedback silent this long is a lost link: a fault, and the loop stops motion. Silent means
for this long in wall-clock time *and* in console ticks: when the console process itself stalls
(garbage collection, a busy thread holding the GIL), the frames wait in the socket and are read
on the next ticks, which is not the controller's silence (issue 6)."""

CONTROLLER_WATCHDOG_MS = 100
"""The controller holds position when references stop for this long (issue 6)."""


class RobotBackend(Protocol):
    """What the robot loop drives (``sim.robot.SimulatedRobot`` and :class:`BridgeBackend`)."""

    params: RobotParams
    control_period_s: float

    def start(self) -> None:
        """Begin: a link connects (and keeps reconnecting) in the background."""

    def stop(self) -> None:
        """End: a link closes; the backend is not started again."""

    @property
    def connected(self) -> bool:
        """The robot is there and its feedback fresh."""

    @property
    def settings(self) -> RobotSettings: ...

    @property
    def t_s(self) -> float: ...

    @property
    def endpoint_m(self) -> FloatArray: ...

    def set_endpoint_setpoint(self, endpoint_m: npt.ArrayLike) -> None: ...

    def configure(self, **changes: Any) -> RobotSettings: ...

    def step(self, duration_s: float | None = None) -> None: ...

    def sample(self) -> dict[str, Any]: ...

    def on_estop(self) -> None:
        """The console latched its e-stop: stop the robot's motion at its own end."""

    def on_estop_reset(self) -> None:
        """The console's e-stop was reset: make the robot ready for commands again."""


class BridgeBackend:
    """A controller at ``tcp://HOST:PORT`` or ``serial:///dev/X?baud=N``, reconnecting with
    backoff when the link drops."""

    def __init__(self, params: RobotParams, url: str, *, control_period_s: float = 0.002) -> None:
        where = urllib.parse.urlsplit(url)
        if where.scheme not in ("tcp", "serial"):
            raise ValueError(f"robot {url!r}: expected tcp://HOST:PORT or serial:///dev/X?baud=N")
        self.params, self.url = params, url
        self.control_period_s = control_period_s
        self._rate_hz = round(1 / control_period_s)  # references and feedback, in the HELLO
        self._settings = RobotSettings().validated(params)
        self._link: Link | None = None
        self._lock = threading.Lock()
        self._t_s = 0.0
        self._connected_at = 0.0
        geo = params.geometry
        home = np.array([0.0, 0.0, 0.5 * (geo.spine_length_min_m + geo.spine_length_max_m)])
        self._setpoint = home.copy()
        self._reference = home.copy()
        self._spine_force_command = 0.0
        self._temperature = np.full(3, params.motor.ambient_temp_c)
        self._stop = threading.Event()
        self.reconnects = 0
        self._feedback_seen_at = 0.0  # arrival (monotonic s) of the newest feedback a tick saw
        self._silent_ticks = 0  # console ticks since that feedback arrived
        self._connector = threading.Thread(target=self._keep_connected, daemon=True)

    def start(self) -> None:
        """Connect in the background, and reconnect with backoff whenever the link drops."""
        self._connector.start()

    # -------------------------------------------------------------------------- link
    def _keep_connected(self) -> None:
        backoff = 0.05
        while not self._stop.is_set():
            link = self._link
            if link is not None and not link.closed.is_set():
                self._stop.wait(0.05)
                continue
            fresh = None
            try:
                fresh = Link(open_stream(self.url))
                handshake(fresh, rate_hz=self._rate_hz, watchdog_ms=CONTROLLER_WATCHDOG_MS)
                geo, p = self.params.geometry, self.params
                fresh.send(
                    MessageType.CONFIG,
                    geo.cable_length_min_m,
                    geo.cable_length_max_m,
                    p.spine.active_force_max_n,
                    p.amplifier.peak_current_a,
                )
            except (OSError, LinkError, ValueError):
                if fresh is not None:
                    fresh.close()
                self._stop.wait(backoff)
                backoff = min(2 * backoff, 1.0)
                continue
            if link is not None:
                link.close()
            backoff = 0.05
            with self._lock:
                self._link = fresh
                self._connected_at = time.monotonic()
                self.reconnects += 1

    def on_estop(self) -> None:
        """Send ESTOP; the controller holds and acknowledges (``docs/protocol.md``)."""
        link = self._link
        if link is not None and not link.closed.is_set():
            with contextlib.suppress(LinkError):
                link.send(MessageType.ESTOP)

    def on_estop_reset(self) -> None:
        """A HELLO restarts the controller's session, which clears its e-stop."""
        link = self._link
        if link is not None and not link.closed.is_set():
            with contextlib.suppress(LinkError):
                rate = self._rate_hz
                link.send(MessageType.HELLO, PROTOCOL_VERSION, rate, rate, CONTROLLER_WATCHDOG_MS)

    @property
    def connected(self) -> bool:
        """The link is open and its feedback fresh (:data:`FEEDBACK_TIMEOUT_S`)."""
        link = self._link
        return (
            link is not None
            and not link.closed.is_set()
            and MessageType.FEEDBACK in link.received_at
            and (
                time.monotonic() - link.received_at[MessageType.FEEDBACK] < FEEDBACK_TIMEOUT_S
                or self._silent_ticks * self.control_period_s < FEEDBACK_TIMEOUT_S
            )
        )

    def stop(self) -> None:
        """Stop reconnecting and close the link."""
        self._stop.set()
        if self._connector.is_alive():
            self._connector.join(timeout=2.0)
        if self._link is not None:
            self._link.close()

    # -------------------------------------------------------------------------- interface
    @property
    def settings(self) -> RobotSettings:
        return self._settings

    @property
    def t_s(self) -> float:
        return self._t_s

    @property
    def endpoint_m(self) -> FloatArray:
        feedback = self._feedback()
        if feedback is None:
            return self._reference.copy()
        return self._endpoint_from(feedback)

    def configure(self, **changes: Any) -> RobotSettings:
        self._settings = replace(self._settings, **changes).validated(self.params)
        return self._settings

    def set_endpoint_setpoint(self, endpoint_m: npt.ArrayLike) -> None:
        point = np.asarray(endpoint_m, dtype=float)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            raise ValueError("an endpoint setpoint is three finite numbers (m)")
        self._setpoint = point.copy()

    def step(self, duration_s: float | None = None) -> None:
        """One control period: prefilter, kinematics, spine reference, send REFERENCE."""
        periods = 1 if duration_s is None else max(1, round(duration_s / self.control_period_s))
        link = self._link
        arrived = -1.0 if link is None else link.received_at.get(MessageType.FEEDBACK, 0.0)
        if arrived != self._feedback_seen_at:
            self._feedback_seen_at, self._silent_ticks = arrived, 0
        else:
            self._silent_ticks += periods
        for _ in range(periods):
            corner = self._settings.prefilter_rad_s or self.params.control.prefilter_rad_s
            self._reference += (1.0 - math.exp(-corner * self.control_period_s)) * (
                self._setpoint - self._reference
            )
            self._spine_force_command = self._spine_reference()
            lengths = cable_lengths(self._reference, self.params.geometry.base_radius_m)
            if link is not None and not link.closed.is_set():
                with contextlib.suppress(LinkError):
                    link.send(MessageType.REFERENCE, *lengths.tolist(), self._spine_force_command)
            self._t_s += self.control_period_s

    def _spine_reference(self) -> float:
        s = self._settings
        if s.spine_mode != "active":
            return self.params.spine.passive_force_n
        if s.spine_reference == "minimum":
            case = LoadCase.robot(load_mass_kg=s.load_kg, gravity=s.gravity)
            needed = float(min_spine_force(self.params, self._reference, case))
            force = needed + self.params.spine.min_force_margin_n
        else:
            force = s.spine_force_n
        return min(max(force, 0.0), self.params.spine.active_force_max_n)

    def _feedback(self) -> tuple[float | int, ...] | None:
        link = self._link
        if link is None or MessageType.FEEDBACK not in link.latest:
            return None
        return link.latest[MessageType.FEEDBACK].values()

    def _endpoint_from(self, feedback: tuple[float | int, ...]) -> FloatArray:
        try:
            return endpoint_from_cable_lengths(
                [float(v) for v in feedback[:3]], self.params.geometry.base_radius_m
            )
        except KinematicsError:
            return self._reference.copy()

    def sample(self) -> dict[str, Any]:
        """A telemetry sample with the fields of the simulated robot's."""
        feedback = self._feedback()
        faults = [] if self.connected else ["link_lost"]
        warnings: list[str] = []
        if feedback is None:
            lengths = cable_lengths(self._reference, self.params.geometry.base_radius_m).tolist()
            speeds, currents, spine_force, bits = [0.0] * 3, [0.0] * 3, 0.0, 0
        else:
            lengths = [float(v) for v in feedback[0:3]]
            speeds = [float(v) for v in feedback[3:6]]
            currents = [float(v) for v in feedback[6:9]]
            spine_force, bits = float(feedback[9]), int(feedback[12])
        if bits & FAULT_WATCHDOG:
            warnings.append("controller_watchdog")
        if bits & FAULT_ESTOP:
            warnings.append("controller_estop")
        if bits & FAULT_THERMAL:
            faults.append("thermal_fault:controller")
        endpoint = self._endpoint_from(feedback) if feedback is not None else self._reference
        s = self._settings
        case = LoadCase.robot(load_mass_kg=s.load_kg, gravity=s.gravity)
        tensions = np.maximum(cable_tensions(self.params, endpoint, spine_force, case), 0.0)
        self._heat(currents)
        joint = joint_from_endpoint(endpoint)
        m = self.params.motor
        error = endpoint - self._reference
        losses = [i * i * m.resistance_ohm for i in currents]
        command = cable_lengths(self._reference, self.params.geometry.base_radius_m)
        return {
            "t_s": self._t_s,
            "setpoint_m": self._setpoint.tolist(),
            "reference_m": self._reference.tolist(),
            "endpoint_m": endpoint.tolist(),
            "endpoint_error_m": float(np.linalg.norm(error)),
            "endpoint_error_vec_m": error.tolist(),
            "cable_length_cmd_m": command.tolist(),
            "cable_length_m": lengths,
            "cable_speed_m_s": speeds,
            "cable_tension_n": tensions.tolist(),
            "cable_slack": [bool(t <= 0.0) for t in tensions],
            "motor_current_a": currents,
            "motor_voltage_v": [i * m.resistance_ohm for i in currents],
            "motor_temp_c": self._temperature.tolist(),
            "spine_motor_current_a": 0.0,
            "spine_motor_temp_c": m.ambient_temp_c,
            "spine_mode": s.spine_mode,
            "spine_force_cmd_n": self._spine_force_command,
            "spine_force_n": spine_force,
            "spine_length_m": float(joint[0]),
            "theta1_rad": float(feedback[10]) if feedback is not None else float(joint[1]),
            "theta2_rad": float(feedback[11]) if feedback is not None else float(joint[2]),
            "theta1e_rad": float(joint[1]),
            "theta2e_rad": float(joint[2]),
            "motor_power_w": float(sum(losses)),
            "spine_power_w": 0.0,
            "power_w": float(sum(losses)),
            "current_limited": [False] * 3,
            "voltage_saturated": [False] * 3,
            "warnings": warnings,
            "faults": faults,
        }

    def _heat(self, currents: list[float]) -> None:
        """Appendix 5.1's first-order winding model on the measured currents."""
        m = self.params.motor
        capacity = m.thermal_time_constant_s / m.thermal_resistance_c_w
        loss = np.square(currents) * m.resistance_ohm
        rise = (self._temperature - m.ambient_temp_c) / m.thermal_resistance_c_w
        self._temperature += self.control_period_s * (loss - rise) / capacity
