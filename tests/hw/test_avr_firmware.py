"""The planar6 leg image on simavr's ATmega16 against the C core, and what the chip measures.

The AVR image (avr_atmega16.c + leg_core.c, avr-gcc) runs on simavr through
:class:`biped.robots.planar6.avr_firmware.AvrLegFirmware`: its frames, compare registers,
brake pins and diagnostics must equal the C core's (:class:`CLegFirmware`) over randomized
link faults; the PC program walks the robot model through two simulated chips in virtual
time; and the chip's own figures stay within their budgets (docs/firmware.md): the work of a
period within half the period, the stack and static data within half the RAM, the receive
interrupt within a byte time. Skipped, with the reason, where avr-gcc or libsimavr is
missing (Debian: apt-get install gcc-avr avr-libc binutils-avr simavr libsimavr-dev).
"""

from __future__ import annotations

import math
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hw_support import max_error_deg, planar6_walk
from test_c_firmware import _down_bytes

from biped.actuation.pid import DutyPID, load_gain_set
from biped.cli.app import main
from biped.hw.transport import open_serial
from biped.hw.virtual import VirtualBench
from biped.robots.planar6 import avr_firmware
from biped.robots.planar6.avr_firmware import (
    F_CPU_HZ,
    FLASH_BYTES,
    RAM_BYTES,
    RAM_END,
    TICK_AFTER_SAMPLE_S,
    AvrLegFirmware,
    AvrToolchainMissingError,
    build_image,
)
from biped.robots.planar6.c_firmware import SOURCE_DIR, CLegFirmware
from biped.robots.planar6.emulator import Planar6Emulator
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
    check_up,
)

PERIOD_S = 0.01
PERIOD_CYCLES = 73728  # 10 ms at 7.3728 MHz


@pytest.fixture
def avr_chip() -> Iterator[None]:
    """Skip where the image cannot run: no avr-gcc, no libsimavr (with the reason)."""
    missing = avr_firmware.missing_toolchain()
    if missing is not None:
        pytest.skip(f"the AVR image on simavr needs {missing}")
    yield


def test_missing_avr_gcc_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(avr_firmware.shutil, "which", lambda name: None)
    with pytest.raises(AvrToolchainMissingError, match=r"avr-gcc .*apt-get install gcc-avr"):
        build_image(LEG_RIGHT)
    assert "avr-gcc" in (avr_firmware.missing_toolchain() or "")


# --- the chip against the C core, byte for byte ---------------------------------------------


def _in_tick_window(end_s: float, t0_s: float) -> bool:
    """Whether a byte ending at ``end_s`` falls between a sample and the chip's tick (the
    core takes it a period later than the chip), with a margin for the receive interrupt."""
    phase = (end_s - t0_s) / PERIOD_S
    frac = phase - math.floor(phase)
    return frac < 2.0 * TICK_AFTER_SAMPLE_S / PERIOD_S or frac > 1.0 - 1e-6


