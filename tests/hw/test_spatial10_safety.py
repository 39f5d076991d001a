"""spatial10's safety: the master refuses bad uploads, survives its own faults, brakes on
its watchdog; the parser lets no false header hold frames back; the PC program reports
``completed`` only for a walk the master reported done."""

from __future__ import annotations

import dataclasses
import errno
import math
import os
import struct
import time
import types
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from biped.actuation.sensors import Potentiometer
from biped.hw import datalog
from biped.hw.transport import Transport, open_serial
from biped.robots import spatial10
from biped.robots.planar6.program import ProgramConfig, RunResult
from biped.robots.planar6.protocol import crc8
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.emulator import SAMPLES_PER_BURST, Spatial10Emulator, standing_pose
from biped.robots.spatial10.firmware import (
    ACK_BAD,
    ACK_NOT_READY,
    ACK_OK,
    FAULT_PLANT,
    Spatial10Master,
)
from biped.robots.spatial10.gait import Spatial10GaitParams, Spatial10Walk, plan_walk
from biped.robots.spatial10.params import shipped_parameters as spatial10_parameters
from biped.robots.spatial10.program import run_spatial10, upload_frames
from biped.robots.spatial10.protocol import (
    ACK,
    ARC,
    COM,
    FAULT,
    HEADER,
    HELLO,
    KEEPALIVE,
    SESSION,
    START,
    STATUS_BRAKED,
    STATUS_DONE,
    STATUS_FAULT,
    STATUS_WALKING,
    STOP,
    SWING,
    SYNC,
    TELEMETRY,
    MessageFrame,
    MessageParser,
    Session,
    Telemetry,
    WalkHeader,
    crc16,
    decode_fault,
    payload_length_ok,
)

ROBOT = Spatial10Params.load()
POT = Potentiometer.from_section(spatial10_parameters().section("potentiometer"))
STANDING = POT.code(standing_pose(ROBOT))  # ADC codes of the pose every walk starts from
FAILURES = {
    "board_fault",
    "board_braked",
    "board_stalled",
    "incomplete",
    "stalled",
    "log_error",
    "tracking_error",
    "link_timeout",
    "port_lost",
}


@pytest.fixture(scope="module")
def walk() -> Spatial10Walk:
    # A short walk (1.8 s, two 0.4 s swings) so that the real-time runs stay short.
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=0.6, double_support_s=0.2, hold_s=0.2, n_preview=300
    )
    return plan_walk(ROBOT, gait)


# -- the master, driven directly on virtual time --------------------------------------------


def _codes(answers: list[bytes]) -> list[int]:
    """The codes of the ACK frames among a master's answers."""
    parser = MessageParser()
    frames = [f for a in answers for f in parser.feed(a)]
    assert all(f.kind == ACK for f in frames)
    return [f.payload[2] for f in frames]


def _ack(master: Spatial10Master, frame: MessageFrame, now_s: float = 0.0) -> int:
    """Hand one frame to the master (as checked frame: any payload); its ACK code."""
    answer = master.handle_frame(frame, now_s)
    assert answer is not None
    (code,) = _codes([answer])
    return code


def _state(master: Spatial10Master) -> tuple[Any, ...]:
    """Everything an upload frame could change."""
    arrays = (master._com, master._arc, master._com_have, master._arc_have)
    return (
        master.header,
        dict(master.swings),
        tuple(a.tobytes() for a in arrays),
        master.uploaded,
        master.walking,
        master.done,
        master.braked,
        master.sample,
    )


def _open(master: Spatial10Master, run: int = 7) -> bytes:
    """HELLO to the master; the session's key (every later PC frame's CRC carries it)."""
    (answer,) = master.handle(MessageFrame(HELLO, 0xFF, struct.pack("<I", run)).encode(), 0.0)
    (frame,) = MessageParser().feed(answer)
    assert frame.kind == SESSION
    session = Session.decode(frame.payload)
    assert (session.boot, session.run) == (master.eeprom.boots, run)
    return session.key


