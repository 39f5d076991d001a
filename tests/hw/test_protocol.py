"""Frames, CRCs, the byte budget and the streaming parsers (fuzzed with hypothesis).

The CRCs are checked against a bit-by-bit reference written here, independently of the
table-driven ones in ``biped.hw.crc``, and every frame a parser returns must be one that was
sent, byte for byte: a parser that skipped its CRC comparison fails these tests.
"""

from __future__ import annotations

import random
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from biped.errors import ValidationError
from biped.hw.transport import wire_time_s
from biped.robots.planar6.latency import link_delay_periods
from biped.robots.planar6.protocol import (
    DOWN_FRAME_BYTES,
    LEG_LEFT,
    LEG_RIGHT,
    MAX_COMMAND_AGE,
    PROTOCOL_VERSION,
    STATUS_BOOTED,
    STATUS_LINK_ERROR,
    STATUS_NO_COMMAND,
    STATUS_WATCHDOG,
    UP_FRAME_BYTES,
    DownFrame,
    InfoFrame,
    UpFrame,
    check_down,
    check_up,
    crc8,
    duty_levels,
    up_parser,
)
from biped.robots.spatial10.protocol import (
    MAX_PAYLOAD,
    SLAVES,
    MessageFrame,
    MessageParser,
    crc16,
    decode_slave_refs,
    encode_slave_refs,
    i2c_bus_time_s,
)

counts = st.integers(-32768, 32767)
up_frames = st.builds(
    UpFrame,
    st.integers(0, 15),
    st.integers(0, 15).filter(lambda s: s != 0x3),
    st.tuples(counts, counts, counts),
)


def _reference_crc(data: bytes, width: int, polynomial: int, initial: int) -> int:
    """A CRC computed bit by bit from its definition (MSB first, no reflection, no XOR)."""
    top, mask = 1 << (width - 1), (1 << width) - 1
    crc = initial
    for byte in data:
        for bit in range(7, -1, -1):
            feedback = bool(crc & top) != bool((byte >> bit) & 1)
            crc = ((crc << 1) & mask) ^ (polynomial if feedback else 0)
    return crc


def _up_checks(raw: bytes) -> bool:
    """Whether 9 bytes are a valid up frame by the reference CRC-8."""
    return raw[0] == 0xA5 and _reference_crc(raw[:-1], 8, 0x2F, 0xFF) == raw[-1]


def test_each_direction_fits_the_period_at_9600_baud() -> None:
    # 960 bytes/s at 9600 8N1: 9.6 bytes per 10 ms period, in each direction.
    assert len(UpFrame(0, 0, (0, 0, 0)).encode()) == UP_FRAME_BYTES == 9
    assert len(InfoFrame(LEG_LEFT, 3, 0, 0).encode()) == UP_FRAME_BYTES
    assert len(DownFrame(0, 0, (0, 0, 0), LEG_RIGHT).encode()) == DOWN_FRAME_BYTES == 7
    assert wire_time_s(UP_FRAME_BYTES, 9600) == pytest.approx(9.375e-3)
    assert wire_time_s(DOWN_FRAME_BYTES, 9600) == pytest.approx(7.2917e-3, abs=1e-7)
    assert wire_time_s(UP_FRAME_BYTES, 115200) == pytest.approx(0.78125e-3)
    # Up, the 1 ms phase guard, 1 ms of computing and down still fit two periods at 9600.
    assert wire_time_s(UP_FRAME_BYTES + DOWN_FRAME_BYTES, 9600) + 2e-3 < 0.02
    assert link_delay_periods(9600) == 2 and link_delay_periods(115200) == 1


def test_check_values_of_the_crcs() -> None:
    # Published check values: CRC-16/CCITT-FALSE 0x29B1; CRC-8 0x2F with init 0xFF and
    # final XOR 0xFF gives 0xDF, so 0xDF ^ 0xFF without the final XOR.
    assert crc16(b"123456789") == 0x29B1
    assert crc8(b"123456789") == 0xDF ^ 0xFF == 0x20  # the value hw/crc.py states
    assert crc8(b"123456789", initial=0x00) == 0x3E  # CRC-8/OPENSAFETY: init 0, not ours
    rng = random.Random(3)
    for _ in range(300):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(40)))
        assert crc8(data) == _reference_crc(data, 8, 0x2F, 0xFF)
        assert crc16(data) == _reference_crc(data, 16, 0x1021, 0xFFFF)