def _chip_against_core(baud: int, watchdog_s: float, periods: int, seed: int) -> dict[str, int]:
    """Drive the chip and the C core with the same bytes and pulses; compare every output."""
    rng = np.random.default_rng(seed)
    chip = AvrLegFirmware("avr", baud, watchdog_s, leg=LEG_RIGHT)
    core = CLegFirmware("c", baud, watchdog_s, period_s=PERIOD_S, leg=LEG_RIGHT)
    chip.eeprom_block = core.eeprom_block = 5
    pulses = np.zeros(3, dtype=np.int64)
    t0 = 1.0
    chip.power_up(pulses, t0)
    # The chip boots from its reset vector: its first frame comes at a later sample, where
    # the core is powered up (the pulses stand still meanwhile).
    boot = 0
    while (first := chip.sample(pulses, t0 + boot * PERIOD_S)) is None:
        boot += 1
    t_start = t0 + boot * PERIOD_S
    core.power_up(pulses, t_start)
    core_first = core.sample(pulses, t_start)
    assert core_first is not None and first[0] == core_first[0]
    seen = {"boot_periods": boot, "frames": 1, "skipped": 0, "status_bits": 0, "wraps": 0}
    stall = 0
    last_counts = (0, 0, 0)
    byte_s = core.rx_wire.byte_time_s()
    lag_s: list[float] = [first[1] - core_first[1]]
    for k in range(1, periods):
        now = t_start + k * PERIOD_S
        # The plant: a random walk within what the counter interrupts keep up with, and
        # motor 3 drifting so that its 16-bit counter wraps every ~260 periods.
        step = rng.integers(-60, 61, 3)
        step[2] += 250
        pulses = pulses + step
        if stall:
            stall -= 1
        elif rng.random() < 0.01:
            stall = int(rng.integers(3, 3 + 3 * math.ceil(watchdog_s / PERIOD_S)))
        else:
            data = bytearray(_down_bytes(rng, core.frame_number()))
            if data and rng.random() < 0.05:  # one flipped bit
                data[rng.integers(len(data))] ^= 1 << int(rng.integers(8))
            if data and rng.random() < 0.03:  # one byte lost
                del data[rng.integers(len(data))]
            if rng.random() < 0.03:  # line noise, sync bytes included
                noise = rng.choice([0x5A, 0x00, 0xFF, 0xA5, int(rng.integers(256))], 4)
                at = int(rng.integers(len(data) + 1))
                data[at:at] = bytes(int(b) for b in noise)
            if data:
                for _ in range(50):  # a write time whose bytes all miss the tick windows
                    when = now - PERIOD_S * float(rng.random())
                    end = max(when, core.rx_wire.free_at_s) + len(data) * byte_s
                    ends = [end - i * byte_s for i in range(len(data))]
                    if not any(_in_tick_window(e, t_start) for e in ends):
                        break
                else:  # the line is queued up to a window: this write is left out
                    data = bytearray()
                # Byte by byte: the core's shell hands a write to the parser when its last
                # byte has arrived, the chip's USART each byte at its stop bit.
                for byte in data:
                    chip.receive(bytes([byte]), when)
                    core.receive(bytes([byte]), when)
        out_chip, out_core = chip.sample(pulses, now), core.sample(pulses, now)
        assert (out_chip is None) == (out_core is None), (k, out_chip, out_core)
        assert chip.pwm.levels == core.pwm.levels and chip.pwm.brake == core.pwm.brake, k
        if out_chip is None or out_core is None:
            seen["skipped"] += 1
            continue
        assert out_chip[0] == out_core[0], (k, out_chip[0].hex(), out_core[0].hex())
        lag_s.append(out_chip[1] - out_core[1])
        up = check_up(out_chip[0])
        assert up is not None
        seen["frames"] += 1
        if isinstance(up, InfoFrame):
            continue
        seen["status_bits"] |= up.status
        seen["wraps"] += sum(
            abs(n - o) > 32768 for n, o in zip(up.counts, last_counts, strict=True)
        )
        last_counts = up.counts
    assert chip.counters == core.counters
    assert chip.frame_number() == core.frame_number()
    assert chip.eeprom_block == core.eeprom_block
    # The chip's frames leave after its period's work: later than the core's, by less than
    # a millisecond (the core has no work time).
    lags = np.array(lag_s)
    assert (lags > 0.0).all() and lags.max() < 1e-3, (lags.min(), lags.max())
    counters = core.counters
    seen.update(
        commands=counters.commands,
        bad_crc=counters.bad_crc,
        sync_lost=counters.sync_lost,
        watchdog_trips=counters.watchdog_trips,
        stale=counters.stale,
        stops=counters.stops,
        requests=counters.requests,
        lag_us_max=round(lags.max() * 1e6),
    )
    return seen


