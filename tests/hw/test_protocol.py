"""Frames, CRCs, the byte budget and the streaming parsers (fuzzed with hypothesis)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from biped.errors import ValidationError
from biped.hw.protocol import (
    DOWN_FRAME_BYTES,
    UP_FRAME_BYTES,
    DownFrame,
    UpFrame,
    crc8,
    duty_levels,
    up_parser,
)
from biped.hw.spatial10_protocol import (
    MAX_PAYLOAD,
    SLAVES,
    MessageFrame,
    MessageParser,
    crc16,
    decode_slave_refs,
    encode_slave_refs,
    i2c_bus_time_s,
)
from biped.hw.transport import wire_time_s

counts = st.integers(-32768, 32767)
up_frames = st.builds(
    UpFrame, st.integers(0, 15), st.integers(0, 15), st.tuples(counts, counts, counts)
)


def test_each_direction_fits_the_period_at_9600_baud() -> None:
    # 960 bytes/s at 9600 8N1: 9.6 bytes per 10 ms period.
    assert len(UpFrame(0, 0, (0, 0, 0)).encode()) == UP_FRAME_BYTES == 9
    assert len(DownFrame(0, 0, (0, 0, 0)).encode()) == DOWN_FRAME_BYTES == 6
    assert wire_time_s(UP_FRAME_BYTES, 9600) == pytest.approx(9.375e-3)
    assert wire_time_s(DOWN_FRAME_BYTES, 9600) == pytest.approx(6.25e-3)
    assert wire_time_s(UP_FRAME_BYTES, 115200) == pytest.approx(0.78125e-3)


def test_check_values_of_the_crcs() -> None:
    # Published check values: CRC-16/CCITT-FALSE 0x29B1; CRC-8 0x2F with init 0xFF and
    # final XOR 0xFF gives 0xDF, so 0xDF ^ 0xFF without the final XOR.
    assert crc16(b"123456789") == 0x29B1
    assert crc8(b"123456789") == 0xDF ^ 0xFF


def test_round_trips_and_stop_frame() -> None:
    up = UpFrame(7, 0b1010, (-32768, 0, 32767))
    assert UpFrame.decode(up.encode()) == up
    stop = DownFrame.stop(3)
    assert DownFrame.decode(stop.encode()) == stop
    assert stop.brake == 0b111 and stop.duties[0] == pytest.approx(128 / 255)
    assert duty_levels([0.0, 0.5, 1.2]) == (0, 128, 255)
    with pytest.raises(ValidationError, match="counts"):
        UpFrame(0, 0, (40000, 0, 0))


def test_every_single_byte_corruption_is_detected() -> None:
    frame = UpFrame(5, 3, (1234, -42, 777)).encode()
    for position in range(1, len(frame)):
        for mask in range(1, 256):
            bad = bytearray(frame)
            bad[position] ^= mask
            assert crc8(bytes(bad[:-1])) != bad[-1]


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=400), st.integers(1, 50))
def test_random_bytes_never_raise_and_accept_only_good_crcs(data: bytes, chunk: int) -> None:
    parser = up_parser()
    out = []
    for i in range(0, len(data), chunk):
        out += parser.feed(data[i : i + chunk])
    for frame in out:
        raw = frame.encode()
        assert crc8(raw[:-1]) == raw[-1]
    assert parser.counters.frames == len(out)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(up_frames, min_size=3, max_size=8),
    st.binary(max_size=60),
    st.lists(st.tuples(st.integers(0, 10_000), st.integers(1, 255)), max_size=6),
)
def test_corrupted_streams_resynchronise_within_two_frames(
    frames: list[UpFrame], garbage: bytes, flips: list[tuple[int, int]]
) -> None:
    # Corrupt some frames of a first batch, then garbage, then the frames intact.
    first = bytearray(b"".join(f.encode() for f in frames))
    for position, mask in flips:
        first[position % len(first)] ^= mask
    stream = bytes(first) + garbage + b"".join(f.encode() for f in frames)
    parser = up_parser()
    out = parser.feed(stream)
    sent = {f.encode() for f in frames}
    for frame in out:
        raw = frame.encode()
        assert crc8(raw[:-1]) == raw[-1]
    # Resynchronised within two frames: all intact frames after the first are received.
    tail = out[-(len(frames) - 1) :]
    assert [f.encode() for f in tail] == [f.encode() for f in frames[1:]]
    assert all(f.encode() in sent for f in tail)


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=600), st.lists(st.binary(max_size=200), min_size=2, max_size=4))
def test_message_parser_is_robust(garbage: bytes, payloads: list[bytes]) -> None:
    frames = [MessageFrame(0x03, i, p) for i, p in enumerate(payloads)]
    parser = MessageParser()
    # An idle line after the frames (a longest frame's worth of zeros) lets a false sync in
    # the garbage that passed the header check (1 in 256) run into its CRC-16 and fail.
    idle = bytes(MAX_PAYLOAD + 7)
    out = parser.feed(garbage) + parser.feed(b"".join(f.encode() for f in frames) + idle)
    for frame in out:
        raw = frame.encode()
        assert crc16(raw[:-2]) == int.from_bytes(raw[-2:], "little")
    assert out[-(len(frames) - 1) :] == frames[1:]
    assert parser.counters.frames == len(out)


def test_slave_messages_and_the_i2c_budget() -> None:
    refs = [0.1 * i - 0.4 for i in range(10)]
    message = encode_slave_refs(70000, refs)
    sample, decoded = decode_slave_refs(message) or (None, ())
    assert sample == 70000 & 0xFFFF
    assert decoded == pytest.approx(refs, abs=5e-5)
    bad = bytearray(message)
    bad[5] ^= 0x10
    assert decode_slave_refs(bytes(bad)) is None
    # One broadcast and one status read fit a 1 ms sample at 400 kbit/s.
    status_bytes = 3 + 2 * max(len(s.joints) for s in SLAVES)
    assert i2c_bus_time_s(len(message)) + i2c_bus_time_s(status_bytes) < 1e-3