def test_round_trips_stop_and_request() -> None:
    up = UpFrame(7, 0b1010, (-32768, 0, 32767))
    assert check_up(up.encode()) == up
    info = InfoFrame(LEG_LEFT, 3, 0x2BEEF, 0b1001)
    assert check_up(info.encode()) == info
    assert info.seq == 0xF
    stop = DownFrame.stop()
    assert check_down(stop.encode(), LEG_RIGHT, 1234) == stop
    assert stop.is_stop and stop.duties[0] == pytest.approx(128 / 255)
    request = DownFrame.info_request()
    assert check_down(request.encode(), LEG_LEFT, 77) == request and not request.is_stop
    # A key-0 frame that is neither a stop nor a request does not check.
    half = DownFrame(0, 0b011, (128, 128, 128), 0)
    assert check_down(half.encode(), LEG_RIGHT, 5) is None
    assert duty_levels([0.0, 0.5, 1.2]) == (0, 128, 255)
    with pytest.raises(ValidationError, match="counts"):
        UpFrame(0, 0, (40000, 0, 0))
    with pytest.raises(ValidationError, match="status"):
        UpFrame(0, 0x3, (0, 0, 0))  # the info frame's status


def test_a_command_checks_only_on_its_board_for_its_frame() -> None:
    # Every counter value a board can have: the command checks exactly while it answers one
    # of the board's last 16 frames (a hidden-bits burst <= 16 bits: CRC-16 catches it).
    answers = 0x4A37
    raw = DownFrame(answers, 0b001, (10, 20, 30), LEG_RIGHT).encode()
    taken = []
    for counter in range(1 << 16):
        frame = check_down(raw, LEG_RIGHT, counter)
        if frame is not None:
            assert frame.answers == answers and frame.levels == (10, 20, 30)
            taken.append((counter - answers) % (1 << 16))
        assert check_down(raw, LEG_LEFT, counter) is None or counter % 16 != answers % 16
    assert taken == list(range(16))


def test_a_command_of_another_block_checks_only_by_chance() -> None:
    # A recorded command played back in a later block (another boot, or the same boot 655 s
    # on) differs in the hidden block bytes too. Block 0 against block 1 is one differing
    # bit 21 bits ahead of the low-16 field's end: the CRC misses only the few such patterns
    # that are multiples of its polynomial (for arbitrary block differences about 2^-16 per
    # try). 16 recorded commands, each tried at every number of the next block where the
    # board would take it (ages 1-3): none passes. Without the block in the CRC each would
    # pass at the number with its own low 16 bits.
    rng = random.Random(5)
    passed = tries = 0
    for _ in range(16):
        answers = rng.randrange(1 << 16)
        raw = DownFrame(answers, 0, (rng.randrange(256), 7, 200), LEG_RIGHT).encode()
        for counter in range(1 << 16, 2 << 16):
            age = (counter - answers) % 16
            if 1 <= age <= MAX_COMMAND_AGE:
                tries += 1
                passed += check_down(raw, LEG_RIGHT, counter) is not None
        assert check_down(raw, LEG_RIGHT, (1 << 16) + answers + 1) is None  # same low bits
    assert tries == 16 * 12_288
    assert passed == 0


def test_a_command_that_lost_its_last_byte_never_checks() -> None:
    # Read with the next frame's sync byte in place of its last byte, a command differs from
    # one that checks in exactly that byte (its last byte is never the sync byte: the spare
    # bit), and the CRC-16 detects every single-byte error. Version 2 passed 1 in 256.
    rng = random.Random(8)
    spare = 0
    for _ in range(100_000):
        answers = rng.randrange(1 << 32)
        frame = DownFrame(answers, rng.randrange(8), (rng.randrange(256),) * 3, LEG_RIGHT)
        raw = frame.encode()
        assert raw[-1] != 0x5A
        spare += bool(raw[1] & 0x8)
        board = (answers + rng.randrange(1, MAX_COMMAND_AGE + 1)) % (1 << 32)
        assert check_down(raw, LEG_RIGHT, board) == frame
        assert check_down(raw[:-1] + b"\x5a", LEG_RIGHT, board) is None
    assert 300 < spare < 500  # about 1 in 256 needed the spare bit