@pytest.mark.usefixtures("avr_chip")
@pytest.mark.parametrize(("baud", "watchdog_s"), [(9600, 0.095), (115200, 0.1)])
def test_chip_matches_the_c_core_byte_for_byte(baud: int, watchdog_s: float) -> None:
    seen = _chip_against_core(baud, watchdog_s, periods=3000, seed=baud)
    # Boot: the image's initialisation and its first 10 ms tick: the 3rd sample.
    assert seen["boot_periods"] == 2 and seen["skipped"] == 0
    # Every branch was reached: each status bit, the faults, the wraps, the watchdog.
    assert seen["status_bits"] | STATUS_BOOTED == (
        STATUS_BOOTED | STATUS_WATCHDOG | STATUS_LINK_ERROR | STATUS_NO_COMMAND
    )
    assert seen["commands"] > 500 and seen["stale"] > 100 and seen["bad_crc"] > 50
    assert seen["sync_lost"] > 10 and seen["watchdog_trips"] >= 5 and seen["wraps"] >= 10
    assert seen["stops"] > 20 and seen["requests"] > 20


# --- the PC program walks the robot model through two chips ----------------------------------


def _walk_over_chips() -> tuple[RunResult, Planar6Emulator]:
    walk = planar6_walk(2)
    emulator = Planar6Emulator(baud=9600, q0_rad=walk.q[0], firmware="avr", open_ptys=False)
    # As the C core's walk: 0.5 % of the bytes to the boards corrupted, a reset at 0.8 s.
    bench = VirtualBench(emulator, corrupt_down=0.005, seed=7)
    bench.reset_board(1, 0.8)
    controller = DutyPID(load_gain_set("pid_II", planar6_parameters()))
    result = run_planar6(bench.ports, walk, controller, count_rad(), clock=bench.clock)
    bench.clock.sleep(0.05)  # the stop frames reach the boards
    return result, emulator


@pytest.mark.usefixtures("avr_chip")
def test_control_program_walks_through_the_simulated_chips() -> None:
    result, emulator = _walk_over_chips()
    assert result.stop_reason == "completed", result.message
    assert result.ticks == 221
    assert result.counters["controller_resets"] == 1
    error = max_error_deg(result.q_ref, result.q)
    assert error.max() < 45.0
    for board in emulator.boards:
        assert isinstance(board, AvrLegFirmware)
        assert board.pwm.levels == (128, 128, 128) and board.pwm.brake == 0b111  # stopped
        ages = board.counters.delay_periods
        assert max(ages, key=lambda age: ages[age]) == link_delay_periods(9600) == 2
        assert set(ages) <= {1, 2, 3}
        # The chip's budgets over the walk (docs/firmware.md, "Measured on simavr").
        stats = board.stats()
        assert stats.ticks > 100
        assert stats.work_max < PERIOD_CYCLES // 2, stats.work_max
        stack = RAM_END + 1 - stats.stack_painted_low
        assert stack == RAM_END - stats.sp_min  # painted and tracked agree
        assert board.image.static_ram_bytes + stack <= RAM_BYTES // 2
        assert stats.rx_latency_max < round(10 * F_CPU_HZ / 9600)  # within a byte time
    assert emulator.boards[1].counters.resets == 1


