"""One end of a protocol link over a byte stream (TCP, serial or a pty: ``transports``).

A :class:`Link` owns a reader thread that decodes frames into the newest message of each type
(latest value wins) and counts what it drops and what sequence numbers it never saw; sending is
thread-safe and numbers frames. :func:`handshake` exchanges HELLO and refuses a peer that speaks
another protocol version with a message that says both versions.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

from hardware_bridge.protocol import (
    PROTOCOL_VERSION,
    Frame,
    FrameDecoder,
    MessageType,
    encode_frame,
)
from hardware_bridge.transports import ByteStream

__all__ = ["Link", "LinkError", "LinkStats", "handshake"]


class LinkError(ConnectionError):
    """The link cannot be used (closed, silent, or a peer that speaks another version)."""


@dataclass
class LinkStats:
    received: int = 0
    sent: int = 0
    lost: int = 0
    """Frames the peer numbered that never arrived (sequence gaps)."""


@dataclass
class Link:
    """A protocol endpoint on a connected socket."""

    stream: ByteStream
    decoder: FrameDecoder = field(default_factory=FrameDecoder)
    stats: LinkStats = field(default_factory=LinkStats)
    latest: dict[MessageType, Frame] = field(default_factory=dict)
    received_at: dict[MessageType, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._send_lock = threading.Lock()
        self._state_lock = threading.Lock()
        self._sequence = 0
        self._peer_sequence: int | None = None
        self._arrived = threading.Condition(self._state_lock)
        self.closed = threading.Event()
        self._reader = threading.Thread(target=self._read_forever, daemon=True)
        self._reader.start()

    def frame(self, kind: MessageType, *values: float | int) -> bytes:
        """The next numbered frame, not yet sent (for :meth:`write`, e.g. after a delay)."""
        with self._send_lock:
            frame = encode_frame(kind, self._sequence, *values)
            self._sequence = (self._sequence + 1) & 0xFFFF
            return frame

    def write(self, frame: bytes) -> None:
        with self._send_lock:
            try:
                self.stream.write(frame)
            except OSError as exc:
                self.closed.set()
                raise LinkError(f"the link is closed: {exc}") from None
            self.stats.sent += 1

    def send(self, kind: MessageType, *values: float | int) -> None:
        self.write(self.frame(kind, *values))

    def wait_for(self, kind: MessageType, timeout_s: float, *, after: float = 0.0) -> Frame:
        """The newest ``kind`` frame received after ``after`` (monotonic s), waiting for it."""
        deadline = time.monotonic() + timeout_s
        with self._arrived:
            while self.received_at.get(kind, -1.0) <= after:
                left = deadline - time.monotonic()
                if left <= 0.0 or self.closed.is_set():
                    raise LinkError(f"no {kind.name} within {timeout_s:g} s")
                self._arrived.wait(left)
            return self.latest[kind]

    def close(self) -> None:
        self.closed.set()
        self.stream.close()

    def _read_forever(self) -> None:
        while not self.closed.is_set():
            data = self.stream.read_some()
            if data is None:
                self.closed.set()
                with self._arrived:
                    self._arrived.notify_all()
                return
            frames = self.decoder.feed(data)
            if not frames:
                continue
            now = time.monotonic()
            with self._arrived:
                for frame in frames:
                    if self._peer_sequence is not None:
                        self.stats.lost += (frame.sequence - self._peer_sequence - 1) & 0xFFFF
                    self._peer_sequence = frame.sequence
                    self.latest[frame.kind] = frame
                    self.received_at[frame.kind] = now
                    self.stats.received += 1
                self._arrived.notify_all()


def handshake(link: Link, *, rate_hz: int, watchdog_ms: int, timeout_s: float = 2.0) -> Frame:
    """Send HELLO and check the peer's; raises :class:`LinkError` on a version mismatch."""
    link.send(MessageType.HELLO, PROTOCOL_VERSION, rate_hz, rate_hz, watchdog_ms)
    try:
        hello = link.wait_for(MessageType.HELLO, timeout_s)
    except LinkError:
        foreign = link.decoder.stats.foreign_version
        if foreign is not None:
            raise LinkError(
                f"the controller speaks protocol version {foreign}; this console speaks "
                f"{PROTOCOL_VERSION}"
            ) from None
        raise
    version = int(hello.values()[0])
    if version != PROTOCOL_VERSION:
        raise LinkError(
            f"the controller speaks protocol version {version}; this console speaks "
            f"{PROTOCOL_VERSION}"
        )
    return hello