def test_every_single_byte_corruption_is_detected() -> None:
    frames = [
        (UpFrame(5, 0b1100, (1234, -42, 777)).encode(), "up"),
        (InfoFrame(LEG_RIGHT, 3, 0x30025, 1).encode(), "up"),
        (DownFrame(37, 0b010, (1, 128, 255), LEG_RIGHT).encode(), "down"),
        (DownFrame.stop().encode(), "down"),
    ]
    for frame, direction in frames:
        for position in range(1, len(frame)):
            for mask in range(1, 256):
                bad = bytearray(frame)
                bad[position] ^= mask
                if direction == "up":
                    assert check_up(bytes(bad)) is None, (position, mask)
                else:
                    assert check_down(bytes(bad), LEG_RIGHT, 38) is None, (position, mask)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=400), st.integers(1, 50))
def test_random_bytes_never_raise_and_accept_only_good_crcs(data: bytes, chunk: int) -> None:
    # Seed the garbage with sync bytes so that windows get checked at all.
    data = bytes(b if i % 7 else 0xA5 for i, b in enumerate(data))
    parser = up_parser()
    out = []
    for i in range(0, len(data), chunk):
        out += parser.feed(data[i : i + chunk])
    for frame in out:
        raw = frame.encode()
        assert raw in data and _up_checks(raw)
    assert parser.counters.frames == len(out)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(up_frames, min_size=3, max_size=8),
    st.binary(max_size=60),
    st.lists(st.tuples(st.integers(0, 10_000), st.integers(1, 255)), max_size=6),
    st.integers(1, 20),
)
def test_corrupted_streams_resynchronise_and_never_pass_a_bad_frame(
    frames: list[UpFrame], garbage: bytes, flips: list[tuple[int, int]], chunk: int
) -> None:
    # Corrupt some frames of a first batch, then garbage, then the frames intact.
    first = bytearray(b"".join(f.encode() for f in frames))
    for position, mask in flips:
        first[position % len(first)] ^= mask
    stream = bytes(first) + garbage + b"".join(f.encode() for f in frames) + b"\xa5"
    parser = up_parser()
    out = []
    for i in range(0, len(stream), chunk):
        out += parser.feed(stream[i : i + chunk])
    for frame in out:  # each one checks by the reference CRC and was on the line whole
        raw = frame.encode()
        assert raw in stream and _up_checks(raw)
    # Resynchronised: all intact frames after the first are received (the last one is
    # confirmed by the sync byte after it).
    tail = out[-(len(frames) - 1) :]
    assert [f.encode() for f in tail] == [f.encode() for f in frames[1:]]


def test_hunting_takes_a_frame_only_when_the_next_one_starts_after_it() -> None:
    frames = [UpFrame(i, 0, (i, -i, 2 * i)).encode() for i in range(3)]
    parser = up_parser()
    assert parser.feed(b"\x00\x17" + frames[0]) == []  # hunting: waits for a sync byte
    assert parser.feed(frames[1][:1]) == [check_up(frames[0])]
    assert parser.feed(frames[1][1:]) == [check_up(frames[1])]  # in sync: at once
    # A window that checks but is followed by anything else is not taken.
    lone = up_parser()
    assert lone.feed(b"\x00" + frames[2] + b"\x00" * 10) == []
    assert lone.counters.unconfirmed == 1


