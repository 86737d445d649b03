"""The wire protocol between the console and a robot controller, version 1 (``docs/protocol.md``).

A frame on the byte stream is ``COBS(body) 0x00``: COBS leaves no zero byte inside a frame, so
the zero delimits frames and a receiver that starts mid-stream, or meets garbage, loses at most
the frame it is in. The body is little-endian::

    u8 version | u8 type | u16 sequence | payload | u32 CRC-32 (of everything before it)

Messages (payload layouts in :data:`PAYLOADS`): HELLO (protocol version, rates), CONFIG (limits),
REFERENCE (three cable lengths and a spine force, m and N), FEEDBACK (cable lengths, speeds,
currents, spine force, gimbal angles, fault bits, controller time), HEARTBEAT, ESTOP, ESTOP_ACK,
FAULT. :class:`FrameDecoder` never raises, whatever bytes it is fed; it counts what it drops.
"""

from __future__ import annotations

import enum
import struct
import zlib
from dataclasses import dataclass, field

__all__ = [
    "PAYLOADS",
    "PROTOCOL_VERSION",
    "DecodeStats",
    "Frame",
    "FrameDecoder",
    "MessageType",
    "cobs_decode",
    "cobs_encode",
    "decode_payload",
    "encode_frame",
]

PROTOCOL_VERSION = 1
_HEADER = struct.Struct("<BBH")
_CRC = struct.Struct("<I")
MAX_BODY = 256
"""Longest body accepted; a longer run without a delimiter is garbage."""


class MessageType(enum.IntEnum):
    HELLO = 1
    CONFIG = 2
    REFERENCE = 3
    FEEDBACK = 4
    HEARTBEAT = 5
    ESTOP = 6
    ESTOP_ACK = 7
    FAULT = 8


PAYLOADS: dict[MessageType, struct.Struct] = {
    # protocol version, reference rate Hz, feedback rate Hz, watchdog ms
    MessageType.HELLO: struct.Struct("<HHHH"),
    # cable length min/max m, spine force max N, current limit A
    MessageType.CONFIG: struct.Struct("<ffff"),
    # cable lengths L1..L3 m, spine force N
    MessageType.REFERENCE: struct.Struct("<ffff"),
    # lengths 3 m, speeds 3 m/s, currents 3 A, spine force N, θ1 θ2 rad, fault bits, time µs
    MessageType.FEEDBACK: struct.Struct("<3f3f3ffffIQ"),
    MessageType.HEARTBEAT: struct.Struct("<"),
    MessageType.ESTOP: struct.Struct("<"),
    MessageType.ESTOP_ACK: struct.Struct("<"),
    # fault bits
    MessageType.FAULT: struct.Struct("<I"),
}


def cobs_encode(data: bytes) -> bytes:
    """Consistent Overhead Byte Stuffing: ``data`` with no zero byte (one byte longer per 254)."""
    out = bytearray()
    block = bytearray()
    for byte in data:
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
        else:
            block.append(byte)
            if len(block) == 254:
                out.append(255)
                out += block
                block.clear()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes | None:
    """Inverse of :func:`cobs_encode`; None if ``data`` is not a valid encoding."""
    out = bytearray()
    index = 0
    while index < len(data):
        code = data[index]
        end = index + code
        if code == 0 or end > len(data):
            return None
        block = data[index + 1 : end]
        if 0 in block:
            return None
        out += block
        index = end
        if code != 255 and index < len(data):
            out.append(0)
    return bytes(out)


def encode_frame(kind: MessageType, sequence: int, *values: float | int) -> bytes:
    """A whole frame, delimiter included."""
    payload = PAYLOADS[kind].pack(*values)
    body = _HEADER.pack(PROTOCOL_VERSION, int(kind), sequence & 0xFFFF) + payload
    body += _CRC.pack(zlib.crc32(body))
    return cobs_encode(body) + b"\x00"


@dataclass(frozen=True)
class Frame:
    """One checked frame."""

    version: int
    kind: MessageType
    sequence: int
    payload: bytes

    def values(self) -> tuple[float | int, ...]:
        return decode_payload(self.kind, self.payload)


def decode_payload(kind: MessageType, payload: bytes) -> tuple[float | int, ...]:
    values: tuple[float | int, ...] = PAYLOADS[kind].unpack(payload)
    return values


@dataclass
class DecodeStats:
    frames: int = 0
    bad_cobs: int = 0
    bad_crc: int = 0
    bad_type: int = 0
    bad_length: int = 0
    oversize: int = 0
    wrong_version: int = 0
    foreign_version: int | None = None
    """The version byte of the last well-formed frame of another protocol version."""

    @property
    def dropped(self) -> int:
        return (
            self.bad_cobs
            + self.bad_crc
            + self.bad_type
            + self.bad_length
            + self.oversize
            + self.wrong_version
        )


@dataclass
class FrameDecoder:
    """Splits a byte stream into checked frames; never raises."""

    stats: DecodeStats = field(default_factory=DecodeStats)
    _buffer: bytearray = field(default_factory=bytearray)
    _skipping: bool = False

    def feed(self, data: bytes) -> list[Frame]:
        frames = []
        for byte in data:
            if byte != 0:
                if self._skipping:
                    continue
                self._buffer.append(byte)
                if len(self._buffer) > MAX_BODY + 8:
                    self.stats.oversize += 1
                    self._buffer.clear()
                    self._skipping = True  # drop the rest of this run up to the next delimiter
                continue
            if self._skipping:
                self._skipping = False
                continue
            if self._buffer:
                frame = self._check(bytes(self._buffer))
                self._buffer.clear()
                if frame is not None:
                    frames.append(frame)
        return frames

    def _check(self, encoded: bytes) -> Frame | None:
        body = cobs_decode(encoded)
        if body is None:
            self.stats.bad_cobs += 1
            return None
        if len(body) < _HEADER.size + _CRC.size:
            self.stats.bad_length += 1
            return None
        (crc,) = _CRC.unpack(body[-_CRC.size :])
        if zlib.crc32(body[: -_CRC.size]) != crc:
            self.stats.bad_crc += 1
            return None
        version, kind, sequence = _HEADER.unpack(body[: _HEADER.size])
        if version != PROTOCOL_VERSION:
            self.stats.wrong_version += 1
            self.stats.foreign_version = version
            return None
        try:
            message = MessageType(kind)
        except ValueError:
            self.stats.bad_type += 1
            return None
        payload = body[_HEADER.size : -_CRC.size]
        if len(payload) != PAYLOADS[message].size:
            self.stats.bad_length += 1
            return None
        self.stats.frames += 1
        return Frame(version=version, kind=message, sequence=sequence, payload=payload)
