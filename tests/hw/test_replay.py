"""Commands bound to one boot and one run; quiet lines; what the plant does after a stop.

Replays of a recorded walk (:mod:`biped.robots.planar6.attacks`) on the virtual-time bench
and over ptys, on the Python board and the C core. Protocol version 2 applied 310, 321 and
308 of 321 recorded commands replayed after a reset, after its 16-bit wrap and into a new
run; version 3 applies none.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from hw_support import planar6_walk

from biped.actuation.pid import DutyPID, load_gain_set
from biped.errors import ValidationError
from biped.hw.clock import SYSTEM_CLOCK
from biped.hw.emulator import Board
from biped.hw.transport import SerialTransport, open_serial
from biped.robots.planar6.attacks import (
    REPLAYS,
    STOP_CAUSES,
    frame_number,
    record,
    replay,
    stop_excursion,
)
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.program import run_planar6
from biped.robots.planar6.protocol import (
    BLOCK_FRAMES,
    DownFrame,
    InfoFrame,
    UpFrame,
    up_parser,
)


@pytest.mark.slow
@pytest.mark.parametrize("kind", REPLAYS)
def test_a_recorded_walk_replayed_later_applies_no_command(firmware_kind: str, kind: str) -> None:
    result = replay(kind, firmware_kind)
    assert result.recorded == 321  # the 3-step walk's commands to the right board
    if kind == "new_run":
        # The PC of the new run sees its board never take a command and stops (110 ms).
        assert result.played >= 10
    else:
        # Each recorded frame went out when the board's number matched its low 16 bits.
        assert result.played >= 300
    assert result.applied == 0 and result.driving == 0


@pytest.mark.slow
def test_a_reboot_starts_a_block_no_boot_used_and_the_eeprom_survives_it(
    firmware_kind: str,
) -> None:
    from biped.hw.virtual import VirtualBench

    walk = planar6_walk(2)
    emulator = Planar6Emulator(9600, q0_rad=walk.q[0], firmware=firmware_kind, open_ptys=False)
    bench = VirtualBench(emulator)
    # The info frame 0 went out at t = 0 (on the simulated chip at its first tick, 20 ms).
    bench.clock.sleep(0.025 if firmware_kind == "avr" else 0.005)
    assert frame_number(emulator, 0) == 1
    numbers = []
    for _ in range(3):
        board = emulator.boards[0]
        board.reset(bench.t)
        bench.clock.sleep(0.1)
        numbers.append(frame_number(emulator, 0))
    # Blocks 2, 4, 6: each power-up starts two blocks on (the EEPROM held "two ahead").
    assert [n // BLOCK_FRAMES for n in numbers] == [2, 4, 6]
    assert emulator.boards[0].eeprom_block == 8
    # A block's end reserves the one after the next, as the AVR build writes it.
    bench.clock.sleep((BLOCK_FRAMES - numbers[-1] % BLOCK_FRAMES) * emulator.period_s)
    assert frame_number(emulator, 0) // BLOCK_FRAMES == 7
    if firmware_kind == "avr":  # the image writes it one byte a period, high byte first
        bench.clock.sleep(2 * emulator.period_s)
    assert emulator.boards[0].eeprom_block == 9
    # The PC still walks the rebooted board: it takes the new numbers from the info frame.
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    result = run_planar6(bench.ports, walk, controller, count_rad(), clock=bench.clock)
    assert result.stop_reason == "completed", result.message


@pytest.mark.parametrize("cause", STOP_CAUSES)
def test_a_quiet_line_brakes_within_the_freshness_window(firmware_kind: str, cause: str) -> None:
    # Commands stop 1.7 s into the default walk (one of six instants measured, 0.5-2.5 s).
    # Version 2 held the last duties for the watchdog's 100 ms (110 ms on the C core): the
    # joints then ended up to 160 deg (Python) and 181 deg (C) away from where the same walk
    # braked at that instant goes (64 deg with the line jammed). Now every motor is braked
    # 30 ms on (3 periods: the freshness window), and the difference is 29.6 deg at this
    # instant whatever the cause (35.3 deg at worst, 2.5 s in, with both boards silent).
    result = stop_excursion(cause, firmware_kind, at_s=1.7)
    assert result.quiet_after_ms == pytest.approx(30.0, abs=0.01)
    # On the simulated chips the walk runs 20 ms later (their boot), so 1.7 s is another
    # moment of the gait: 37.3 deg with the PC killed or paused.
    assert result.beyond_stop_deg < (38.0 if firmware_kind == "avr" else 32.0), result
    # Braked legs still sag (the plant's gravity through shorted motors): the joints move
    # up to 91 deg over 2 s however soon the brakes come on (98.0 deg on the simulated
    # chips, whose walk starts 20 ms later, after their boot, and stops in another pose).
    assert result.excursion_deg < (100.0 if firmware_kind == "avr" else 95.0), result
    # The PC stops on its own: stalled when paused, else on the board's watchdog bit or
    # (the C core at this instant) on the tracking error of the braked joints first.
    expected = {"pc_paused": {"stalled"}}
    assert result.outcome in expected.get(cause, {"board_watchdog", "tracking_error"}), result


@pytest.mark.realtime
@pytest.mark.slow
def test_a_walk_replayed_over_a_pty_after_a_reset_applies_nothing(firmware_kind: str) -> None:
    # The PC walks over ptys while its commands to the right board are recorded; the board
    # then reboots, and an attacker on its port replays the recording: it asks for an info
    # frame (the board's number), follows the up frames, and answers each with the recorded
    # command for the same low 16 bits.
    baud = 115200
    walk = planar6_walk(2)
    reset_s = float(walk.t[-1]) + 2.0  # after the walk, whatever the start-up took
    emulator = Planar6Emulator(baud, q0_rad=walk.q[0], watchdog_s=1.0, firmware=firmware_kind)
    emulator.reset_board(0, reset_s)
    began = time.monotonic()
    emulator.start(duration_s=30.0)  # bounded even if the test fails
    try:
        ports = [open_serial(p, baud) for p in emulator.ports]
        recording = record(ports, SYSTEM_CLOCK, walk)
        for port in ports:
            port.close()
        assert len(recording.frames) > 150
        time.sleep(max(0.0, reset_s + 0.3 - (time.monotonic() - began)))
        board = emulator.boards[0]
        assert board.counters.resets == 1
        commands_before = board.counters.commands
        attacker = open_serial(emulator.ports[0], baud)
        try:
            played, driving = _replay_on_port(attacker, recording.frames, board, 3.0)
        finally:
            attacker.close()
    finally:
        emulator.close()
    assert played > 150  # the recorded frames went out when the numbers matched
    assert board.counters.commands == commands_before  # not one applied
    assert driving == 0 and board.pwm.brake == 0b111


def _replay_on_port(
    port: SerialTransport, frames: dict[int, bytes], board: Board, duration_s: float
) -> tuple[int, int]:
    """Send each recorded frame right after the up frame whose number it answered."""
    parser = up_parser()
    port.write(DownFrame.info_request().encode())
    number: int | None = None
    played = driving = 0
    end = time.monotonic() + duration_s
    while time.monotonic() < end:
        for frame in parser.feed(port.read()):
            if isinstance(frame, InfoFrame):
                number = frame.counter
            elif isinstance(frame, UpFrame) and number is not None:
                number += 1 + (frame.seq - number - 1) % 16
            else:
                continue
            recorded = frames.get(number & 0xFFFF)
            if recorded is not None:
                port.write(recorded)
                played += 1
        pwm = board.pwm
        driving += any(not (pwm.brake >> j) & 1 and pwm.levels[j] != 128 for j in range(3))
        time.sleep(0.001)
    return played, driving


def test_a_restarted_emulator_starts_at_a_random_block() -> None:
    # A `biped emulate` process keeps no EEPROM: each one starts its boards at a random
    # block, so a recording from an earlier process does not check on a later one.
    from biped.robots.planar6.hardware import Planar6Hardware

    pose = np.zeros(6)
    blocks = {
        Planar6Emulator(q0_rad=pose, open_ptys=False, eeprom_block=None).boards[0].eeprom_block
        for _ in range(8)
    }
    assert len(blocks) >= 7  # 8 draws of 65,536: a repeat has a chance of 4e-4
    assert Planar6Emulator(q0_rad=pose, open_ptys=False).boards[1].eeprom_block == 0
    with pytest.raises(ValidationError, match="block in"):
        Planar6Emulator(q0_rad=pose, open_ptys=False, eeprom_block=1 << 16)
    # What `biped emulate planar6` builds.
    drawn = []
    for _ in range(3):
        emulator = Planar6Hardware().emulator(9600, "joint", "python")
        try:
            assert isinstance(emulator, Planar6Emulator)
            drawn.append(emulator.boards[0].eeprom_block)
        finally:
            emulator.close()
    assert len(set(drawn)) >= 2