def test_truncated_frames_and_foreign_frames_give_few_false_frames() -> None:
    # 40,000 frames each cut at a random byte, each followed by an intact one; then 40,000
    # of the other direction's frames: a false frame needs a chance CRC match (1/256) and
    # a sync byte right after it (about 1/256). benchmarks/fuzz_planar6.py measures it on
    # a million frames, before and after this rule.
    rng = random.Random(11)
    parser = up_parser()
    sent: set[bytes] = set()
    false = 0
    for k in range(40_000):
        counts3 = (rng.randrange(-32768, 32768), rng.randrange(-500, 500), rng.randrange(256))
        good = UpFrame(k % 16, rng.choice([0, 8, 4, 1]), counts3).encode()
        cut = good[: rng.randrange(1, UP_FRAME_BYTES)]
        sent.add(good)
        false += sum(f.encode() not in sent for f in parser.feed(cut + good))
    assert false <= 3, false
    # (40,000 x 1/256 x 1/256: 0.6 expected; this stream gives 2)
    foreign = up_parser()
    stream = b"".join(
        DownFrame(rng.randrange(65536), 0, (rng.randrange(256), 128, 0xA5), LEG_RIGHT).encode()
        for _ in range(40_000)
    )
    assert len(foreign.feed(stream)) <= 3


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=600), st.lists(st.binary(max_size=192), min_size=2, max_size=4))
def test_message_parser_is_robust(garbage: bytes, payloads: list[bytes]) -> None:
    # COM frames of legal lengths (3 + 4 x count bytes), whatever the knots' bytes.
    frames = [
        MessageFrame(0x03, i, struct.pack("<HB", 0, len(p) // 4) + p[: len(p) // 4 * 4])
        for i, p in enumerate(payloads)
    ]
    parser = MessageParser()
    # An idle line after the frames (a longest frame's worth of zeros) lets a false sync in
    # the garbage that passed the header check run into its CRC-16 and fail.
    idle = bytes(MAX_PAYLOAD + 7)
    out = parser.feed(garbage) + parser.feed(b"".join(f.encode() for f in frames) + idle)
    for frame in out:  # each one checks by the reference CRC-16
        raw = frame.encode()
        assert _reference_crc(raw[:-2], 16, 0x1021, 0xFFFF) == int.from_bytes(raw[-2:], "little")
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


def test_frames_are_the_bytes_of_docs_protocol_md() -> None:
    # Protocol version 3, byte by byte as docs/protocol.md lays it out (and as the C firmware
    # reads it); CRCs by the bit-by-bit reference above.
    up = UpFrame(7, 0b1010, (-2, 300, 0)).encode()
    body = bytes((0xA5, 0x7A, 0xFE, 0xFF, 0x2C, 0x01, 0x00, 0x00))
    assert up == body + bytes((_reference_crc(body, 8, 0x2F, 0xFF),))
    # Info frame of the left leg (id 2), protocol 3, frame 0x1234BEEF, status 0b01: the
    # number's low 4 bits in byte 1, bits 4-31 and the status in the u32 of bytes 4-7.
    info = InfoFrame(LEG_LEFT, PROTOCOL_VERSION, 0x1234BEEF, 0b01).encode()
    body = bytes((0xA5, 0xF3, 2, 3, 0xEE, 0x4B, 0x23, 0x11))
    assert info == body + bytes((_reference_crc(body, 8, 0x2F, 0xFF),))
    assert check_up(info) == InfoFrame(LEG_LEFT, 3, 0x1234BEEF, 0b01)
    # A command for the right board (key 1) answering frame 0x00024A37: the block (0x0002)
    # and bits 12-15 (0x4) and 4-11 (0xA3) of the number are covered by the CRC, not sent.
    down = DownFrame(0x24A37, 0b101, (10, 20, 30), LEG_RIGHT).encode()
    sent = bytes((0x5A, 0x75, 10, 20, 30))
    crc = _reference_crc(bytes((1, 0x5A, 0, 2, 0x4, 0xA3)) + sent[1:], 16, 0x1021, 0xFFFF)
    assert down == sent + struct.pack("<H", crc)
    # Where the CRC's high byte would be the sync byte, bit 3 (the spare bit) is set.
    spare = DownFrame(0x55, 0, (1, 2, 3), LEG_RIGHT)
    plain = bytes((0x5A, 0x50, 1, 2, 3))
    assert (
        _reference_crc(bytes((1, 0x5A, 0, 0, 0, 0x05)) + plain[1:], 16, 0x1021, 0xFFFF) >> 8 == 0x5A
    )
    body = bytes((0x5A, 0x58, 1, 2, 3))
    crc = _reference_crc(bytes((1, 0x5A, 0, 0, 0, 0x05)) + body[1:], 16, 0x1021, 0xFFFF)
    assert spare.encode() == body + struct.pack("<H", crc)
    assert check_down(spare.encode(), LEG_RIGHT, 0x57) == spare
    # A request: key 0, bit 3 set, every brake on, duties 128.
    request = DownFrame.info_request().encode()
    assert request[:5] == bytes((0x5A, 0x0F, 128, 128, 128))
    crc = _reference_crc(bytes((0, 0x5A, 0, 0, 0, 0)) + request[1:5], 16, 0x1021, 0xFFFF)
    assert request[5:] == struct.pack("<H", crc)
    # The frame numbers are 32 bits.
    assert InfoFrame(LEG_RIGHT, 3, 0xFFFFFFFF, 0).counter == 0xFFFFFFFF
    with pytest.raises(ValidationError, match="counter"):
        InfoFrame(LEG_RIGHT, 3, 1 << 32, 0)


def test_status_bits_command_age_and_count_range_of_the_spec() -> None:
    # docs/protocol.md: status bits 0-3 BOOTED, WATCHDOG, LINK_ERROR, NO_COMMAND; a board
    # applies a command answering one of its last 3 frames; counts are int16.
    assert (STATUS_BOOTED, STATUS_WATCHDOG, STATUS_LINK_ERROR, STATUS_NO_COMMAND) == (1, 2, 4, 8)
    assert MAX_COMMAND_AGE == 3
    assert check_up(UpFrame(0, 0, (-32768, 0, 32767)).encode()) is not None
    for counts in ((32768, 0, 0), (0, -32769, 0)):
        with pytest.raises(ValidationError, match="counts"):
            UpFrame(0, 0, counts)
    # A command names the up frame it answers by 4 bits; the board, at number n, reads the
    # full number back modulo 2^32, across a block's end and across the wrap.
    for answers, board in ((0x1FFFE, 0x20001), (0xFFFFFFFE, 0x1)):
        raw = DownFrame(answers, 0, (1, 2, 3), LEG_LEFT).encode()
        assert check_down(raw, LEG_LEFT, board) == DownFrame(answers, 0, (1, 2, 3), LEG_LEFT)


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: UpFrame(16, 0, (0, 0, 0)), "seq"),
        (lambda: UpFrame(0, 16, (0, 0, 0)), "status"),
        (lambda: InfoFrame(256, 3, 0, 0), "leg"),
        (lambda: InfoFrame(LEG_LEFT, 3, 0, 16), "flags"),
        (lambda: DownFrame(1 << 32, 0, (0, 0, 0), LEG_LEFT), "answers"),
        (lambda: DownFrame(1, 8, (0, 0, 0), LEG_LEFT), "brake"),
        (lambda: DownFrame(1, 0, (0, 0, 256), LEG_LEFT), "levels"),
        (lambda: DownFrame(1, 0, (0, 0, 0), 256), "leg"),
    ],
)
def test_a_field_one_past_its_bits_is_refused(build: object, field: str) -> None:
    with pytest.raises(ValidationError) as raised:
        build()  # type: ignore[operator]
    assert raised.value.field == field


