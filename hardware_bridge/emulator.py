"""A robot controller that speaks the protocol and runs the simulated robot behind it.

It plays the thesis' analog servos: REFERENCE frames carry cable lengths and a spine force, and
the cable and spine loops run inside it (the simulated robot's, with its prefilter opened up —
the console prefilters). Every tick it sends FEEDBACK. Its watchdog holds position when no
reference has come for ``watchdog_s`` (100 ms) and says so in the fault bits; ESTOP is held and
acknowledged. One console at a time, over TCP or a pseudo-terminal (``--pty``, for testing the
serial path: the console opens the printed device with pyserial).
"""

from __future__ import annotations

import collections
import os
import random
import socket
import threading
import time
import tty
from dataclasses import dataclass

from hardware_bridge.link import Link, LinkError
from hardware_bridge.protocol import PROTOCOL_VERSION, MessageType
from hardware_bridge.transports import FdStream, SocketStream
from sim.params import RobotParams
from sim.presets import thesis
from sim.robot import RobotSettings, SimulatedRobot

__all__ = [
    "FAULT_CONFIG_REFUSED",
    "FAULT_ESTOP",
    "FAULT_THERMAL",
    "FAULT_WATCHDOG",
    "Emulator",
    "FaultInjection",
]

FAULT_WATCHDOG = 1 << 0
"""No reference within the watchdog time: holding position."""
FAULT_ESTOP = 1 << 1
FAULT_THERMAL = 1 << 2
FAULT_CONFIG_REFUSED = 1 << 3
"""A CONFIG the controller cannot honour (sent in a FAULT frame; the old limits stay)."""


@dataclass(frozen=True, kw_only=True)
class FaultInjection:
    """What the emulator does wrong on purpose, to test the console's handling of it."""

    drop: float = 0.0
    """Fraction of frames lost, each way."""
    corrupt: float = 0.0
    """Fraction of outgoing frames with one byte flipped."""
    latency_s: float = 0.0
    jitter_s: float = 0.0
    """Outgoing frames are delayed by latency ± jitter (uniform), keeping their order."""
    silent_after_s: float | None = None
    """Stop sending anything this long into a session."""
    freeze_sensor_after_s: float | None = None
    """From then on, report the cable lengths of that moment (a stuck potentiometer)."""
    motor_fault_after_s: float | None = None
    """From then on, report a motor (thermal) fault."""
    seed: int = 0


@dataclass
class _Session:
    link: Link
    last_reference_s: float
    estop: bool = False
    hold: list[float] | None = None
    """Cable lengths latched when the watchdog or the e-stop stopped motion."""
    limits: tuple[float, float, float] | None = None
    """From CONFIG: cable length min, max (m) and spine force max (N) the references are held in."""


