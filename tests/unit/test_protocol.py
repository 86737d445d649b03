"""The wire protocol: round trips, resynchronisation after garbage, and a decoder that never
raises (hypothesis fuzzing)."""

from __future__ import annotations

import struct
import zlib

from hypothesis import given
from hypothesis import strategies as st

from hardware_bridge.protocol import (
    PAYLOADS,
    PROTOCOL_VERSION,
    FrameDecoder,
    MessageType,
    cobs_decode,
    cobs_encode,
    encode_frame,
)

floats = st.floats(-1e6, 1e6, allow_nan=False, width=32)


@given(st.binary(max_size=1000))
def test_cobs_round_trip_and_no_zero_inside(data: bytes) -> None:
    encoded = cobs_encode(data)
    assert 0 not in encoded
    assert cobs_decode(encoded) == data
    assert len(encoded) <= len(data) + 1 + len(data) // 254


@given(st.integers(0, 0xFFFF), st.lists(floats, min_size=4, max_size=4))
def test_reference_frame_round_trip(sequence: int, values: list[float]) -> None:
    frame = encode_frame(MessageType.REFERENCE, sequence, *values)
    assert frame.endswith(b"\x00")
    assert frame.count(0) == 1
    (decoded,) = FrameDecoder().feed(frame)
    assert decoded.kind is MessageType.REFERENCE
    assert decoded.sequence == sequence
    assert decoded.values() == struct.unpack("<ffff", struct.pack("<ffff", *values))


def test_feedback_frame_round_trip() -> None:
    values = [1.0, 1.1, 1.2, 0.01, -0.02, 0.0, 0.8, 0.9, 1.0, 111.2, 0.01, 1.57, 0b101, 123456789]
    (decoded,) = FrameDecoder().feed(encode_frame(MessageType.FEEDBACK, 7, *values))
    assert decoded.values()[-2:] == (0b101, 123456789)


@given(st.binary(max_size=300), st.integers(0, 0xFFFF))
def test_decoder_resynchronises_after_garbage(garbage: bytes, sequence: int) -> None:
    """Whatever came before, the frame after the next delimiter is found."""
    decoder = FrameDecoder()
    frame = encode_frame(MessageType.HEARTBEAT, sequence)
    frames = decoder.feed(garbage + b"\x00" + frame)
    assert frames
    assert frames[-1].kind is MessageType.HEARTBEAT
    assert frames[-1].sequence == sequence


@given(st.binary(max_size=2000))
def test_decoder_never_raises(data: bytes) -> None:
    decoder = FrameDecoder()
    for cut in range(0, len(data), 97):  # and in pieces, as a serial port delivers them
        decoder.feed(data[cut : cut + 97])
    assert decoder.stats.dropped >= 0


@given(st.integers(0, 30), st.integers(1, 255))
def test_a_corrupted_byte_drops_the_frame(position: int, flip: int) -> None:
    frame = bytearray(encode_frame(MessageType.REFERENCE, 3, 1.0, 2.0, 3.0, 100.0))
    index = position % (len(frame) - 1)
    frame[index] ^= flip
    decoder = FrameDecoder()
    frames = decoder.feed(bytes(frame))
    assert frames == []  # the CRC (or the COBS structure) catches every single-byte error
    assert decoder.stats.dropped >= 1


def test_wrong_version_is_refused_and_counted() -> None:
    body = struct.pack("<BBH", PROTOCOL_VERSION + 1, MessageType.HEARTBEAT, 0)
    body += struct.pack("<I", zlib.crc32(body))
    decoder = FrameDecoder()
    assert decoder.feed(cobs_encode(body) + b"\x00") == []
    assert decoder.stats.wrong_version == 1


def test_every_message_type_has_a_payload_layout() -> None:
    assert set(PAYLOADS) == set(MessageType)
    assert PAYLOADS[MessageType.FEEDBACK].size == 60  # the bandwidth budget in docs/protocol.md
