"""spatial10's frames are bound to one boot of the master and one run of the PC program.

At protocol version 1 the master took any well-formed upload, START and KEEPALIVE: the PC's
bytes of a 2-step walk, recorded and played back with their timing after a reset, a power
cycle, to a fresh emulator or into a new run, made it walk the whole walk every time (1820
of 1820 samples at 115200 bit/s, 1850 at 9600, 190 commands applied). Version 2 keys every
PC frame's CRC-16 to the master's boot and the run's session, and a keep-alive feeds the
watchdog only when it answers recent telemetry.
"""

from __future__ import annotations

import dataclasses
import struct
import time
from typing import Any

import numpy as np
import pytest

from biped.actuation.sensors import Potentiometer
from biped.hw.run import ProgramConfig
from biped.hw.transport import open_serial
from biped.hw.virtual import VirtualBench
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10 import firmware as s10_firmware
from biped.robots.spatial10.attacks import REPLAYS, Recorder, Watch, replay
from biped.robots.spatial10.emulator import SAMPLES_PER_BURST, Spatial10Emulator, standing_pose
from biped.robots.spatial10.firmware import ACK_OK, MasterEeprom, Spatial10Master
from biped.robots.spatial10.gait import Spatial10GaitParams, Spatial10Walk, plan_walk
from biped.robots.spatial10.params import shipped_parameters
from biped.robots.spatial10.program import ProtocolVersionError, run_spatial10, upload_frames
from biped.robots.spatial10.protocol import (
    ACK,
    HELLO,
    KEEPALIVE,
    SESSION,
    START,
    STOP,
    MessageFrame,
    MessageParser,
    Session,
    session_key,
)

ROBOT = Spatial10Params.load()
POT = Potentiometer.from_section(shipped_parameters().section("potentiometer"))


@pytest.fixture(scope="module")
def walk() -> Spatial10Walk:
    # The 2-step walk of docs/protocol.md's attack table (1.82 s, two 0.4 s swings).
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=0.6, double_support_s=0.2, hold_s=0.2, n_preview=300
    )
    return plan_walk(ROBOT, gait)


def _reference_crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE bit by bit (poly 0x1021, init 0xFFFF)."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def test_a_keyed_frames_crc_covers_the_key_before_its_bytes() -> None:
    key = session_key(0x01020304, 0xA0B0C0D0, 3, 0xDEADBEEF)
    assert key == bytes.fromhex("04030201 D0C0B0A0 03000000 EFBEADDE")
    raw = MessageFrame(KEEPALIVE, 9, b"\x34\x12").encode(key)
    plain = MessageFrame(KEEPALIVE, 9, b"\x34\x12").encode()
    assert raw[:-2] == plain[:-2]  # the key is not on the line
    assert raw[-2:] == struct.pack("<H", _reference_crc16(key + raw[:-2]))
    assert plain[-2:] == struct.pack("<H", _reference_crc16(plain[:-2]))
    # The master's parser: the session's key checks, another session's or none does not,
    # except for HELLO and STOP, which any master takes with the plain CRC.
    parser = MessageParser(keyed=True)
    assert parser.feed(raw) == []  # no session yet
    parser.key = key
    assert [f.payload for f in parser.feed(raw)] == [b"\x34\x12"]
    other = session_key(0x01020304, 0xA0B0C0D0, 4, 0xDEADBEEF)  # the next session
    assert parser.feed(MessageFrame(KEEPALIVE, 9, b"\x34\x12").encode(other)) == []
    assert parser.feed(plain) == []
    opened = [MessageFrame(HELLO, 1, bytes(4)), MessageFrame(STOP, 2)]
    assert parser.feed(b"".join(f.encode() for f in opened)) == opened
    assert parser.counters.bytes_skipped == 3 * 9  # the three keep-alives refused


