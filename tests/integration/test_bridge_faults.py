"""Faults the console handles on the link, each injected by the emulator (``FaultInjection``)."""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Iterator
from typing import Any

import pytest

from hardware_bridge.backend import FEEDBACK_TIMEOUT_S, BridgeBackend
from hardware_bridge.emulator import Emulator, FaultInjection
from hardware_bridge.link import Link, handshake
from hardware_bridge.protocol import MessageType
from hardware_bridge.transports import SocketStream
from sim.presets import thesis
from tests.integration.console_server import RunningConsole, running_console, wait_for_state


def _link(emulator: Emulator) -> Link:
    sock = socket.create_connection(("127.0.0.1", emulator.port), timeout=5)
    sock.settimeout(None)
    link = Link(SocketStream(sock))
    handshake(link, rate_hz=500, watchdog_ms=100, timeout_s=5.0)
    return link


@pytest.fixture
def console_with() -> Iterator[Any]:
    made: list[tuple[Emulator, Any]] = []

    def start(faults: FaultInjection) -> RunningConsole:
        emulator = Emulator(port=0, faults=faults).start()
        context = running_console(robot=f"tcp://127.0.0.1:{emulator.port}")
        made.append((emulator, context))
        return context.__enter__()

    yield start
    for emulator, context in made:
        context.__exit__(None, None, None)
        emulator.stop()


def test_corrupted_frames_are_dropped_counted_and_the_stream_goes_on() -> None:
    emulator = Emulator(port=0, faults=FaultInjection(corrupt=0.2, seed=1)).start()
    try:
        link = _link(emulator)
        time.sleep(0.5)
        stats = link.decoder.stats
        assert stats.dropped > 20  # ~20% of ~250 frames
        assert stats.frames > 150
        assert stats.bad_crc + stats.bad_cobs + stats.bad_length == stats.dropped
        link.close()
    finally:
        emulator.stop()


def test_dropped_frames_show_as_sequence_gaps() -> None:
    emulator = Emulator(port=0, faults=FaultInjection(drop=0.1, seed=2)).start()
    try:
        link = _link(emulator)
        time.sleep(0.5)
        assert link.stats.lost > 5
        assert link.stats.lost == pytest.approx(
            0.1 * (link.stats.received + link.stats.lost), rel=0.6
        )
        link.close()
    finally:
        emulator.stop()


def test_a_frozen_sensor_freezes_the_feedback() -> None:
    emulator = Emulator(port=0, faults=FaultInjection(freeze_sensor_after_s=0.2)).start()
    try:
        link = _link(emulator)
        time.sleep(0.4)
        start = link.wait_for(MessageType.FEEDBACK, 1.0).values()[:3]
        for _ in range(30):
            link.send(MessageType.REFERENCE, start[0] - 0.02, start[1], start[2], 111.2)
            time.sleep(0.01)
        assert link.wait_for(MessageType.FEEDBACK, 1.0).values()[:3] == start
        link.close()
    finally:
        emulator.stop()


def test_five_percent_dropped_frames_still_track_a_circle(console_with: Any) -> None:
    console = console_with(FaultInjection(drop=0.05, seed=3))
    with console.client() as api:
        ready = wait_for_state(api, lambda s: not s["faults"] and not s["estop"], 10.0)
        assert not ready["estop"], ready["estop_reason"]
        center = [0.0, 0.0, 1.5]
        spec = {
            "kind": "circle",
            "center_m": center,
            "radius_m": 0.1,
            "frequency_hz": 0.25,
            "revolutions": 1,
            "plane": "yz",
        }
        body = api.post("/api/trajectories", json=spec).json()
        run = api.post(f"/api/trajectories/{body['id']}/run")
        assert run.status_code == 202, run.text
        radii = []
        deadline = time.monotonic() + 15.0
        while time.monotonic() < deadline:
            state = api.get("/api/state").json()
            assert not state["estop"], state["estop_reason"]
            if (state["trajectory_progress"] or 0) > 0.25 and state["trajectory_id"]:
                radii.append(math.hypot(state["endpoint_m"][1], state["endpoint_m"][2] - 1.5))
            if state["trajectory_id"] is None and radii:
                break
            time.sleep(0.05)
    assert len(radii) > 20
    assert max(abs(r - 0.1) for r in radii) < 0.02


def test_a_silent_controller_faults_the_console_within_the_timeout(console_with: Any) -> None:
    console = console_with(FaultInjection(silent_after_s=1.5))
    with console.client() as api:
        wait_for_state(api, lambda s: not s["faults"], 10.0)
        state = wait_for_state(api, lambda s: s["estop"], 5.0)
        assert state["estop"] is True
        assert "link_lost" in state["estop_reason"]


def test_a_motor_fault_stops_motion(console_with: Any) -> None:
    console = console_with(FaultInjection(motor_fault_after_s=1.0))
    with console.client() as api:
        state = wait_for_state(api, lambda s: s["estop"], 8.0)
        assert "thermal_fault:controller" in state["estop_reason"]


def test_a_console_stall_is_not_a_lost_link() -> None:
    """When the console process stalls (garbage collection, a thread holding the GIL), the
    link reader cannot read the frames already waiting in the socket, and the loop's next tick
    may run before it does. That is not the controller's silence, so it is not ``link_lost``
    (``FEEDBACK_TIMEOUT_S``); here the reader is held off by taking the lock it updates under."""
    emulator = Emulator(port=0).start()
    backend = BridgeBackend(thesis(), f"tcp://127.0.0.1:{emulator.port}")
    backend.start()
    try:
        deadline = time.monotonic() + 5.0
        while "link_lost" in backend.sample()["faults"] and time.monotonic() < deadline:
            backend.step()
            time.sleep(0.002)
        for _ in range(20):
            backend.step()
            time.sleep(0.002)
        assert "link_lost" not in backend.sample()["faults"]
        link = backend._link
        assert link is not None
        with link._arrived:  # the reader waits here: a stall of 3 feedback timeouts
            time.sleep(3 * FEEDBACK_TIMEOUT_S)
            backend.step()
            assert "link_lost" not in backend.sample()["faults"]
        time.sleep(0.01)
        backend.step()
        assert "link_lost" not in backend.sample()["faults"]
    finally:
        backend.stop()
        emulator.stop()