class Emulator:
    """Listens on ``host:port``; serves one console at a time until :meth:`stop`."""

    def __init__(
        self,
        *,
        host: str = "127.0.0.1",
        port: int = 7001,
        pty: bool = False,
        params: RobotParams | None = None,
        tick_hz: float = 500.0,
        watchdog_s: float = 0.1,
        faults: FaultInjection | None = None,
    ) -> None:
        self.params = params or thesis()
        self.faults = faults or FaultInjection()
        self._random = random.Random(self.faults.seed)
        self.tick_hz, self.watchdog_s = tick_hz, watchdog_s
        self.robot = SimulatedRobot(
            self.params,
            settings=RobotSettings(prefilter_rad_s=1000.0),
            control_period_s=1.0 / tick_hz,
        )
        self._server: socket.socket | None = None
        self._pty: int | None = None
        self.device: str | None = None
        self.port = 0
        if pty:
            master, slave = os.openpty()
            tty.setraw(slave)
            self._pty, self._pty_slave = master, slave
            self.device = os.ttyname(slave)
        else:
            self._server = socket.create_server((host, port))
            self.port = self._server.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="spar-emulator", daemon=True)
        self.sessions = 0
        self.limits: tuple[float, float, float] | None = None
        """The limits of the newest accepted CONFIG (cable length min, max m; spine force N)."""

    def start(self) -> Emulator:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._server is not None:
            self._server.close()
        self._thread.join(timeout=5.0)
        if self._pty is not None:
            os.close(self._pty)
            os.close(self._pty_slave)

    def _serve(self) -> None:
        if self._pty is not None:  # one line, one console at a time on it
            while not self._stop.is_set():
                self._run_session(Link(FdStream(self._pty, owned=False)))
            return
        assert self._server is not None
        self._server.settimeout(0.2)
        while not self._stop.is_set():
            try:
                conn, _ = self._server.accept()
            except (TimeoutError, OSError):
                continue
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self.sessions += 1
            self._run_session(Link(SocketStream(conn)))

    def _send(
        self,
        link: Link,
        outbox: collections.deque[tuple[float, bytes]],
        kind: MessageType,
        *values: float | int,
    ) -> None:
        """Send a frame through the fault injection: dropped, corrupted or delayed."""
        injected, now = self.faults, time.monotonic()
        frame = link.frame(kind, *values)
        if injected.drop > 0.0 and self._random.random() < injected.drop:
            frame = b""
        elif injected.corrupt > 0.0 and self._random.random() < injected.corrupt:
            broken = bytearray(frame)
            broken[self._random.randrange(len(broken) - 1)] ^= 0x5A
            frame = bytes(broken)
        delay = injected.latency_s + injected.jitter_s * (2.0 * self._random.random() - 1.0)
        due = max(now + max(delay, 0.0), outbox[-1][0] if outbox else 0.0)
        if frame:
            outbox.append((due, frame))
        while outbox and outbox[0][0] <= now:
            link.write(outbox.popleft()[1])

    def _hello(self, link: Link) -> None:
        """Answer a HELLO: the protocol version, the rates and the watchdog (docs/protocol.md)."""
        rate = int(self.tick_hz)
        link.send(MessageType.HELLO, PROTOCOL_VERSION, rate, rate, int(1000 * self.watchdog_s))

    def _run_session(self, link: Link) -> None:
        try:
            hello = link.wait_for(MessageType.HELLO, 2.0)
        except LinkError:
            link.close()
            return
        if int(hello.values()[0]) != PROTOCOL_VERSION:
            link.close()
            return
        self._hello(link)
        session = _Session(link=link, last_reference_s=time.monotonic())
        period = 1.0 / self.tick_hz
        next_tick = time.perf_counter()
        last_seen = time.monotonic()
        started = last_seen
        outbox: collections.deque[tuple[float, bytes]] = collections.deque()
        frozen: list[float] | None = None
        while not self._stop.is_set() and not link.closed.is_set():
            now = time.monotonic()
            if link.received_at.get(MessageType.HELLO, 0.0) > last_seen:
                # a HELLO within a session restarts it: the e-stop is cleared
                session.estop = False
                self._hello(link)
            if link.received_at.get(MessageType.ESTOP, 0.0) > last_seen:
                session.estop = True
                link.send(MessageType.ESTOP_ACK)
            if link.received_at.get(MessageType.CONFIG, 0.0) > last_seen:
                low, high, force_max, current_a = link.latest[MessageType.CONFIG].values()
                amplifier_a = self.robot.params.amplifier.peak_current_a
                if 0.0 < low < high and force_max > 0.0 and 0.0 < current_a <= amplifier_a:
                    session.limits = self.limits = (float(low), float(high), float(force_max))
                else:  # e.g. more current than the amplifiers have: refused, limits kept
                    link.send(MessageType.FAULT, FAULT_CONFIG_REFUSED)
            if link.received_at.get(MessageType.HEARTBEAT, 0.0) > last_seen:
                try:
                    self._send(link, outbox, MessageType.HEARTBEAT)
                except LinkError:
                    break
            reference_at = link.received_at.get(MessageType.REFERENCE, 0.0)
            lost = self.faults.drop > 0.0 and self._random.random() < self.faults.drop
            if reference_at > last_seen and not session.estop and not lost:
                l1, l2, l3, force = link.latest[MessageType.REFERENCE].values()
                if session.limits is not None:
                    low, high, force_max = session.limits
                    l1, l2, l3 = (min(max(v, low), high) for v in (l1, l2, l3))
                    force = min(max(force, 0.0), force_max)
                self.robot.set_cable_length_setpoint([l1, l2, l3], prefiltered=True)
                if self.robot.settings.spine_mode == "active":
                    self.robot.configure(spine_force_n=float(force))
                session.last_reference_s = reference_at
            last_seen = now
            watchdog = now - session.last_reference_s > self.watchdog_s
            if watchdog or session.estop:
                if session.hold is None:  # latch where the cables are, once, and hold there
                    session.hold = self.robot.sample()["cable_length_m"]
                    self.robot.set_cable_length_setpoint(session.hold, prefiltered=True)
            else:
                session.hold = None
            self.robot.step()
            sample = self.robot.sample()
            faults = (FAULT_WATCHDOG if watchdog else 0) | (FAULT_ESTOP if session.estop else 0)
            age = now - started
            injected = self.faults
            if sample["faults"] or (
                injected.motor_fault_after_s is not None and age >= injected.motor_fault_after_s
            ):
                faults |= FAULT_THERMAL
            lengths = sample["cable_length_m"]
            if injected.freeze_sensor_after_s is not None and age >= injected.freeze_sensor_after_s:
                if frozen is None:
                    frozen = lengths
                lengths = frozen
            if injected.silent_after_s is not None and age >= injected.silent_after_s:
                outbox.clear()
                link.closed.wait(period)
                continue
            try:
                self._send(
                    link,
                    outbox,
                    MessageType.FEEDBACK,
                    *lengths,
                    *sample["cable_speed_m_s"],
                    *sample["motor_current_a"],
                    sample["spine_force_n"],
                    sample["theta1_rad"],
                    sample["theta2_rad"],
                    faults,
                    int(1e6 * (time.monotonic() - started)),
                )
            except LinkError:
                break
            next_tick += period
            delay = next_tick - time.perf_counter()
            if delay > 0.0:
                time.sleep(delay)
            else:
                next_tick = time.perf_counter()
        link.close()