def test_every_power_up_is_a_new_boot_and_every_hello_a_new_session() -> None:
    eeprom = MasterEeprom()
    boots, randoms = [], []
    for _ in range(5):  # a reset or a power cycle: a new master on the same EEPROM
        master = Spatial10Master(ROBOT, POT, eeprom=eeprom)
        boots.append(master.boot)
        randoms.append(master.boot_random)
    assert boots == [1, 2, 3, 4, 5] and eeprom.boots == 5
    assert len(set(randoms)) == 5
    master = Spatial10Master(ROBOT, POT, eeprom=eeprom)
    sessions = []
    for run in (11, 11, 12):  # the same run value twice still opens two sessions
        (answer,) = master.handle(MessageFrame(HELLO, 0, struct.pack("<I", run)).encode(), 0.0)
        (frame,) = MessageParser().feed(answer)
        assert frame.kind == SESSION
        sessions.append(Session.decode(frame.payload))
    assert [(s.version, s.boot, s.session, s.run) for s in sessions] == [
        (2, 6, 1, 11),
        (2, 6, 2, 11),
        (2, 6, 3, 12),
    ]
    assert len({s.key for s in sessions}) == 3


def test_before_a_session_the_master_takes_only_hello_and_stop(walk: Spatial10Walk) -> None:
    master = Spatial10Master(ROBOT, POT)
    frames = [*upload_frames(walk), MessageFrame(START, 40)]
    assert master.handle(b"".join(f.encode() for f in frames), 0.0) == []
    assert master.header is None and not master.walking
    (answer,) = master.handle(MessageFrame(STOP, 0).encode(), 0.0)
    (ack,) = MessageParser().feed(answer)
    assert ack.kind == ACK and ack.payload == bytes((STOP, 0, ACK_OK)) and master.braked


def _walking(walk: Spatial10Walk) -> tuple[Spatial10Master, bytes]:
    master = Spatial10Master(ROBOT, POT)
    master.handle(MessageFrame(HELLO, 0, bytes(4)).encode(), 0.0)
    key = master.parser.key
    for frame in [*upload_frames(walk), MessageFrame(START, 60)]:
        master.handle(frame.encode(key), 0.0)
    assert master.walking
    return master, key


def _burst(master: Spatial10Master, now_s: float) -> None:
    codes = POT.code(standing_pose(ROBOT))
    refs = master.run_samples(codes, SAMPLES_PER_BURST, now_s)
    for i in range(SAMPLES_PER_BURST):
        master.slave_voltages(refs[i] if i < refs.shape[0] else np.zeros(0), codes)


@pytest.mark.parametrize("stale", [False, True], ids=["fresh", "always sample 0"])
def test_keepalives_that_answer_old_telemetry_do_not_feed_the_watchdog(
    walk: Spatial10Walk, stale: bool
) -> None:
    # Keep-alives every 10 ms, each carrying sample 0 (a recording's first), or the newest
    # sample: the stale ones stop counting when the master is 0.2 s (its window, twice the
    # 0.1 s watchdog) past sample 0, and the watchdog brakes 0.1 s after the last that did.
    master, key = _walking(walk)
    braked_at = None
    for k in range(100):
        seen = 0 if stale else max(master.sample - 1, 0)
        frame = MessageFrame(KEEPALIVE, k, struct.pack("<H", seen))
        master.handle(frame.encode(key), 0.01 * k)
        _burst(master, 0.01 * k)
        if master.braked and braked_at is None:
            braked_at = k
    if not stale:
        assert braked_at is None and master.stale_keepalives == 0
        assert master.sample == 1000  # 100 bursts walked
        return
    # The keep-alive of burst 20 (sample 200 next) is the last within the window: the
    # watchdog trips on the burst more than 0.1 s after it, burst 31.
    assert braked_at == 31 and master.watchdog_trips == 1
    assert master.stale_keepalives == 11  # bursts 21-31 (none counted once braked)


@pytest.mark.parametrize("baud", [115200, 9600])
@pytest.mark.parametrize("kind", REPLAYS)
def test_a_recorded_walk_replayed_later_walks_nothing(
    walk: Spatial10Walk, kind: str, baud: int
) -> None:
    result = replay(kind, walk, baud)
    samples = walk.joints.t.shape[0]
    # The recorded run walked the whole walk (its last sample held until the STOP frames).
    assert result.recorded_samples >= samples
    assert result.recorded_bytes > 2500
    # Protocol version 1: 190 commands (189 at 9600) applied and the whole walk walked.
    assert (result.commands, result.samples, result.done) == (0, 0, False)