def test_every_field_at_its_largest_value_round_trips() -> None:
    up = UpFrame(15, 15, (32767, -32768, 0))
    assert check_up(up.encode()) == up
    info = InfoFrame(255, 255, 0xFFFFFFFF, 15)
    assert check_up(info.encode()) == info
    down = DownFrame(0xFFFFFFFF, 7, (255, 255, 255), LEG_RIGHT)
    assert check_down(down.encode(), LEG_RIGHT, 0x0000) == down


def test_spatial10_frames_types_and_lengths_are_those_of_docs_protocol_md() -> None:
    from biped.robots.spatial10 import protocol as s10

    codes = [s10.HEADER, s10.SWING, s10.COM, s10.ARC, s10.START, s10.STOP, s10.KEEPALIVE]
    assert codes == [0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07]
    assert [s10.ACK, s10.TELEMETRY, s10.FAULT, s10.SESSION] == [0x81, 0x82, 0x83, 0x84]
    assert s10.HELLO == 0x08 and s10.PROTOCOL_VERSION == 2
    bits = [s10.STATUS_UPLOADED, s10.STATUS_WALKING, s10.STATUS_DONE, s10.STATUS_BRAKED]
    assert [*bits, s10.STATUS_SLAVE_ERROR, s10.STATUS_FAULT] == [1, 2, 4, 8, 16, 32]
    lengths = {s10.HEADER: 23, s10.SWING: 18, s10.START: 0, s10.STOP: 0, s10.KEEPALIVE: 2}
    lengths |= {s10.HELLO: 4, s10.ACK: 3, s10.TELEMETRY: 26, s10.FAULT: 64, s10.SESSION: 17}
    for kind in [*codes, s10.HELLO, s10.ACK, s10.TELEMETRY, s10.FAULT, s10.SESSION]:
        legal = [n for n in range(256) if s10.payload_length_ok(kind, n)]
        if kind in (s10.COM, s10.ARC):
            assert legal == [3 + 4 * count for count in range(49)]  # count 0-48
        else:
            assert legal == [lengths[kind]]
    assert not any(s10.payload_length_ok(0x09, n) for n in range(256))
    # A KEEPALIVE with PC tick 0x1234, sequence 9, byte by byte.
    raw = MessageFrame(s10.KEEPALIVE, 9, b"\x34\x12").encode()
    head = bytes((0xC3, 0x07, 9, 2))
    body = head + bytes((_reference_crc(head, 8, 0x2F, 0xFF),)) + b"\x34\x12"
    assert raw == body + struct.pack("<H", _reference_crc(body, 16, 0x1021, 0xFFFF))
    assert len(MessageFrame(s10.COM, 0, bytes(200)).encode()) == 207  # 7 bytes of overhead
    with pytest.raises(ValidationError, match="payload"):
        MessageFrame(s10.COM, 0, bytes(201))
    for kind, seq in ((s10.COM, 256), (256, 0), (-1, 0)):
        with pytest.raises(ValidationError, match="kind/seq"):
            MessageFrame(kind, seq)