def _loaded_chip(
    baud: int, copies: int, garbage: int, periods: int
) -> tuple[AvrLegFirmware, int, int]:
    """A chip under load: each period ``copies`` of a fresh command and ``garbage`` random
    bytes, and from its first frame on three motors at 6.5 rad/s at a knee (100 edges a
    period each, 6 times a fast walk's), turning back every 20 periods. Returns the chip,
    the periods with a frame and the frames whose counts equal the pulses fed."""
    rng = np.random.default_rng(1)
    chip = AvrLegFirmware("avr", baud, leg=LEG_RIGHT)
    pulses = np.zeros(3, dtype=np.int64)
    chip.power_up(pulses, 0.0)
    frames = exact = 0
    for k in range(periods):
        now = k * PERIOD_S
        if k >= 3:
            pulses = pulses + np.array([100, -100, 100]) * (1 if k % 40 < 20 else -1)
        a, b, c = (int(v) for v in rng.integers(0, 256, 3))
        levels = (a, b, c)
        frame = DownFrame((chip.frame_number() - 1) % (1 << 32), 0, levels, LEG_RIGHT).encode()
        chip.receive(
            bytes(frame) * copies + bytes(int(b) for b in rng.integers(0, 256, garbage)), now
        )
        out = chip.sample(pulses, now)
        if out is not None:
            frames += 1
            up = check_up(out[0])
            wrapped = tuple(int(v) for v in (pulses + 32768) % 65536 - 32768)
            exact += up is not None and not isinstance(up, InfoFrame) and up.counts == wrapped
    return chip, frames, exact


@pytest.mark.usefixtures("avr_chip")
@pytest.mark.parametrize(("baud", "copies", "garbage"), [(9600, 1, 0), (115200, 16, 4)])
def test_budgets_under_a_busy_line_and_fast_encoders(baud: int, copies: int, garbage: int) -> None:
    """The worst periods: at 9600 bit/s a command every period (the line 73 % busy), at
    115200 bit/s the line full (16 commands and 4 garbage bytes a period, 116 bytes where
    115 fit: every one a CRC-16 check), fast encoders on all three motors."""
    chip, frames, exact = _loaded_chip(baud, copies, garbage, periods=300)
    stats = chip.stats()
    assert stats.work_max < PERIOD_CYCLES // 2, stats.work_max
    assert RAM_END - stats.sp_min + chip.image.static_ram_bytes <= RAM_BYTES // 2
    assert stats.rx_latency_max < round(10 * F_CPU_HZ / baud)  # within a byte time
    assert stats.cli_max < 200  # cycles: only the counter snapshot and the interrupts
    assert stats.ubrrl == round(F_CPU_HZ / (16 * baud)) - 1  # 47 at 9600, 3 at 115200
    assert frames == 298 and exact == 297  # every frame but the info frame: no edge lost
    assert chip.counters.commands > 250


@pytest.mark.usefixtures("avr_chip")
def test_boot_until_the_motors_may_move() -> None:
    """From reset to the first period with a brake off: the PC answers the info frame as
    soon as it has arrived (as a PC at its first tick)."""
    chip = AvrLegFirmware("avr", 9600, leg=LEG_RIGHT)
    pulses = np.zeros(3, dtype=np.int64)
    chip.power_up(pulses, 0.0)
    moved_s = None
    for k in range(20):
        now = k * PERIOD_S
        out = chip.sample(pulses, now)
        if out is not None:
            up = check_up(out[0])
            assert up is not None
            if isinstance(up, InfoFrame):
                assert up.flags & STATUS_BOOTED
                command = DownFrame(up.counter % (1 << 32), 0, (200, 200, 200), LEG_RIGHT)
                chip.receive(command.encode(), out[1])
        if chip.pwm.brake == 0:
            moved_s = now
            break
    stats = chip.stats()
    boot_s = (stats.first_tick - stats.reset_cycle) / F_CPU_HZ
    assert 0.0100 < boot_s < 0.0105  # the initialisation and the first 10 ms tick
    assert (stats.first_sei - stats.reset_cycle) < 3000  # 0.4 ms of initialisation
    # The chip's reset is placed so that its ticks come 41 us after the samples.
    reset_s = chip._origin_s + stats.reset_cycle / F_CPU_HZ
    assert moved_s is not None
    # The info frame at 10.3 ms, on the wire 9.4 ms, its answer 7.3 ms: the motors may
    # move at the third tick, 30.3 ms after the reset on simavr (a real chip adds the
    # fuses' 65 ms and 17 ms of EEPROM writes, docs/firmware.md).
    assert 0.0300 < moved_s - reset_s < 0.0306, moved_s - reset_s
    assert chip.pwm.levels == (200, 200, 200)