def _uploaded(walk: Spatial10Walk) -> Spatial10Master:
    master = Spatial10Master(ROBOT, POT)
    key = _open(master)
    for frame in upload_frames(walk):
        assert _codes(master.handle(frame.encode(key), 0.0)) == [ACK_OK], master.refusal
    assert master.uploaded
    return master


def _with(frame: MessageFrame, payload: bytes) -> MessageFrame:
    return MessageFrame(frame.kind, frame.seq, payload)


def _header(walk: Spatial10Walk, **changes: Any) -> MessageFrame:
    frame = upload_frames(walk)[0]
    header = dataclasses.replace(WalkHeader.decode(frame.payload), **changes)
    return _with(frame, header.encode())


BAD_HEADERS = {
    "0 knots": {"knots": 0},
    "knots that do not fit the samples": {"knots": 7},
    "0 samples": {"samples": 0},
    "1 sample": {"samples": 1},
    "0 samples per knot": {"knot_samples": 0},
    "1 arc knot": {"arc_knots": 1},
    "sample time 0": {"sample_period_s": 0.0},
    "another sample time": {"sample_period_s": 2e-3},
    "unknown controller": {"controller": 9},
    "pelvis below the ground": {"pelvis_height_m": -0.1},
    "more than the 4 KB EEPROM holds": {"samples": 20001, "knots": 2001},
}


@pytest.mark.parametrize("changes", BAD_HEADERS.values(), ids=BAD_HEADERS.keys())
def test_a_bad_header_is_refused_and_changes_nothing(
    walk: Spatial10Walk, changes: dict[str, Any]
) -> None:
    # On a fresh master: refused, nothing uploaded, START not taken, nothing raised later.
    fresh = Spatial10Master(ROBOT, POT)
    assert _ack(fresh, _header(walk, **changes)) == ACK_BAD
    assert fresh.header is None and fresh.refusal.startswith("HEADER")
    assert _ack(fresh, MessageFrame(START, 1)) == ACK_NOT_READY
    assert not fresh.walking
    assert fresh.run_samples(np.full(10, 512), SAMPLES_PER_BURST, 0.01).shape == (0, 10)
    assert not np.any(fresh.slave_voltages(np.zeros(0), np.full(10, 512)))
    assert not fresh.error
    # On a master that holds a walk: refused, the walk kept whole (START still works).
    master = _uploaded(walk)
    before = _state(master)
    assert _ack(master, _header(walk, **changes)) == ACK_BAD
    assert _state(master) == before
    assert _ack(master, MessageFrame(START, 2)) == ACK_OK and master.walking


def _swing(walk: Spatial10Walk, index: int = 0, **fields: int) -> MessageFrame:
    frame = next(f for f in upload_frames(walk) if f.kind == SWING and f.payload[0] == index)
    i, foot, start, end, *xy = struct.unpack("<BBII4h", frame.payload)
    values = {"i": i, "foot": foot, "start": start, "end": end} | fields
    payload = struct.pack(
        "<BBII4h", values["i"], values["foot"], values["start"], values["end"], *xy
    )
    return _with(frame, payload)