def test_spatial10_bus_messages_byte_by_byte() -> None:
    # docs/protocol.md: the reference broadcast goes to the general-call address 0 with
    # command 1, sample (low 16 bits) and θ1…θ10 as int16 in 1e-4 rad, then CRC-8.
    refs = [0.1234, -0.5, 0.0, 1.0, -1.0, 0.25, 0.0001, -0.0001, 3.2767, -3.2768]
    raw = encode_slave_refs(0x12345, refs)
    units = [1234, -5000, 0, 10000, -10000, 2500, 1, -1, 32767, -32768]
    body = struct.pack("<BBH10h", 0x00, 0x01, 0x2345, *units)
    assert raw == body + bytes((_reference_crc(body, 8, 0x2F, 0xFF),))
    assert decode_slave_refs(raw) == (0x2345, tuple(u * 1e-4 for u in units))


def test_parser_counters_of_a_known_stream() -> None:
    # Three stray bytes, two frames, a frame with a bad CRC, two frames, a stray byte in
    # sync, two frames, read by a parser fed byte by byte (not strict, as a board's).
    # No 0xA5 inside any frame, so every sync byte starts one.
    from biped.robots.planar6.protocol import FrameParser

    good = [UpFrame(seq, 0, (seq, 2 * seq, -seq)) for seq in range(1, 7)]
    raw = [frame.encode() for frame in good]
    bad = bytearray(UpFrame(9, 0, (9, 9, 9)).encode())
    bad[-1] ^= 0x01
    assert not any(0xA5 in frame[1:] for frame in [*raw, bytes(bad)])
    stream = b"\x01\x02\x03" + raw[0] + raw[1] + bytes(bad) + raw[2] + raw[3]
    stream += b"\x00" + raw[4] + raw[5]
    parser = FrameParser(0xA5, UP_FRAME_BYTES, check_up)
    assert [frame for byte in stream for frame in parser.feed(bytes((byte,)))] == good
    counters = parser.counters
    assert (counters.frames, counters.bad_crc, counters.sync_lost) == (6, 1, 1)
    assert counters.bytes_skipped == 3 + 9 + 1  # the strays and the bad frame
    assert counters.unconfirmed == 0
    # Fed all at once, the same frames and counts.
    whole = FrameParser(0xA5, UP_FRAME_BYTES, check_up)
    assert whole.feed(stream) == good
    assert whole.counters == counters