def test_image_fits_half_the_chip() -> None:
    if avr_firmware.missing_toolchain() and not avr_firmware.shutil.which("avr-gcc"):
        pytest.skip("the AVR image needs avr-gcc (apt-get install gcc-avr avr-libc)")
    image = build_image(LEG_RIGHT)
    assert image.flash_bytes <= FLASH_BYTES // 2 and image.static_ram_bytes <= RAM_BYTES // 4
    assert image.eeprom_bytes == 2 and image.map_file.exists()


# --- the command line and real time over ptys -------------------------------------------------


@pytest.mark.usefixtures("avr_chip")
def test_emulate_runs_the_avr_image(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["emulate", "planar6", "--firmware", "avr", "--duration", "0.3"]) == 0
    out = capsys.readouterr().out
    assert "right-leg controller: /dev/" in out and "emulating planar6" in out


@pytest.mark.slow
@pytest.mark.realtime
@pytest.mark.usefixtures("avr_chip")
def test_avr_image_walks_over_ptys_in_real_time() -> None:
    walk = planar6_walk(2)
    # A loaded machine can stall this process past a 100 ms watchdog: here it waits 1 s.
    emulator = Planar6Emulator(baud=115200, q0_rad=walk.q[0], watchdog_s=1.0, firmware="avr")
    emulator.start(duration_s=30.0)
    ports = [open_serial(p, 115200) for p in emulator.ports]
    try:
        result = run_planar6(
            ports, walk, DutyPID(load_gain_set("pid_II", planar6_parameters())), count_rad()
        )
        time.sleep(0.05)
    finally:
        for port in ports:
            port.close()
        emulator.close()
    # A loaded machine may start the PC late: the braked legs have sagged, and a homing
    # step comes first.
    assert result.stop_reason == "completed", result.message
    assert result.ticks == walk.t.shape[0] + result.home_ticks
    assert result.counters["frames_bad_crc"] == 0
    assert max_error_deg(result.q_ref, result.q).max() < 25.0
    # The chips keep up (0.1 ms of simavr a board and period): a sample more than a period
    # late is the loaded machine's (5 % allowed, as the walk still completes).
    assert emulator.late_samples <= emulator.samples // 20, emulator.late_samples


def test_emulate_without_avr_gcc_is_a_one_line_error(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(avr_firmware.shutil, "which", lambda name: None)
    assert main(["emulate", "planar6", "--firmware", "avr", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "avr-gcc" in err and "--firmware c" in err and err.count("\n") == 0


def test_the_simulated_image_is_the_one_make_avr_builds(tmp_path: Path) -> None:
    """What simavr ran is what a user flashes: the flash bytes of ``make avr LEG=...``."""
    tools = ("avr-gcc", "avr-objcopy", "avr-size", "avr-nm", "make")
    if missing := [t for t in tools if not avr_firmware.shutil.which(t)]:
        pytest.skip(f"not on PATH: {', '.join(missing)} (apt-get install gcc-avr avr-libc)")
    for leg, name in ((LEG_RIGHT, "right"), (LEG_LEFT, "left")):
        out = tmp_path / name
        done = subprocess.run(
            ["make", "-s", "-C", str(SOURCE_DIR), "avr", f"LEG={name}", f"BUILD={out}"],
            capture_output=True,
            text=True,
            check=False,
        )
        assert done.returncode == 0, done.stdout + done.stderr
        flash = []
        for elf in (build_image(leg).elf, out / "leg.elf"):
            binary = tmp_path / f"{name}-{len(flash)}.bin"
            subprocess.run(
                ["avr-objcopy", "-O", "binary", "-R", ".eeprom", str(elf), str(binary)],
                check=True,
            )
            flash.append(binary.read_bytes())
        assert flash[0] == flash[1] and len(flash[0]) > 2000
