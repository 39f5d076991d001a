"""The C firmware of the planar6 leg board against the emulated (Python) board.

The portable core (firmware_c/leg_core.c) is compiled for this machine and driven through
:class:`biped.robots.planar6.c_firmware.CLegFirmware`; every up frame, compare value and brake bit
must
equal :class:`biped.robots.planar6.firmware.LegFirmware`'s, over randomized link faults and over a
whole walk of the PC control program in virtual time. The ATmega16 build is checked for
size when avr-gcc is installed.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hw_support import max_error_deg, planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.cli.app import main
from biped.hw.transport import open_serial
from biped.hw.virtual import VirtualBench
from biped.robots.planar6 import protocol
from biped.robots.planar6.c_firmware import (
    SOURCE_DIR,
    CFirmwareBuildError,
    CLegFirmware,
    CompilerNotFoundError,
    build_library,
    crc8,
    crc16,
    find_compiler,
    load_library,
)
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.firmware import LegFirmware
from biped.robots.planar6.latency import count_rad, link_delay_periods
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.program import RunResult, run_planar6
from biped.robots.planar6.protocol import (
    LEG_LEFT,
    LEG_RIGHT,
    STATUS_BOOTED,
    STATUS_LINK_ERROR,
    STATUS_NO_COMMAND,
    STATUS_WATCHDOG,
    DownFrame,
    InfoFrame,
    UpFrame,
    check_up,
)

FLASH_BYTES = 16384  # ATmega16: 16 KB of flash
RAM_BYTES = 1024  # and 1 KB of SRAM


@pytest.fixture
def c_core() -> None:
    """Skip where the core cannot be built: no C compiler."""
    try:
        load_library()
    except CompilerNotFoundError as error:
        pytest.skip(f"no C compiler: {error}")


# --- the CRC and the compiler ---------------------------------------------------------------


@pytest.mark.usefixtures("c_core")
def test_crc8_matches_protocol_on_known_vectors() -> None:
    # CRC-8/AUTOSAR (poly 0x2F, init 0xFF) checks "123456789" to 0xDF after its final XOR
    # of 0xFF; the protocol's CRC has no final XOR: 0xDF ^ 0xFF = 0x20.
    assert crc8(b"123456789") == protocol.crc8(b"123456789") == 0x20
    assert crc8(b"") == 0xFF
    for byte in range(256):
        for initial in (0x00, 0xFF, 0x5A):
            data = bytes((byte,))
            assert crc8(data, initial) == protocol.crc8(data, initial)
    rng = np.random.default_rng(0)
    for _ in range(500):
        data = rng.integers(0, 256, int(rng.integers(1, 200)), dtype=np.uint8).tobytes()
        assert crc8(data) == protocol.crc8(data)
    # The byte the Python encoder appends to an up frame is the C CRC of the bytes before it.
    frame = UpFrame(9, 0b0101, (1, -2, 30000)).encode()
    assert crc8(frame[:-1]) == frame[-1]


@pytest.mark.usefixtures("c_core")
def test_crc16_matches_protocol_on_known_vectors() -> None:
    # CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR): 0x29B1.
    assert crc16(b"123456789") == protocol.crc16(b"123456789") == 0x29B1
    rng = np.random.default_rng(1)
    for _ in range(500):
        data = rng.integers(0, 256, int(rng.integers(0, 200)), dtype=np.uint8).tobytes()
        initial = int(rng.integers(0, 0x10000))
        assert crc16(data, initial) == protocol.crc16(data, initial)
    # A down frame's CRC covers the leg id, the sync byte and the answered frame's 28 high
    # bits (not sent), then the bytes after the sync.
    frame = DownFrame(0xABCD1234, 0b101, (1, 128, 255), LEG_RIGHT).encode()
    hidden = bytes((LEG_RIGHT, 0x5A, 0xAB, 0xCD, 0x01, 0x23))
    assert crc16(hidden + frame[1:5]) == int.from_bytes(frame[5:], "little")


def test_no_compiler_is_a_clear_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    with pytest.raises(CompilerNotFoundError) as caught:
        find_compiler()
    assert "apt-get install gcc" in str(caught.value) and "--firmware python" in str(caught.value)
    assert caught.value.tried == ("cc", "gcc", "clang")


@pytest.mark.usefixtures("c_core")
def test_library_is_cached_by_hash_and_written_atomically(tmp_path: Path) -> None:
    first = build_library(cache_dir=tmp_path)
    stamp = first.stat().st_mtime_ns
    again = build_library(cache_dir=tmp_path)
    assert again == first and again.stat().st_mtime_ns == stamp  # not rebuilt
    assert re.fullmatch(r"libleg_core-[0-9a-f]{16}\.so", first.name)
    assert [p.name for p in tmp_path.iterdir()] == [first.name]  # no temporary left
    # A compiler that fails leaves nothing behind either, and says what it ran.
    false = shutil.which("false")
    assert false is not None
    with pytest.raises(CFirmwareBuildError) as caught:
        build_library(cache_dir=tmp_path / "failing", compiler=false)
    assert "leg_core.c" in str(caught.value)
    assert list((tmp_path / "failing").iterdir()) == []


@pytest.mark.usefixtures("c_core")
def test_core_is_clean_c99_and_counts_edges(tmp_path: Path) -> None:
    # -Werror over the strict warnings: the core must build on any C99 compiler.
    cc = find_compiler()
    flags = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Wconversion", "-Werror"]
    program = tmp_path / "edges.c"
    program.write_text(
        '#include <stdio.h>\n#include "leg_core.h"\n'
        "int main(void) {\n"
        "  struct leg leg; int i;\n"
        "  leg_init(&leg, 10u, 1u, 7u);\n"
        "  for (i = 0; i < 40000; ++i) leg_count_edge(&leg, 0u, 1);\n"
        "  for (i = 0; i < 3; ++i) leg_count_edge(&leg, 1u, -1);\n"
        '  printf("%d %d %d\\n", leg_count(&leg, 0u), leg_count(&leg, 1u),\n'
        "         leg_count(&leg, 2u));\n"
        "  return 0;\n}\n"
    )
    binary = tmp_path / "edges"
    command = [cc, *flags, f"-I{SOURCE_DIR}", "-o", str(binary), str(program)]
    subprocess.run([*command, str(SOURCE_DIR / "leg_core.c")], check=True)
    out = subprocess.run([str(binary)], capture_output=True, text=True, check=True).stdout
    assert out.split() == [str(40000 - 65536), "-3", "0"]  # 40000 edges wrap to -25536


# --- one board, randomized, against the Python board ---------------------------------------


def _down_bytes(rng: np.random.Generator, counter: int) -> bytes:
    """What a PC (or a fault) might send a board whose next up frame is ``counter``."""
    data = bytearray()
    for _ in range(int(rng.choice([0, 1, 1, 1, 1, 2]))):
        kind = rng.random()
        levels = rng.integers(0, 256, 3)
        brake = int(rng.integers(0, 8)) if rng.random() < 0.2 else 0
        lv = (int(levels[0]), int(levels[1]), int(levels[2]))
        if kind < 0.85:  # a command, mostly fresh (age 1-3), sometimes stale (4) or old
            age = int(rng.integers(1, 5)) if rng.random() < 0.95 else int(rng.integers(5, 40))
            frame = DownFrame((counter - age) % (1 << 32), brake, lv, LEG_RIGHT)
        elif kind < 0.91:
            frame = DownFrame.stop()
        elif kind < 0.96:
            frame = DownFrame.info_request()
        else:  # a command for the other leg: it never checks here
            frame = DownFrame((counter - 1) % (1 << 32), brake, lv, LEG_LEFT)
        data += frame.encode()
    return bytes(data)


def _scenario(
    baud: float, period_s: float, watchdog_s: float, periods: int, seed: int
) -> dict[str, int]:
    """Drive a Python and a C board with the same bytes and pulses; compare every output."""
    rng = np.random.default_rng(seed)
    boards: list[LegFirmware | CLegFirmware] = [
        LegFirmware("python", baud, watchdog_s, leg=LEG_RIGHT),
        CLegFirmware("c", baud, watchdog_s, period_s=period_s, leg=LEG_RIGHT),
    ]
    t0 = 1000.0
    pulses = np.zeros(3, dtype=np.int64)
    for board in boards:
        board.power_up(pulses, t0)
    seen = {"frames": 0, "skipped": 0, "booting": 0, "wraps": 0, "status_bits": 0, "info": 0}
    stall = 0
    last_counts = (0, 0, 0)
    for k in range(1, periods):
        now = t0 + k * period_s
        # The plant: a random walk, and now and then a jump that wraps a 16-bit counter.
        step = rng.integers(-40, 41, 3)
        if rng.random() < 0.01:
            step[rng.integers(3)] += int(rng.choice([-1, 1])) * 40000
        pulses = pulses + step
        if stall:
            stall -= 1
        elif rng.random() < 0.01:
            stall = int(rng.integers(3, 3 + 3 * math.ceil(watchdog_s / period_s)))
        else:
            counter = int(load_library().leg_counter(boards[1]._state))
            data = bytearray(_down_bytes(rng, counter))
            if data and rng.random() < 0.05:  # one flipped bit
                data[rng.integers(len(data))] ^= 1 << int(rng.integers(8))
            if data and rng.random() < 0.03:  # one byte lost
                del data[rng.integers(len(data))]
            if rng.random() < 0.03:  # line noise, sync bytes included
                noise = rng.choice([0x5A, 0x00, 0xFF, 0xA5, int(rng.integers(256))], 4)
                at = int(rng.integers(len(data) + 1))
                data[at:at] = bytes(int(b) for b in noise)
            cuts = sorted(int(c) for c in rng.integers(0, len(data) + 1, int(rng.integers(0, 3))))
            pieces = [bytes(data[a:b]) for a, b in zip([0, *cuts], [*cuts, len(data)], strict=True)]
            for piece in pieces:
                when = now - period_s * float(rng.random())
                for board in boards:
                    board.receive(piece, when)
        if rng.random() < 0.003:
            when = now - period_s * float(rng.random())
            for board in boards:
                board.reset(when)
        if rng.random() < 0.001:
            for board in boards:
                board.power_up(pulses, now)
        out = [board.sample(pulses, now) for board in boards]
        assert out[0] == out[1], (k, out)
        python, c = boards
        assert c.pwm.levels == python.pwm.levels and c.pwm.brake == python.pwm.brake, k
        assert np.array_equal(c.pwm.duties(), python.pwm.duties())
        assert c.powered == python.powered
        if out[0] is None:
            seen["booting" if not python.powered else "skipped"] += 1
            continue
        up = check_up(out[0][0])
        assert up is not None
        seen["frames"] += 1
        if isinstance(up, InfoFrame):
            seen["info"] += 1
            seen["status_bits"] |= up.flags
            continue
        seen["status_bits"] |= up.status
        seen["wraps"] += sum(
            abs(n - o) > 32768 for n, o in zip(up.counts, last_counts, strict=True)
        )
        last_counts = up.counts
    assert boards[1].counters == boards[0].counters
    counters = boards[0].counters
    seen.update(
        commands=counters.commands,
        bad_crc=counters.bad_crc,
        sync_lost=counters.sync_lost,
        watchdog_trips=counters.watchdog_trips,
        resets=counters.resets,
        ages=len(counters.delay_periods),
        stale=counters.stale,
        stops=counters.stops,
        requests=counters.requests,
    )
    assert set(counters.delay_periods) <= {1, 2, 3}  # nothing older than 3 periods applied
    return seen


@pytest.mark.usefixtures("c_core")
@pytest.mark.parametrize(
    ("baud", "period_s", "watchdog_s"),
    [
        (9600, 0.01, 0.095),  # the thesis' link; the watchdog trips at 10 idle periods
        (115200, 1 / 64, 8 / 64),  # times exact in binary: the boundary itself (9 periods)
        (4800, 0.01, 0.035),  # frames longer than a period: every other one is skipped
        (19200, 0.01, 0.004),  # a watchdog shorter than a period: the first miss trips it
    ],
)
def test_random_scenarios_match_byte_for_byte(
    baud: float, period_s: float, watchdog_s: float
) -> None:
    seen = _scenario(baud, period_s, watchdog_s, periods=12000, seed=int(baud))
    assert seen["bad_crc"] > 70 and seen["resets"] >= 10 and seen["booting"] > 0
    assert seen["wraps"] > 5 and seen["stale"] > 10 and seen["stops"] > 40
    assert seen["requests"] > 30 and seen["info"] > seen["resets"]  # power-ups and requests
    if baud == 4800:
        # Frames longer than a period: every other up frame is skipped, and the commands
        # queue on the line behind each other until nearly every one arrives too old.
        assert seen["skipped"] > 5000 and seen["commands"] <= 5 and seen["stale"] > 10
        return
    assert seen["skipped"] == 0
    # The scenario reached every branch: each status bit, the faults, the wrap, resets.
    assert seen["status_bits"] == (
        STATUS_BOOTED | STATUS_WATCHDOG | STATUS_LINK_ERROR | STATUS_NO_COMMAND
    )
    assert seen["sync_lost"] > 50 and seen["watchdog_trips"] > 5
    assert seen["commands"] > 1000 and seen["ages"] == 3 and seen["stale"] > 700


@pytest.mark.parametrize("board_class", [LegFirmware, CLegFirmware])
def test_status_bits_from_boot_to_watchdog(
    board_class: type, request: pytest.FixtureRequest
) -> None:
    if board_class is CLegFirmware:
        request.getfixturevalue("c_core")
    board = board_class("board", 115200, leg=LEG_RIGHT)  # 0.1 s watchdog: 10 idle periods
    zero = np.zeros(3, dtype=np.int64)
    board.eeprom_block = 5  # this board has booted before: its EEPROM says block 5
    board.power_up(zero, 0.0)
    assert board.eeprom_block == 7  # two ahead, stored before the first frame
    number = 5 << 16  # the full number of the next up frame

    def frame(k: float, *commands: DownFrame) -> UpFrame | InfoFrame:
        nonlocal number
        data = b"".join(c.encode() for c in commands)
        if data:  # 9.9 ms before the period: up to 14 frames arrive by its start
            board.receive(data, k * 0.01 - 0.0099)
        sent = board.sample(zero, k * 0.01)
        assert sent is not None
        up = check_up(sent[0])
        assert up is not None
        number += 1
        return up

    def status(k: float, *commands: DownFrame) -> int:
        up = frame(k, *commands)
        assert isinstance(up, UpFrame)
        return up.status

    def command(levels: tuple[int, int, int], age: int = 1, brake: int = 0) -> DownFrame:
        return DownFrame((number - age) % (1 << 32), brake, levels, LEG_RIGHT)

    first = frame(0.5)  # the first frame after power-up says who the board is
    assert isinstance(first, InfoFrame)
    assert (first.leg, first.protocol, first.counter) == (LEG_RIGHT, 3, 5 << 16)
    assert first.flags == STATUS_BOOTED | STATUS_NO_COMMAND
    assert status(1) == STATUS_BOOTED | STATUS_NO_COMMAND
    # A command of the other leg, or one that answers nothing recent, is not applied.
    other = DownFrame(number - 1, 0, (200, 10, 128), LEG_LEFT)
    # (a board starts in sync: the first fails its check there and is reported)
    assert status(1.5, other, other) == STATUS_BOOTED | STATUS_LINK_ERROR | STATUS_NO_COMMAND
    assert board.pwm.brake == 0b111
    assert status(2, command((200, 10, 128), age=4), command((200, 10, 128), age=4)) == (
        STATUS_BOOTED | STATUS_LINK_ERROR | STATUS_NO_COMMAND
    )
    assert board.pwm.brake == 0b111 and board.counters.stale == 2
    assert status(3, command((200, 10, 128))) == 0  # the first fresh command: BOOTED off
    assert board.pwm.levels == (200, 10, 128) and board.pwm.brake == 0
    assert [status(k) for k in (4, 5)] == [STATUS_NO_COMMAND] * 2
    assert board.pwm.levels == (200, 10, 128) and board.pwm.brake == 0  # held 2 periods
    # The 3rd idle period: the newest command is out of the freshness window, so the
    # outputs go to 50 % with every brake on; the watchdog's trip still comes at the 11th.
    assert status(6) == STATUS_NO_COMMAND
    assert board.pwm.levels == (128, 128, 128) and board.pwm.brake == 0b111
    assert [status(k) for k in range(7, 14)] == [STATUS_NO_COMMAND] * 7
    assert status(14) == STATUS_WATCHDOG | STATUS_NO_COMMAND  # the 11th: braked
    assert board.pwm.levels == (128, 128, 128) and board.pwm.brake == 0b111
    corrupt = bytearray(command((1, 2, 3)).encode())
    corrupt[3] ^= 0x10
    board.receive(bytes(corrupt), 0.145)
    assert status(15) == STATUS_WATCHDOG | STATUS_LINK_ERROR | STATUS_NO_COMMAND
    # After the trip only a fresh command drives again: played-back old ones do not, those
    # 4-15 frames old are counted stale, older ones fail their CRC (the hidden high bits).
    old = [DownFrame(number - age, 0, (250,) * 3, LEG_RIGHT) for age in range(4, 16)]
    ancient = DownFrame(number - 17, 0, (250,) * 3, LEG_RIGHT)
    assert status(16, *old, ancient) == STATUS_WATCHDOG | STATUS_LINK_ERROR | STATUS_NO_COMMAND
    assert board.pwm.brake == 0b111
    # The failed frame left the parser hunting: it takes the next command once the one
    # after it starts where it should, a period later (both still fresh then).
    assert status(17, command((9, 9, 9))) == STATUS_WATCHDOG | STATUS_NO_COMMAND
    assert status(18, command((1, 2, 3), brake=0b010)) == 0
    assert board.pwm.levels == (1, 2, 3) and board.pwm.brake == 0b010
    # A key-0 stop brakes at once, whatever its age, but is no command.
    assert status(19, DownFrame.stop()) == STATUS_NO_COMMAND
    assert board.pwm.brake == 0b111
    # On request, the next frame is an info frame again.
    info = frame(20, DownFrame.info_request())
    assert isinstance(info, InfoFrame) and info.counter == number - 1
    counters = board.counters
    assert counters.watchdog_trips == 1 and counters.bad_crc == 3 and counters.stops == 1
    assert counters.stale == 2 + 12 and counters.requests == 1
    # Applied: the first command (age 1), then at 18 the newest of two (ages 2 and 1).
    assert counters.delay_periods == {1: 2} and counters.commands == 3


# --- the PC control program over the emulator, in virtual time -----------------------------


def _virtual_walk(firmware: str, baud: int) -> tuple[RunResult, Planar6Emulator]:
    walk = planar6_walk(2)
    emulator = Planar6Emulator(baud=baud, q0_rad=walk.q[0], firmware=firmware, open_ptys=False)
    # 0.5 % of the bytes to the boards corrupted; the left board resets at 0.8 s.
    bench = VirtualBench(emulator, corrupt_down=0.005, seed=7)
    bench.reset_board(1, 0.8)
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    result = run_planar6(bench.ports, walk, controller, count_rad(), clock=bench.clock)
    bench.clock.sleep(0.05)  # the stop frames reach the boards
    return result, emulator


@pytest.mark.usefixtures("c_core")
@pytest.mark.parametrize("baud", [9600, 115200])
def test_control_program_walks_the_same_on_c_and_python_firmware(baud: int) -> None:
    python, python_emulator = _virtual_walk("python", baud)
    c, c_emulator = _virtual_walk("c", baud)
    assert python.stop_reason == c.stop_reason == "completed", (python.message, c.message)
    assert python.ticks == c.ticks == 221
    # Exactly the same run: every measured angle, counter and event.
    assert np.array_equal(python.q, c.q)
    assert python.counters == c.counters and python.events == c.events
    for board_py, board_c in zip(python_emulator.boards, c_emulator.boards, strict=True):
        assert board_c.counters == board_py.counters
        assert board_c.pwm.levels == board_py.pwm.levels == (128, 128, 128)
        assert board_c.pwm.brake == board_py.pwm.brake == 0b111  # the clean stop arrived
    # The boards measured the link's delay of docs/protocol.md: 2 periods at 9600 bit/s.
    for board in c_emulator.boards:
        ages = board.counters.delay_periods
        assert max(ages, key=lambda age: ages[age]) == link_delay_periods(baud)
    # The faults were there and the walk rode through them.
    assert c.counters["controller_resets"] == 1
    assert sum(b.counters.bad_crc + b.counters.sync_lost for b in c_emulator.boards) > 0
    error = max_error_deg(c.q_ref, c.q)
    assert np.array_equal(error, max_error_deg(python.q_ref, python.q))
    assert error.max() < 45.0


@pytest.mark.slow
@pytest.mark.usefixtures("c_core")
def test_c_firmware_walks_over_ptys_in_real_time() -> None:
    walk = planar6_walk(2)
    # A loaded machine can stall this process past a 100 ms watchdog: here it waits 1 s.
    emulator = Planar6Emulator(baud=115200, q0_rad=walk.q[0], watchdog_s=1.0, firmware="c")
    emulator.start(duration_s=30.0)
    ports = [open_serial(p, 115200) for p in emulator.ports]
    try:
        result = run_planar6(
            ports, walk, DutyPID(load_gain_set("pid_II", planar6_parameters())), count_rad()
        )
        time.sleep(0.05)  # the stop frames' wire time and the next sample
    finally:
        for port in ports:
            port.close()
        emulator.close()
    assert result.stop_reason == "completed" and result.ticks == walk.t.shape[0]
    assert result.counters["frames_bad_crc"] == 0 and result.counters["frames_dropped"] == 0
    # As the Python boards over ptys (test_end_to_end): 18 deg at the knee in process.
    assert max_error_deg(result.q_ref, result.q).max() < 25.0
    for board in emulator.boards:
        assert board.pwm.brake == 0b111 and board.pwm.levels == (128, 128, 128)


# --- the command line and the AVR build ------------------------------------------------------


@pytest.mark.usefixtures("c_core")
def test_emulate_runs_the_c_firmware(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["emulate", "planar6", "--firmware", "c", "--duration", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "right-leg controller: /dev/" in out and "emulating planar6" in out


def test_unknown_firmware_is_a_one_line_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["emulate", "planar6", "--firmware", "rust", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--firmware" in err and err.count("\n") == 0


def _avr_size(path: Path) -> dict[str, int]:
    out = subprocess.run(["avr-size", str(path)], capture_output=True, text=True, check=True)
    text, data, bss = (int(v) for v in out.stdout.splitlines()[1].split()[:3])
    return {"text": text, "data": data, "bss": bss}


@pytest.fixture
def avr_toolchain() -> Iterator[None]:
    """Skip without avr-gcc (Debian: apt-get install gcc-avr avr-libc binutils-avr)."""
    missing = [t for t in ("avr-gcc", "avr-objcopy", "avr-size", "make") if not shutil.which(t)]
    if missing:
        pytest.skip(f"not on PATH: {', '.join(missing)} (apt-get install gcc-avr avr-libc)")
    yield


@pytest.mark.usefixtures("avr_toolchain")
def test_avr_build_fits_an_atmega16(tmp_path: Path) -> None:
    refused = subprocess.run(
        ["make", "-C", str(SOURCE_DIR), "avr", f"BUILD={tmp_path}"],
        capture_output=True,
        text=True,
        check=False,
    )
    # Without the leg there is no image: a board must know which leg it drives.
    assert refused.returncode != 0 and "LEG must be right or left" in refused.stdout
    for leg in ("left", "right"):  # the right leg's image is the one measured below
        done = subprocess.run(
            ["make", "-B", "-C", str(SOURCE_DIR), "avr", f"BUILD={tmp_path}", f"LEG={leg}"],
            capture_output=True,
            text=True,
            check=False,
        )
        assert done.returncode == 0, done.stdout + done.stderr
        assert "warning" not in done.stderr.lower(), done.stderr
    size = _avr_size(tmp_path / "leg.elf")
    flash, ram = size["text"] + size["data"], size["data"] + size["bss"]
    assert flash <= FLASH_BYTES and ram <= RAM_BYTES, size
    # Room to spare: the stack (interrupts nest at most one deep) has most of the RAM.
    assert ram < RAM_BYTES // 4, size
    hex_lines = (tmp_path / "leg.hex").read_text().splitlines()
    assert hex_lines[0].startswith(":") and hex_lines[-1] == ":00000001FF"