def test_a_frame_needs_a_sync_byte_and_a_check() -> None:
    from biped.robots.planar6.protocol import FrameParser

    assert FrameParser(0xA5, 3, lambda raw: raw).length == 3
    with pytest.raises(ValidationError, match="length"):
        FrameParser(0xA5, 2, lambda raw: raw)


def test_spatial10_header_and_bus_constants_of_docs_protocol_md() -> None:
    from biped.robots.spatial10 import protocol as s10

    # HEADER: sample time [µs] u16, samples per knot u8, samples u32, COM knots u16, arc
    # knots u16, swings u8, pelvis height and the two first footprints i16 in 0.1 mm,
    # controller u8: 23 bytes.
    header = s10.WalkHeader(1e-3, 10, 5001, 501, 61, 4, 0.4915, (0.0, -0.1), (0.0123, 0.1), 0)
    payload = header.encode()
    fields = (1000, 10, 5001, 501, 61, 4, 4915, 0, -1000, 123, 1000, 0)
    assert payload == struct.pack("<HBIHHBhhhhhB", *fields)
    decoded = s10.WalkHeader.decode(payload)
    assert decoded.sample_period_s == pytest.approx(1e-3, abs=1e-15)
    assert decoded.pelvis_height_m == pytest.approx(0.4915, abs=1e-12)
    assert decoded.left_foot_m == pytest.approx((0.0123, 0.1), abs=1e-12)
    # Slaves 0x10 (θ1-θ4), 0x11 (θ5-θ7), 0x12 (θ8-θ10) on a 400 kbit/s bus at 9 bits a
    # byte: the 25-byte broadcast takes 0.5625 ms; the master's EEPROM is 4 KB.
    assert [(g.address, g.joints) for g in SLAVES] == [
        (0x10, (0, 1, 2, 3)),
        (0x11, (4, 5, 6)),
        (0x12, (7, 8, 9)),
    ]
    assert i2c_bus_time_s(25) == pytest.approx(0.5625e-3, rel=1e-15)
    assert s10.EEPROM_BYTES == 4096
    assert s10.ARC_SCALE == 65535  # ARC: s as u16 in 1/65535 of the step


def test_spatial10_parser_counters_of_a_known_stream() -> None:
    # Three stray bytes, two KEEPALIVE frames, one whose CRC-16 fails, one frame, a stray
    # byte in sync, one frame. No 0xC3 inside any frame, so every sync byte starts one.
    from biped.robots.spatial10 import protocol as s10

    good = [MessageFrame(s10.KEEPALIVE, seq, bytes((seq, 0x10))) for seq in range(1, 5)]
    raw = [frame.encode() for frame in good]
    bad = bytearray(MessageFrame(s10.KEEPALIVE, 9, b"\x09\x10").encode())
    bad[-1] ^= 0x01
    assert not any(0xC3 in frame[1:] for frame in [*raw, bytes(bad)])
    stream = b"\x01\x02\x03" + raw[0] + raw[1] + bytes(bad) + raw[2] + b"\x00" + raw[3]
    parser = MessageParser()
    assert parser.feed(stream) == good
    counters = parser.counters
    assert (counters.frames, counters.bad_crc, counters.sync_lost) == (4, 1, 1)
    assert counters.bytes_skipped == 3 + 9 + 1  # the strays and the bad frame
    assert MessageFrame(0x00, 0).kind == 0  # any type byte can be built (the parser skips it)


