"""The protocol over real TCP on loopback: the console's link end against the emulator."""

from __future__ import annotations

import socket
import struct
import threading
import time
import zlib
from collections.abc import Iterator

import pytest

from hardware_bridge.emulator import FAULT_CONFIG_REFUSED, FAULT_ESTOP, FAULT_WATCHDOG, Emulator
from hardware_bridge.link import Link, LinkError, handshake
from hardware_bridge.protocol import MessageType, cobs_encode
from hardware_bridge.transports import SocketStream, open_stream


@pytest.fixture
def emulator() -> Iterator[Emulator]:
    running = Emulator(port=0).start()
    yield running
    running.stop()


@pytest.fixture
def link(emulator: Emulator) -> Iterator[Link]:
    sock = socket.create_connection(("127.0.0.1", emulator.port), timeout=5)
    sock.settimeout(None)
    connected = Link(SocketStream(sock))
    handshake(connected, rate_hz=500, watchdog_ms=100)
    yield connected
    connected.close()


def _lengths(link: Link) -> list[float]:
    values = link.wait_for(MessageType.FEEDBACK, 2.0).values()
    return [float(v) for v in values[:3]]


def _faults(link: Link) -> int:
    return int(link.wait_for(MessageType.FEEDBACK, 2.0, after=time.monotonic()).values()[12])


def test_references_move_the_emulated_cables(link: Link) -> None:
    start = _lengths(link)
    target = [start[0] - 0.01, start[1], start[2]]
    for _ in range(100):  # 1 s of references at 100 Hz
        link.send(MessageType.REFERENCE, *target, 111.2)
        time.sleep(0.01)
    moved = _lengths(link)
    assert moved[0] == pytest.approx(target[0], abs=1e-3)
    assert link.stats.received > 300  # feedback streams at the tick rate
    assert link.decoder.stats.dropped == 0


def test_config_limits_hold_the_references(link: Link) -> None:
    """CONFIG's cable length limits bound what the controller's servos are given."""
    start = _lengths(link)
    high = start[0] + 0.005
    link.send(MessageType.CONFIG, 0.5 * start[0], high, 150.0, 5.0)
    for _ in range(100):  # 1 s of references asking for 2 cm past the limit
        link.send(MessageType.REFERENCE, start[0] + 0.02, start[1], start[2], 111.2)
        time.sleep(0.01)
    assert _lengths(link)[0] == pytest.approx(high, abs=1e-3)  # at the limit, not past it


def test_a_config_the_amplifiers_cannot_honour_is_refused(link: Link) -> None:
    sent = time.monotonic()
    link.send(MessageType.CONFIG, 1.0, 2.0, 150.0, 1000.0)  # 1000 A
    assert int(link.wait_for(MessageType.FAULT, 2.0, after=sent).values()[0]) & (
        FAULT_CONFIG_REFUSED
    )
    start = _lengths(link)
    for _ in range(100):  # no limits were set: the reference is followed
        link.send(MessageType.REFERENCE, start[0] + 0.01, start[1], start[2], 111.2)
        time.sleep(0.01)
    assert _lengths(link)[0] == pytest.approx(start[0] + 0.01, abs=1e-3)


def test_watchdog_holds_and_reports_then_clears(link: Link) -> None:
    start = _lengths(link)
    link.send(MessageType.REFERENCE, *start, 111.2)
    time.sleep(0.25)  # silence past the 100 ms watchdog
    assert _faults(link) & FAULT_WATCHDOG
    held = _lengths(link)
    time.sleep(0.2)
    assert _lengths(link) == pytest.approx(held, abs=2e-4)  # holding position
    for _ in range(10):
        link.send(MessageType.REFERENCE, *start, 111.2)
        time.sleep(0.01)
    assert not _faults(link) & FAULT_WATCHDOG


def test_estop_reaches_the_controller_and_is_acknowledged(link: Link) -> None:
    sent = time.monotonic()
    link.send(MessageType.ESTOP)
    link.wait_for(MessageType.ESTOP_ACK, 2.0, after=sent)
    assert _faults(link) & FAULT_ESTOP


def test_a_controller_of_another_version_is_refused_clearly() -> None:
    console_end, controller_end = socket.socketpair()

    def old_controller() -> None:
        controller_end.recv(1024)
        body = struct.pack("<BBH", 9, MessageType.HELLO, 0) + struct.pack("<HHHH", 9, 500, 500, 100)
        body += struct.pack("<I", zlib.crc32(body))
        controller_end.sendall(cobs_encode(body) + b"\x00")

    threading.Thread(target=old_controller, daemon=True).start()
    link = Link(SocketStream(console_end))
    with pytest.raises(LinkError, match="speaks protocol version 9; this console speaks 1"):
        handshake(link, rate_hz=500, watchdog_ms=100, timeout_s=1.0)
    link.close()
    controller_end.close()


def test_spar_emulate_serves_the_protocol() -> None:
    """``spar emulate`` as its own process: a console-side link handshakes and gets feedback."""
    import subprocess
    import sys

    with subprocess.Popen(
        [sys.executable, "-m", "server.cli", "emulate", "--listen", "tcp://127.0.0.1:0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    ) as child:
        try:
            assert child.stdout is not None
            lines = iter(child.stdout.readline, "")
            line = next(text for text in lines if text.startswith("Spar"))
            port = int(line.rsplit(":", 1)[1])
            sock = socket.create_connection(("127.0.0.1", port), timeout=10)
            sock.settimeout(None)
            link = Link(SocketStream(sock))
            handshake(link, rate_hz=500, watchdog_ms=100, timeout_s=10.0)
            assert len(_lengths(link)) == 3
            link.close()
        finally:
            child.terminate()
            child.wait(timeout=10)


def test_the_protocol_over_a_real_pseudo_terminal_with_pyserial() -> None:
    """The serial path: the emulator on a pty, the console side through pyserial at 921600."""
    emulator = Emulator(pty=True).start()
    try:
        assert emulator.device is not None
        link = Link(open_stream(f"serial://{emulator.device}?baud=921600"))
        handshake(link, rate_hz=500, watchdog_ms=100, timeout_s=5.0)
        start = _lengths(link)
        for _ in range(60):
            link.send(MessageType.REFERENCE, start[0] - 0.005, start[1], start[2], 111.2)
            time.sleep(0.01)
        assert _lengths(link)[0] == pytest.approx(start[0] - 0.005, abs=1e-3)
        assert link.decoder.stats.dropped == 0
        link.close()
    finally:
        emulator.stop()