def test_bad_swings_are_refused_and_change_nothing(walk: Spatial10Walk) -> None:
    master = _uploaded(walk)
    n = walk.joints.t.shape[0]
    first = master.swings[0]
    span = first.end - first.start
    bad = {
        "foot 7": _swing(walk, foot=7),
        "index past the swings": _swing(walk, i=len(master.swings)),
        "start after end": _swing(walk, start=first.end, end=first.start),
        "past the walk": _swing(walk, start=n - span // 2, end=n - span // 2 + span),
        "shorter than the arc": _swing(walk, end=first.end - 10),
        "overlapping swing 1": _swing(
            walk, start=master.swings[1].start - 10, end=master.swings[1].end - 10
        ),
        "truncated": _with(_swing(walk), _swing(walk).payload[:-1]),
    }
    for name, frame in bad.items():
        before = _state(master)
        assert _ack(master, frame) == ACK_BAD, name
        assert _state(master) == before, name
    # The swing itself, resent (its ACK lost), is taken again.
    assert _ack(master, _swing(walk)) == ACK_OK and master.uploaded


def test_bad_knot_frames_are_refused_and_change_nothing(walk: Spatial10Walk) -> None:
    master = _uploaded(walk)
    com = next(f for f in upload_frames(walk) if f.kind == COM)
    arc = next(f for f in upload_frames(walk) if f.kind == ARC)
    knots = master.header.knots if master.header else 0
    bad = {
        "0 knots": _with(com, struct.pack("<HB", 0, 0)),
        "49 knots": _with(com, struct.pack("<HB", 0, 49) + bytes(4 * 49)),
        "past the last knot": _with(com, struct.pack("<HB", knots - 1, 2) + bytes(8)),
        "count and length disagree": _with(com, struct.pack("<HB", 0, 3) + bytes(8)),
        "truncated COM": _with(com, com.payload[:-1]),
        "truncated ARC": _with(arc, arc.payload[:-3]),
        "2 bytes": _with(arc, b"\x00\x00"),
        "truncated HEADER": _with(upload_frames(walk)[0], upload_frames(walk)[0].payload[:-1]),
        "START with a payload": MessageFrame(START, 9, b"\x01"),
    }
    for name, frame in bad.items():
        before = _state(master)
        assert _ack(master, frame) == ACK_BAD, name
        assert _state(master) == before, name
        assert not master.walking
    assert master.refused == len(bad)
    # On the wire, a frame of a length its type cannot have is not even a frame: no answer,
    # counted by the parser, nothing changed.
    before = _state(master)
    assert master.handle(_with(com, com.payload[:-1]).encode(master.parser.key), 0.0) == []
    assert master.parser.counters.bytes_skipped > 0
    assert _state(master) == before


def test_start_only_after_the_whole_upload(walk: Spatial10Walk) -> None:
    master = Spatial10Master(ROBOT, POT)
    assert _ack(master, MessageFrame(START, 0)) == ACK_NOT_READY  # before any upload
    frames = upload_frames(walk)
    coms = [f for f in frames if f.kind == COM]
    for frame in frames:
        if frame is not coms[1]:  # one COM frame missing: every other knot is here
            assert _ack(master, frame) == ACK_OK
    assert not master.uploaded
    assert _ack(master, MessageFrame(START, 1)) == ACK_NOT_READY and not master.walking
    assert _ack(master, coms[1]) == ACK_OK and master.uploaded
    assert _ack(master, MessageFrame(START, 2)) == ACK_OK and master.walking
    # Walking: no upload frame changes the walk, and a repeated START does not restart it.
    _burst(master, 0.0)
    before = _state(master)
    for frame in frames[:3]:
        assert _ack(master, frame) == ACK_NOT_READY
    assert _ack(master, MessageFrame(START, 3)) == ACK_OK
    assert _state(master) == before and master.sample == SAMPLES_PER_BURST


def _walking(walk: Spatial10Walk) -> Spatial10Master:
    master = _uploaded(walk)
    start = MessageFrame(START, 99).encode(master.parser.key)
    assert _codes(master.handle(start, 0.0)) == [ACK_OK]
    return master


def _burst(master: Spatial10Master, now_s: float) -> list[np.ndarray]:
    """Ten samples as the emulator runs them, over a plant that stays at the pose."""
    codes = STANDING
    refs = master.run_samples(codes, SAMPLES_PER_BURST, now_s)
    volts = []
    for i in range(SAMPLES_PER_BURST):
        row = refs[i] if i < refs.shape[0] else np.zeros(0)
        volts.append(master.slave_voltages(row, codes))
    return volts


def _status(master: Spatial10Master) -> int:
    (frame,) = MessageParser().feed(master.telemetry())
    assert frame.kind == TELEMETRY
    return Telemetry.decode(frame.payload).status


def test_the_watchdog_brakes_a_walk_the_pc_stopped_feeding(walk: Spatial10Walk) -> None:
    master = _walking(walk)
    now = 0.0
    for k in range(30):  # 0.3 s fed by keep-alives every 10 ms
        now = 0.01 * k
        seen = struct.pack("<H", max(master.sample - 1, 0))  # the newest telemetry's sample
        master.handle(MessageFrame(KEEPALIVE, k, seen).encode(master.parser.key), now)
        volts = _burst(master, now)
    assert master.walking and np.any(volts[-1])  # the servos work against the reference
    assert _status(master) & STATUS_WALKING and not _status(master) & STATUS_BRAKED
    for k in range(1, 12):  # then 110 ms without a frame
        volts = _burst(master, now + 0.01 * k)
    assert master.watchdog_trips == 1 and master.braked and not master.walking
    status = _status(master)
    assert status & STATUS_BRAKED and not status & (STATUS_WALKING | STATUS_FAULT)
    # 0 V on every joint from the sample after the brake on, for as long as it stays braked.
    for later in range(3):
        assert all(not np.any(v) for v in _burst(master, now + 0.2 + 0.01 * later))


def _fault_frames(master: Spatial10Master) -> list[tuple[int, str]]:
    report = master.fault_report()
    if report is None:
        return []
    (frame,) = MessageParser().feed(report)
    assert frame.kind == FAULT
    decoded = decode_fault(frame.payload)
    assert decoded is not None
    return [decoded]


def _assert_faulted(master: Spatial10Master, where: str) -> None:
    assert master.error.startswith(where), master.error
    assert master.braked and not master.walking
    status = _status(master)
    assert status & STATUS_FAULT and status & STATUS_BRAKED
    assert all(not np.any(v) for v in _burst(master, 10.0))  # 0 V
    # Reported once in a FAULT frame; START refused until a new upload.
    ((code, text),) = _fault_frames(master)
    assert text == master.error[: len(text)] and code == master.fault_code
    assert _fault_frames(master) == []
    assert _ack(master, MessageFrame(START, 7), 10.0) == ACK_NOT_READY


def test_an_error_in_the_ik_brakes_and_is_reported(
    walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    master = _walking(walk)
    _burst(master, 0.0)

    def broken(*args: object, **kwargs: object) -> np.ndarray:
        raise ZeroDivisionError("a bug in the IK")

    monkeypatch.setattr(spatial10, "inverse_kinematics", broken)
    assert _burst(master, 0.01)  # no exception escapes
    _assert_faulted(master, "sample burst: ZeroDivisionError: a bug in the IK")
    # A new upload clears the fault and the walk can start again.
    monkeypatch.undo()
    for frame in upload_frames(walk):
        assert _ack(master, frame, 10.0) == ACK_OK
    assert not master.error and not _status(master) & STATUS_FAULT
    assert _ack(master, MessageFrame(START, 8), 10.0) == ACK_OK and master.walking


def test_an_ik_without_a_solution_brakes(
    walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    master = _walking(walk)
    monkeypatch.setattr(
        spatial10, "inverse_kinematics", lambda robot, t, *a: np.full((len(t), 10), np.nan)
    )
    _burst(master, 0.0)
    _assert_faulted(master, "sample burst: BipedError: the IK has no solution at sample 0")


def test_an_error_on_the_slave_bus_brakes_every_slave(
    walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    master = _walking(walk)
    _burst(master, 0.0)

    def broken(codes: np.ndarray) -> np.ndarray:
        raise IndexError("slave 0x11 out of range")

    monkeypatch.setattr(master.slaves[1], "control", broken)
    volts = _burst(master, 0.01)
    assert all(not np.any(v) for v in volts)
    monkeypatch.undo()
    _assert_faulted(master, "slave bus: IndexError: slave 0x11 out of range")


def test_an_error_in_the_telemetry_still_reports_the_fault(
    walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    master = _walking(walk)
    _burst(master, 0.0)
    broken = types.SimpleNamespace(angle=lambda codes: 1 / 0)
    monkeypatch.setattr(master, "potentiometer", broken)
    status = _status(master)  # a telemetry frame still goes out: angles 0, the fault bit set
    assert status & STATUS_FAULT and status & STATUS_BRAKED
    assert master.error.startswith("telemetry: ZeroDivisionError")
    assert all(not np.any(v) for v in _burst(master, 0.01))


def test_an_error_in_frame_handling_brakes_and_answers_bad(
    walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    master = _walking(walk)
    _burst(master, 0.0)

    def broken(payload: bytes) -> WalkHeader:
        raise MemoryError("EEPROM")

    monkeypatch.setattr(WalkHeader, "decode", broken)
    master.handle(MessageFrame(STOP, 1).encode(), 0.01)  # idle, so that HEADER is looked at
    header = upload_frames(walk)[0].encode(master.parser.key)
    assert _codes(master.handle(header, 0.01)) == [ACK_BAD]
    monkeypatch.undo()
    _assert_faulted(master, "frame handling: MemoryError: EEPROM")
    # A parser that raises: no answer, a fault, a fresh parser afterwards.
    fresh = _walking(walk)
    monkeypatch.setattr(fresh.parser, "feed", lambda data: 1 / 0)
    assert fresh.handle(b"\x00", 0.0) == []
    _assert_faulted(fresh, "frame handling: ZeroDivisionError")


def test_the_emulator_survives_a_failing_plant(
    walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    emulator = Spatial10Emulator(baud=115200)
    try:
        emulator._start(0.0)
        emulator._receive(0, MessageFrame(HELLO, 0, b"\x01\x02\x03\x04").encode(), 0.0)
        emulator._sample(0.5)
        key = emulator.master.parser.key
        for frame in [*upload_frames(walk), MessageFrame(START, 50)]:
            emulator._receive(0, frame.encode(key), 0.5)
        emulator._sample(1.0)
        assert emulator.master.walking
        stepped: list[np.ndarray] = []
        real_step = emulator.plant.step

        def failing(volts: np.ndarray) -> Any:
            stepped.append(np.array(volts))
            if len(stepped) == 1:
                raise FloatingPointError("the plant diverged")
            return real_step(volts)

        monkeypatch.setattr(emulator.plant, "step", failing)
        out = []
        for k in range(6):  # no exception escapes; the master goes on answering
            out += emulator._sample(1.01 + 0.01 * k)
        parser = MessageParser()
        frames = [f for _, data, _ in out for f in parser.feed(data)]
        kinds = [f.kind for f in frames]
        assert kinds.count(FAULT) == 1 and TELEMETRY in kinds[kinds.index(FAULT) :]
        assert emulator.master.fault_code == FAULT_PLANT
        assert emulator.master.error == "plant: FloatingPointError: the plant diverged"
        telemetry = Telemetry.decode(frames[len(kinds) - 1 - kinds[::-1].index(TELEMETRY)].payload)
        assert telemetry.status & STATUS_FAULT and telemetry.status & STATUS_BRAKED
        # Braked: one step at 0 V right after the failure and the rest of that burst at 0 V;
        # then the master is braked, idle, and the stand holds the legs (no more steps).
        assert len(stepped) == SAMPLES_PER_BURST + 1
        assert all(not np.any(v) for v in stepped[1:])
        assert not emulator.plant_error  # the plant runs on, braked
    finally:
        emulator.close()


# -- the parser ----------------------------------------------------------------------------


def _keepalives(count: int, seq: int = 48) -> list[bytes]:
    # Sequence number 48: a fake COM/ARC header then finds a count byte that agrees (48).
    return [MessageFrame(KEEPALIVE, seq, struct.pack("<H", i)).encode() for i in range(count)]


def _fake(kind: int, length: int) -> bytes:
    head = bytes((SYNC, kind, 0x30, length))
    return head + bytes((crc8(head),))


LEGAL = {
    "HEADER": (HEADER, 23),
    "SWING": (SWING, 18),
    "COM, 48 knots": (COM, 195),
    "ARC, 48 knots": (ARC, 195),
    "TELEMETRY": (TELEMETRY, 26),
    "ACK": (ACK, 3),
    "FAULT": (FAULT, 64),
}


@pytest.mark.parametrize(("kind", "length"), LEGAL.values(), ids=LEGAL.keys())
def test_a_fake_header_holds_no_frame_back(kind: int, length: int) -> None:
    # A valid frame, a 5-byte header that checks (CRC-8, type and length legal), frames.
    frames = _keepalives(12)
    stream = frames[0] + _fake(kind, length) + b"".join(frames[1:])
    parser = MessageParser()
    arrivals = []
    for fed in range(1, len(stream) + 1):
        arrivals += [fed] * len(parser.feed(stream[fed - 1 : fed]))
    ends = np.cumsum([len(frames[0]), 5 + len(frames[1])] + [len(f) for f in frames[2:]])
    # Each frame comes out with its own last byte: held back by 0 bytes (at HEAD, 188 bytes).
    assert arrivals == list(ends)
    assert parser.counters.frames == 12
    assert parser.counters.bytes_skipped == 5
    assert parser.counters.bad_crc == 1  # it stood where a frame was expected


def test_headers_of_illegal_types_or_lengths_are_no_candidates() -> None:
    frames = _keepalives(3)
    for fake in (_fake(0x7E, 200), _fake(HEADER, 200), _fake(COM, 196), _fake(KEEPALIVE, 9)):
        out = MessageParser().feed(fake + b"".join(frames))
        assert [f.encode() for f in out] == frames
    # A COM header whose count byte disagrees with its length is dropped once it arrives.
    parser = MessageParser()
    assert parser.feed(_fake(COM, 195) + b"\x00\x00\x07") == []
    assert parser.feed(frames[0]) != []
    assert payload_length_ok(COM, 3 + 4 * 48) and not payload_length_ok(COM, 3 + 4 * 49)
    assert not payload_length_ok(COM, 4) and payload_length_ok(START, 0)
    assert not payload_length_ok(0x08, 0)


def test_long_frames_fed_a_byte_at_a_time_are_not_given_up(walk: Spatial10Walk) -> None:
    upload = [f.encode() for f in upload_frames(walk)]
    stream = b"".join(upload) + b"".join(_keepalives(5))
    parser = MessageParser()
    out = [f for i in range(len(stream)) for f in parser.feed(stream[i : i + 1])]
    assert [f.encode() for f in out[: len(upload)]] == upload and len(out) == len(upload) + 5
    assert parser.counters.bytes_skipped == 0 and parser.counters.bad_crc == 0


def _legal_payload(kind: int, data: bytes) -> bytes:
    if kind in (COM, ARC):
        count = len(data) // 4 % 49
        return struct.pack("<HB", 0, count) + data[: 4 * count].ljust(4 * count, b"\x00")
    n = {HEADER: 23, SWING: 18, START: 0, STOP: 0, KEEPALIVE: 2, ACK: 3, TELEMETRY: 26}[kind]
    return data[:n].ljust(n, b"\x00")


@settings(max_examples=200, deadline=None)
@given(
    st.binary(max_size=600),
    st.lists(
        st.tuples(
            st.sampled_from([HEADER, SWING, COM, ARC, START, STOP, KEEPALIVE, ACK, TELEMETRY]),
            st.binary(max_size=200),
        ),
        min_size=2,
        max_size=5,
    ),
    st.integers(1, 64),
)
def test_after_garbage_every_frame_but_the_first_comes_out_at_once(
    garbage: bytes, specs: list[tuple[int, bytes]], chunk: int
) -> None:
    frames = [MessageFrame(k, i, _legal_payload(k, d)) for i, (k, d) in enumerate(specs)]
    stream = garbage + b"".join(f.encode() for f in frames)
    parser = MessageParser()
    out: list[MessageFrame] = []
    for i in range(0, len(stream), chunk):
        out += parser.feed(stream[i : i + chunk])
    for frame in out:
        raw = frame.encode()
        assert crc16(raw[:-2]) == int.from_bytes(raw[-2:], "little")
    # No idle line is needed: nothing waits on a false length once real frames follow.
    assert out[-(len(frames) - 1) :] == frames[1:]
    assert parser.counters.frames == len(out)


# -- the PC program over ptys --------------------------------------------------------------

BAUD = 115200
# Generous for a loaded 2-core machine: half a second without progress before a stop.
CONFIG = ProgramConfig(link_timeout_s=0.5, flush_interval_s=0.1)


class _Tap:
    """A transport that runs ``action(write)`` once, before the n-th KEEPALIVE goes out.

    Args:
        inner: The real port.
        after: KEEPALIVE frames to let through first.
        action: Called with the inner port's ``write``.
    """

    def __init__(self, inner: Transport, after: int, action: Callable[[Any], None]) -> None:
        self.inner = inner
        self.after = after
        self.action = action
        self.keepalives = 0

    @property
    def name(self) -> str:
        return self.inner.name

    def fileno(self) -> int:
        return self.inner.fileno()

    def read(self) -> bytes:
        return self.inner.read()

    def write(self, data: bytes) -> None:
        if data[1] == KEEPALIVE:
            self.keepalives += 1
            if self.keepalives == self.after:
                self.action(self.inner.write)
        self.inner.write(data)

    def discard_output(self) -> None:
        self.inner.discard_output()

    def close(self) -> None:
        self.inner.close()


@pytest.fixture
def emulator() -> Iterator[Spatial10Emulator]:
    # A watchdog of 1 s: a loaded machine may stall this process beyond the default 100 ms.
    emulator = Spatial10Emulator(baud=BAUD, watchdog_s=1.0)
    yield emulator
    emulator.close()


def _run(
    emulator: Spatial10Emulator,
    walk: Spatial10Walk,
    wrap: Callable[[Transport], Transport] = lambda t: t,
    config: ProgramConfig = CONFIG,
    log_path: Path | None = None,
) -> RunResult:
    emulator.start(duration_s=20.0)  # bounded even if the test fails
    port = open_serial(emulator.ports[0], BAUD)
    try:
        result = run_spatial10(wrap(port), walk, BAUD, config, log_path)
        # The STOP frames' wire time and the next burst (a loaded machine may take seconds).
        deadline = time.monotonic() + 5.0
        while not emulator.master.braked and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        port.close()
    assert emulator.error is None  # the emulator's thread never died
    assert emulator.master.braked and not emulator.master.walking  # a STOP reached it
    return result


@pytest.mark.slow
def test_garbage_toward_the_master_is_reported_as_a_brake(
    emulator: Spatial10Emulator, walk: Spatial10Walk
) -> None:
    # 4 kB of garbage 0.5 s into the walk: 356 ms of line time at 115200 bit/s, longer than
    # the master's watchdog (set to 0.1 s here), so it brakes mid-walk (at HEAD the PC went
    # on to its tick limit and reported "completed").
    emulator.master.watchdog_s = 0.1
    garbage = bytes(np.random.default_rng(5).integers(0, 256, 4096, dtype=np.uint8))
    result = _run(emulator, walk, lambda p: _Tap(p, 50, lambda write: write(garbage)))
    assert result.stop_reason != "completed"
    # A loaded machine could stall the PC first ("stalled"); the brake is what is expected.
    assert result.stop_reason in ("board_braked", "stalled"), result.message
    if result.stop_reason == "board_braked":
        assert "master controller" in result.message and "watchdog" in result.message
        assert emulator.master.watchdog_trips >= 1
    assert not emulator.master.done
    assert "stop:" + result.stop_reason in result.events


@pytest.mark.slow
def test_a_master_that_stops_walking_is_not_a_completed_walk(
    emulator: Spatial10Emulator, walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    master = emulator.master
    real = master.slave_voltages

    def frozen(refs_rad: np.ndarray, codes: np.ndarray) -> np.ndarray:
        volts = real(refs_rad, codes)
        master.sample = min(master.sample, 500)  # it talks, but its walk stands still
        return volts

    monkeypatch.setattr(master, "slave_voltages", frozen)
    result = _run(emulator, walk)
    assert result.stop_reason != "completed"
    assert result.stop_reason in ("board_stalled", "stalled"), result.message
    if result.stop_reason == "board_stalled":
        assert "sample 499" in result.message  # the last sample run


@pytest.mark.slow
def test_a_walk_never_reported_done_is_incomplete(
    emulator: Spatial10Emulator, walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    master = emulator.master
    real = master.status
    monkeypatch.setattr(master, "status", lambda: real() & ~STATUS_DONE)
    # A link timeout longer than the 1 s the PC waits past the walk's end: the tick limit
    # comes first although the sample counter stands still at the last sample.
    config = dataclasses.replace(CONFIG, link_timeout_s=1.5)
    result = _run(emulator, walk, config=config)
    assert result.stop_reason in ("incomplete", "stalled"), result.message
    if result.stop_reason == "incomplete":
        # (A machine too loaded to run the emulator in real time ends here too, not done.)
        assert "did not report the walk done" in result.message
        assert result.ticks >= walk.joints.t[-1] / CONFIG.period_s


@pytest.mark.slow
def test_a_pc_paused_past_the_link_timeout_stops_as_stalled(
    emulator: Spatial10Emulator, walk: Spatial10Walk
) -> None:
    result = _run(emulator, walk, lambda p: _Tap(p, 40, lambda write: time.sleep(0.8)))
    assert result.stop_reason == "stalled", result.message
    (event,) = [e for e in result.events if e.startswith("stalled:")]
    assert int(event.removeprefix("stalled:").removesuffix("ms")) >= 500
    assert not emulator.master.done


@pytest.mark.slow
def test_a_log_that_cannot_be_written_stops_the_walk(
    emulator: Spatial10Emulator,
    walk: Spatial10Walk,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    calls = 0

    def write(fd: int, data: Any) -> int:
        nonlocal calls
        calls += 1
        if calls > 4:  # the header and a few flushes of rows, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return os.write(fd, data)

    # The log's own view of os: every other user of os.write (the ptys) is left alone.
    monkeypatch.setattr(datalog, "os", types.SimpleNamespace(**{**vars(os), "write": write}))
    log = tmp_path / "run.csv"
    result = _run(emulator, walk, config=CONFIG, log_path=log)
    assert result.stop_reason == "log_error", result.message
    assert "No space left on device" in result.message and str(log) in result.message
    assert not emulator.master.done
    lines = log.read_text().splitlines()
    assert lines[-1].count(",") == lines[1].count(",")  # whole rows only


def test_fault_and_status_bits_are_distinct() -> None:
    bits = [STATUS_WALKING, STATUS_DONE, STATUS_BRAKED, STATUS_FAULT]
    assert len(set(bits)) == 4 and all(math.log2(b).is_integer() for b in bits)
    assert STATUS_FAULT == 1 << 5