def test_a_header_waiting_for_its_payload_gives_way_to_a_complete_frame() -> None:
    # A HEADER-shaped run of 5 bytes (its CRC-8 checks) announces 23 payload bytes; a
    # KEEPALIVE follows whole. The parser gives the false header up at once (docs/protocol.md,
    # "The parser"), also when the frame behind it comes in pieces over several feeds.
    from biped.robots.spatial10 import protocol as s10

    head = bytes((0xC3, s10.HEADER, 0, 23))
    fake = head + bytes((crc8(head),))
    first = MessageFrame(s10.KEEPALIVE, 1, b"\x01\x10")
    keepalive = MessageFrame(s10.KEEPALIVE, 2, b"\x02\x10")
    parser = MessageParser()
    assert parser.feed(first.encode() + fake) == [first]  # waits: 23 bytes announced
    raw = keepalive.encode()
    assert parser.feed(raw[:4]) == []
    assert parser.feed(raw[4:]) == [keepalive]
    counters = parser.counters
    # In sync when the false header came: a frame that failed where one was expected.
    assert (counters.frames, counters.bad_crc, counters.bytes_skipped) == (2, 1, 5)
    alone = MessageParser()
    assert alone.feed(fake + raw) == [keepalive]
    assert (alone.counters.bad_crc, alone.counters.bytes_skipped) == (0, 5)


def test_spatial10_slave_status_fault_telemetry_and_upload_size() -> None:
    from biped.robots.spatial10 import protocol as s10

    # Status read of slave 0x11: address << 1 | 1 (read), status, 3 ADC codes u16, CRC-8.
    raw = s10.encode_slave_status(0x11, 0b101, (1, 512, 1023))
    body = struct.pack("<BB3H", 0x23, 0b101, 1, 512, 1023)
    assert raw == body + bytes((_reference_crc(body, 8, 0x2F, 0xFF),))
    assert s10.decode_slave_status(raw, 0x11, 3) == (0b101, (1, 512, 1023))
    assert s10.decode_slave_status(raw, 0x12, 3) is None  # another slave's answer
    assert s10.decode_slave_status(raw, 0x11, 4) is None  # the wrong length
    assert s10.decode_slave_status(raw[:-1] + bytes((raw[-1] ^ 1,)), 0x11, 3) is None
    assert s10.decode_slave_status(bytes((0x22,)) + raw[1:], 0x11, 3) is None  # a write
    # The reference broadcast saturates at the int16 range.
    refs = s10.decode_slave_refs(s10.encode_slave_refs(0, [4.0, -4.0] + [0.0] * 8))
    assert refs is not None and refs[1][:2] == pytest.approx((3.2767, -3.2768), abs=1e-12)
    # FAULT: where u8, then 63 bytes of ASCII, NUL-padded.
    payload = s10.encode_fault(3, "slave 0x11 silent")
    assert payload == bytes((3,)) + b"slave 0x11 silent".ljust(63, b"\0")
    assert s10.decode_fault(payload) == (3, "slave 0x11 silent")
    assert s10.decode_fault(payload[:-1]) is None
    # TELEMETRY: sample u32, status u8, slaves-ok u8, 10 angles i16 in 1e-4 rad (saturated).
    angles = (0.1234, -0.5, 4.0, -4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0001)
    telemetry = s10.Telemetry(70000, 0b11, 0b111, angles).encode()
    units = (1234, -5000, 32767, -32768, 0, 0, 0, 0, 0, 1)
    assert telemetry == struct.pack("<IBB10h", 70000, 0b11, 0b111, *units)
    back = s10.Telemetry.decode(telemetry)
    assert back.angles_rad == pytest.approx([u * 1e-4 for u in units], abs=1e-12)
    # Positions are int16 in 0.1 mm: ±3.2767 m fits, 3.2768 m does not.
    header = s10.WalkHeader(1e-3, 10, 5001, 501, 61, 4, 0.49, (3.2767, -3.2768), (0.0, 0.1))
    assert s10.WalkHeader.decode(header.encode()).right_foot_m == pytest.approx(
        (3.2767, -3.2768), abs=1e-12
    )
    for x in (3.2768, -3.2769):
        with pytest.raises(ValidationError, match="position"):
            s10.WalkHeader(1e-3, 10, 5001, 501, 61, 4, 0.49, (x, 0.0), (0.0, 0.1)).encode()
    assert header.controller == 0  # the LQ servo with observer unless told otherwise
    # EEPROM of an upload: 23 bytes of header, 4 a COM or arc knot, 17 a swing.
    assert s10.upload_bytes(header) == 23 + 4 * (501 + 61) + 17 * 4