@pytest.mark.parametrize(("baud", "bound"), [(115200, 20), (9600, 80)])
def test_keepalives_of_an_ordinary_run_answer_recent_telemetry(
    walk: Spatial10Walk, baud: int, bound: int
) -> None:
    # What the window must admit: how many samples behind the master each keep-alive's
    # sample is when it arrives (telemetry every burst at 115200 bit/s, every fourth at
    # 9600, plus both wire times and the PC's tick). The window is 200 samples.
    emulator = Spatial10Emulator(baud=baud, open_ptys=False)
    bench = VirtualBench(emulator)
    master = emulator.master
    behind: list[int] = []
    handle_frame = master.handle_frame

    def measured(frame: MessageFrame, now_s: float) -> Any:
        if frame.kind == KEEPALIVE and master.walking and not master.done:
            behind.append((master.sample - struct.unpack("<H", frame.payload)[0]) & 0xFFFF)
        return handle_frame(frame, now_s)

    master.handle_frame = measured  # type: ignore[method-assign]
    result = run_spatial10(bench.ports[0], walk, baud, clock=bench.clock)
    assert result.stop_reason == "completed", result.message
    assert master.stale_keepalives == 0 and len(behind) > 100
    assert max(behind) <= bound < master.keepalive_window_s / master.sample_s
    assert "session:boot1:1" in result.events


def test_a_master_of_another_protocol_version_is_refused(
    walk: Spatial10Walk, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(s10_firmware, "PROTOCOL_VERSION", 3)
    bench = VirtualBench(Spatial10Emulator(baud=115200, open_ptys=False))
    with pytest.raises(ProtocolVersionError, match="protocol version 3, this program 2"):
        run_spatial10(bench.ports[0], walk, 115200, clock=bench.clock)
    assert bench.emulator.master.header is None  # nothing was uploaded


@pytest.mark.slow
@pytest.mark.realtime
def test_a_walk_replayed_over_a_pty_after_a_reset_walks_nothing(walk: Spatial10Walk) -> None:
    # The PC walks over a pty while an attacker on the port records its bytes; the master
    # is reset 8 s in (after the walk), and the attacker plays the bytes back with their
    # timing. At version 1 this walked the whole walk.
    baud, reset_s = 115200, 8.0
    emulator = Spatial10Emulator(baud=baud, watchdog_s=1.0)
    emulator.at(reset_s, emulator.reset_master)
    first = emulator.master
    recorded = Watch()
    recorded.attach(first)
    emulator.start(duration_s=30.0)
    port = open_serial(emulator.ports[0], baud)
    try:
        recorder = Recorder(port, time.monotonic)
        config = dataclasses.replace(ProgramConfig(), link_timeout_s=1.0)  # a loaded machine
        result = run_spatial10(recorder, walk, baud, config)
        assert result.stop_reason == "completed", result.message
        assert recorded.samples >= walk.joints.t.shape[0]
        deadline = time.monotonic() + 15.0
        while emulator.master is first and time.monotonic() < deadline:
            time.sleep(0.05)
        assert emulator.master is not first and emulator.master.boot == first.boot + 1
        watch = Watch()
        watch.attach(emulator.master)
        start, t0 = time.monotonic(), recorder.writes[0][0]
        for t_s, data in recorder.writes:
            time.sleep(max(0.0, start + t_s - t0 - time.monotonic()))
            port.write(data)
        time.sleep(1.0)
    finally:
        port.close()
        emulator.stop()
        emulator.close()
    assert emulator.error is None
    assert (watch.commands, watch.samples, emulator.master.walking) == (0, 0, False)
    # The recorded HELLO opened a session of the new boot; every other frame, keyed to the
    # recorded session (its STOP frames too), failed its CRC and was skipped (the last few
    # bytes wait in the parser: fewer than a frame).
    parser = emulator.master.parser
    total = sum(len(data) for _, data in recorder.writes)
    assert parser.counters.frames == 1
    assert parser.counters.bytes_skipped + len(parser._buffer) == total - 11
