"""The planar6 leg board's AVR image on a simulated ATmega16 (simavr), as an emulator board.

``firmware_c/avr_atmega16.c`` and ``leg_core.c`` are compiled with avr-gcc into the image a
board is flashed with (:func:`build_image`, the Makefile's flags), and run by simavr's
ATmega16 core through a small harness, ``firmware_c/simavr_board.c``, which this module
builds with the system C compiler against libsimavr (:func:`build_harness`) and loads with
ctypes. :class:`AvrLegFirmware` puts the chip behind the interface of
:class:`biped.robots.planar6.firmware.LegFirmware`:

- the bytes from the PC reach the USART's receiver when their stop bit has crossed the wire
  (each byte at its own time, the shell's :class:`~biped.hw.transport.WireClock`);
- the plant's encoder pulses become edges: each period's pulses of a motor, spread evenly
  over the period, a rising and a falling edge of channel A (INT2, INT0, INT1) with
  channel B (PA0-PA2) set to the direction (docs/firmware.md's pin map);
- the H-bridges see the compare registers OCR1B, OCR1A, OCR2 and the brake pins PA4-PA6
  (a brake pin that is not an output is pulled up: braked);
- the frames the USART sends go to the PC byte by byte at the line rate.

Virtual time: the chip and the plant step together on the emulator's clock. At each of the
emulator's samples the chip runs (at 7.3728 MHz, 73 728 cycles a period) up to its next
Timer0 tick, placed :data:`TICK_AFTER_SAMPLE_S` after the sample, through that period's
work and until its up frame has left the USART. The bytes and edges of the coming period
are delivered in the next call; a byte that arrives while the chip is ahead is delivered at
the chip's time (it is processed at the same tick as on a real chip: the parser runs at
the tick). Over ptys (``biped emulate planar6 --firmware avr``) the emulator's real-time
loop calls the same sample, so the chip runs in real time as long as simavr keeps up (a
period takes a few milliseconds of the PC's time; the emulator counts late samples).

At each power-up the chip boots from its reset vector: the image's own initialisation, the
EEPROM write of the frame-number block (3.4 ms a byte in simavr; 8.5 ms on an ATmega16)
and the first 10 ms tick. The board is then aligned so that its ticks come
:data:`TICK_AFTER_SAMPLE_S` after the emulator's samples: its first frame leaves at the
first sample after its boot (3 periods after the power-up, where the Python board and the C
core send their first frame at the power-up's sample). The 65 ms start-up delay of the
fuses is the shell's ``boot_s`` after a reset, as for the other boards (simavr starts at
the reset vector).

The board keeps its EEPROM over resets (:attr:`AvrLegFirmware.eeprom_block` reads and
writes it) and reports the core's diagnostics, read from the chip's RAM.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import math
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError, ValidationError
from biped.hw.c_build import (
    CFirmwareBuildError,
    build_shared_library,
    find_compiler,
    set_prototypes,
    source_digest,
)
from biped.hw.c_build import cache_dir as biped_cache
from biped.robots.planar6.c_firmware import SOURCE_DIR
from biped.robots.planar6.firmware import BoardShell, FirmwareCounters, PWMModule
from biped.robots.planar6.protocol import LEG_IDS, LEG_LEFT, LEG_RIGHT, UP_FRAME_BYTES

__all__ = [
    "F_CPU_HZ",
    "TICK_AFTER_SAMPLE_S",
    "AvrImage",
    "AvrLegFirmware",
    "AvrStats",
    "AvrToolchainMissingError",
    "build_harness",
    "build_image",
    "missing_toolchain",
]

F_CPU_HZ = 7_372_800
"""The assumed crystal (docs/firmware.md) in [Hz]."""

TICK_AFTER_SAMPLE_S = 300 / F_CPU_HZ
"""How long after an emulator sample the chip's Timer0 tick comes in [s] (300 cycles, 41 us):
a byte whose stop bit ends by the sample is in the receive ring by the tick, as the other
boards see every byte that has arrived by the sample."""

RAM_BYTES = 1024
"""The ATmega16's SRAM [bytes] (0x60-0x45F)."""
FLASH_BYTES = 16384
"""The ATmega16's flash [bytes]."""
RAM_END = 0x45F

_AVR_TOOLS = ("avr-gcc", "avr-nm", "avr-size")
_HARNESS_SOURCES = ("simavr_board.c",)
_HARNESS_FLAGS = ("-std=gnu99", "-O2", "-Wall", "-Wextra", "-fPIC", "-shared")
_IMAGE_SOURCES = ("avr_atmega16.c", "leg_core.c", "leg_core.h")
_LEG_NAMES = {LEG_RIGHT: "right", LEG_LEFT: "left"}
_SEQ_MODULO = 16
# Channel A (port index 0-3 for A-D, pin) and channel B (PORTA pin) of motors 1-3.
_CHANNEL_A = ((1, 2), (3, 2), (3, 3))
_CHANNEL_B = (0, 1, 2)
_BRAKE_PINS = (4, 5, 6)
_STATE_DONE, _STATE_CRASHED = 8, 9  # simavr's cpu_Done, cpu_Crashed
# How far past a sample bytes already queued on the line are committed to the chip [s]: a
# period's work takes under 0.5 ms; a flush (tcflush) cannot take back a byte that starts
# this soon after the sample.
_COMMIT_AHEAD_S = 1e-3
# Cycles past the tick the run goes on at least, so the tick's interrupt has started even
# after the longest interrupts-off window (60 cycles measured).
_TICK_GRACE_CYCLES = 200
_SNAP_BYTES = 16  # SB_SNAP of simavr_board.c
_EDGE_CYCLES = 150


class AvrToolchainMissingError(BipedError):
    """avr-gcc or libsimavr is not installed.

    Attributes:
        missing: What is missing, e.g. ``"libsimavr (apt-get install libsimavr-dev)"``.
    """

    def __init__(self, missing: str) -> None:
        self.missing = missing
        super().__init__(
            f"the AVR image cannot run: {missing} is missing; install it or use --firmware c"
        )


def missing_toolchain() -> str | None:
    """What is missing to build and run the image on simavr, or None when nothing is."""
    for tool in _AVR_TOOLS:
        if shutil.which(tool) is None:
            return f"{tool} (apt-get install gcc-avr avr-libc binutils-avr)"
    if not Path("/usr/include/simavr/sim_avr.h").exists() and not _simavr_header_elsewhere():
        return "simavr's headers (apt-get install libsimavr-dev)"
    if ctypes.util.find_library("simavr") is None:
        return "libsimavr (apt-get install simavr libsimavr-dev)"
    try:
        find_compiler()
    except BipedError:
        return "a C compiler (apt-get install gcc)"
    return None


def _simavr_header_elsewhere() -> bool:
    include = os.environ.get("SIMAVR_INCLUDE", "")
    return bool(include) and (Path(include) / "simavr" / "sim_avr.h").exists()


def _run(command: list[str]) -> str:
    try:
        done = subprocess.run(command, capture_output=True, text=True, check=False)
    except OSError as error:
        raise CFirmwareBuildError(command, f"cannot run {command[0]}: {error}") from error
    if done.returncode != 0:
        raise CFirmwareBuildError(command, done.stdout + done.stderr)
    return done.stdout


def build_harness(cache_dir: Path | None = None) -> Path:
    """Compile simavr_board.c against libsimavr, unless this version is built already.

    Args:
        cache_dir: Where the library goes (``$XDG_CACHE_HOME/biped`` when None).

    Returns:
        The shared library's path.

    Raises:
        AvrToolchainMissingError: libsimavr, its headers or a C compiler is missing.
        CFirmwareBuildError: The compiler failed.
    """
    missing = missing_toolchain()
    if missing is not None:
        raise AvrToolchainMissingError(missing)
    include = os.environ.get("SIMAVR_INCLUDE", "")
    flags = (*_HARNESS_FLAGS, *((f"-I{include}",) if include else ()))
    return build_shared_library(
        "libsimavr_board",
        SOURCE_DIR / "simavr_board.c",
        _HARNESS_SOURCES,
        flags,
        ("-lsimavr",),
        cache=cache_dir,
    )


@dataclass(frozen=True)
class AvrImage:
    """A built leg image and what its ELF says.

    Attributes:
        elf: The ELF file (what simavr loads; ``leg.hex`` is its flash part).
        map_file: The linker's map file.
        leg: The leg it is built for.
        text_bytes: Flash code and constants [bytes].
        data_bytes: Initialised RAM, also stored in flash [bytes].
        bss_bytes: Zeroed RAM [bytes].
        eeprom_bytes: EEPROM variables [bytes].
        bss_end: First RAM address after the static data.
        board_address: RAM address of the firmware's ``struct leg``.
        tx_frame_address: RAM address of the frame the USART is sending.
        diag_offset: Offset of ``diag`` in ``struct leg`` [bytes].
        counter_offset: Offset of ``counter`` in ``struct leg`` [bytes].
    """

    elf: Path
    map_file: Path
    leg: int
    text_bytes: int
    data_bytes: int
    bss_bytes: int
    eeprom_bytes: int
    bss_end: int
    board_address: int
    tx_frame_address: int
    diag_offset: int
    counter_offset: int

    @property
    def flash_bytes(self) -> int:
        """Flash used: code, constants and the initial values of data [bytes]."""
        return self.text_bytes + self.data_bytes

    @property
    def static_ram_bytes(self) -> int:
        """RAM used before the stack: data + bss [bytes]."""
        return self.data_bytes + self.bss_bytes


_PROBE = """#include <stddef.h>
#include "leg_core.h"
unsigned char sb_off_diag[offsetof(struct leg, diag)] = {1};
unsigned char sb_off_counter[offsetof(struct leg, counter)] = {1};
unsigned char sb_size_diag[sizeof(struct leg_diag)] = {1};
"""


def build_image(
    leg: int, baud: int = 9600, watchdog_ticks: int = 10, cache_dir: Path | None = None
) -> AvrImage:
    """Compile the leg image with avr-gcc (the Makefile's ``make avr`` flags), cached.

    Args:
        leg: The leg (:data:`biped.robots.planar6.protocol.LEG_IDS`).
        baud: Line rate in [bit/s].
        watchdog_ticks: The watchdog's periods (``WATCHDOG_TICKS``; 10 by default).
        cache_dir: Where the image goes (``$XDG_CACHE_HOME/biped`` when None).

    Raises:
        ValidationError: An unknown leg.
        AvrToolchainMissingError: avr-gcc is missing.
        CFirmwareBuildError: The compiler failed.
    """
    if leg not in LEG_IDS:
        raise ValidationError("leg", leg, f"one of {sorted(LEG_IDS)}")
    for tool in _AVR_TOOLS:
        if shutil.which(tool) is None:
            raise AvrToolchainMissingError(f"{tool} (apt-get install gcc-avr binutils-avr)")
    flags = (
        "-std=gnu99",
        "-Os",
        "-Wall",
        "-Wextra",
        "-mmcu=atmega16",
        f"-DF_CPU={F_CPU_HZ}UL",
        f"-DBAUD={int(baud)}UL",
        "-ffunction-sections",
        "-fdata-sections",
        f"-DLEG_ID={leg}",
        f"-DWATCHDOG_TICKS={int(watchdog_ticks)}u",
    )
    directory = (
        cache_dir or biped_cache()
    ) / f"avr-{source_digest(flags, SOURCE_DIR, _IMAGE_SOURCES)}"
    elf = directory / "leg.elf"
    if not elf.exists():
        directory.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=directory.parent, prefix=".avr-") as scratch:
            out = Path(scratch)
            _run(
                [
                    "avr-gcc",
                    *flags,
                    "-mmcu=atmega16",
                    "-Wl,--gc-sections",
                    f"-Wl,-Map={out / 'leg.map'}",
                    "-o",
                    str(out / "leg.elf"),
                    str(SOURCE_DIR / "avr_atmega16.c"),
                    str(SOURCE_DIR / "leg_core.c"),
                ]
            )
            (out / "probe.c").write_text(_PROBE)
            _run(
                [
                    "avr-gcc",
                    "-mmcu=atmega16",
                    f"-I{SOURCE_DIR}",
                    "-c",
                    "-o",
                    str(out / "probe.o"),
                    str(out / "probe.c"),
                ]
            )
            built = Path(scratch + ".done")
            os.replace(out, built)
            try:
                os.replace(built, directory)
            except OSError:  # another process built it meanwhile
                shutil.rmtree(built, ignore_errors=True)
    return _read_image(directory, leg)


def _read_image(directory: Path, leg: int) -> AvrImage:
    elf = directory / "leg.elf"
    sizes: dict[str, int] = {}
    for line in _run(["avr-size", "-A", str(elf)]).splitlines():
        fields = line.split()
        if len(fields) >= 2 and fields[0].startswith(".") and fields[1].isdigit():
            sizes[fields[0]] = int(fields[1])
    symbols: dict[str, int] = {}
    for line in _run(["avr-nm", str(elf)]).splitlines():
        fields = line.split()
        if len(fields) == 3:
            symbols[fields[2]] = int(fields[0], 16)
    probe: dict[str, int] = {}
    for line in _run(["avr-nm", "-S", str(directory / "probe.o")]).splitlines():
        match = re.match(r"[0-9a-f]+ ([0-9a-f]+) \w (sb_\w+)", line)
        if match:
            probe[match.group(2)] = int(match.group(1), 16)
    if probe.get("sb_size_diag") != 24 * 4:
        raise CFirmwareBuildError(["avr-nm", "probe.o"], "struct leg_diag is not 24 uint32")
    return AvrImage(
        elf=elf,
        map_file=directory / "leg.map",
        leg=leg,
        text_bytes=sizes.get(".text", 0),
        data_bytes=sizes.get(".data", 0),
        bss_bytes=sizes.get(".bss", 0),
        eeprom_bytes=sizes.get(".eeprom", 0),
        bss_end=symbols["__bss_end"] & 0xFFFF,
        board_address=symbols["board"] & 0xFFFF,
        tx_frame_address=symbols["tx_frame"] & 0xFFFF,
        diag_offset=probe["sb_off_diag"],
        counter_offset=probe["sb_off_counter"],
    )


class AvrStats(ctypes.Structure):
    """``struct sb_stats`` of simavr_board.c: what the chip measured since its power-up.

    Cycles are at :data:`F_CPU_HZ`.
    """

    _fields_ = [
        ("cycle", ctypes.c_uint64),
        ("reset_cycle", ctypes.c_uint64),
        ("first_sei", ctypes.c_uint64),
        ("first_tick", ctypes.c_uint64),
        ("first_tx", ctypes.c_uint64),
        ("last_tick", ctypes.c_uint64),
        ("ticks", ctypes.c_uint64),
        ("work_sum", ctypes.c_uint64),
        ("work_max", ctypes.c_uint64),
        ("cli_max", ctypes.c_uint64),
        ("rx_latency_max", ctypes.c_uint64),
        ("rx_bytes", ctypes.c_uint64),
        ("sp_min", ctypes.c_uint16),
        ("ubrrl", ctypes.c_uint8),
        ("stack_painted_low", ctypes.c_uint16),
        ("state", ctypes.c_uint8),
    ]


@functools.cache
def _load_harness() -> ctypes.PyDLL:
    lib = ctypes.PyDLL(str(build_harness()))
    handle, u8, u16, u64 = ctypes.c_void_p, ctypes.c_uint8, ctypes.c_uint16, ctypes.c_uint64
    buf = ctypes.POINTER(ctypes.c_uint8)
    prototypes: dict[str, tuple[object, list[object]]] = {
        "sb_new": (handle, [ctypes.c_char_p, ctypes.c_uint32, u16]),
        "sb_reset": (None, [handle]),
        "sb_free": (None, [handle]),
        "sb_cycle": (u64, [handle]),
        "sb_byte": (ctypes.c_int, [handle, u64, u8, u64]),
        "sb_pin": (ctypes.c_int, [handle, u64, u8, u8, u8]),
        "sb_run": (ctypes.c_int, [handle, u64, ctypes.c_int, u64]),
        "sb_take_tx": (ctypes.c_size_t, [handle, buf, ctypes.POINTER(u64), buf, ctypes.c_size_t]),
        "sb_set_snapshot": (ctypes.c_int, [handle, u16, u16]),
        "sb_drive": (ctypes.c_int, [handle, u8, u8]),
        "sb_outputs": (None, [handle, buf]),
        "sb_eeprom": (ctypes.c_int, [handle, u16, buf, u16, ctypes.c_int]),
        "sb_stats": (None, [handle, ctypes.POINTER(AvrStats)]),
        "sb_peek": (None, [handle, u16, buf, u16]),
        "sb_stats_size": (ctypes.c_size_t, []),
        "sb_set_byte_cycles": (None, [handle, u64]),
    }
    set_prototypes(lib, prototypes)
    if lib.sb_stats_size() != ctypes.sizeof(AvrStats):
        raise CFirmwareBuildError(["sb_stats_size"], "struct sb_stats does not match AvrStats")
    return lib


class AvrLegFirmware(BoardShell):
    """One leg's board running the AVR image on simavr: the interface of LegFirmware.

    Sample it once every ``period_s`` on the emulator's clock, as the other boards.

    Args:
        name: The board, for messages (e.g. ``"left-leg controller"``).
        baud: Line rate in [bit/s] (the image is built for it).
        watchdog_s: Brake after this long without a fresh command in [s].
        boot_s: Silent time after a reset in [s] (the fuses' start-up delay).
        period_s: Control period in [s]: the image's tick is 10 ms.
        leg: Its leg id (:data:`biped.robots.planar6.protocol.LEG_IDS`).

    Raises:
        ValidationError: A time is out of range, or the period is not the image's 10 ms.
        AvrToolchainMissingError: avr-gcc or libsimavr is missing.
        CFirmwareBuildError: A build failed, or simavr cannot load the image.
    """

    def __init__(
        self,
        name: str,
        baud: float,
        watchdog_s: float = 0.1,
        boot_s: float = 0.065,
        period_s: float = 0.01,
        *,
        leg: int,
    ) -> None:
        self._board: int | None = None
        self._eeprom_start = 0
        super().__init__(name, baud, watchdog_s, boot_s)
        if leg not in LEG_IDS:
            raise ValidationError("leg", leg, f"one of {sorted(LEG_IDS)}")
        if not math.isclose(period_s, 0.01, rel_tol=1e-9):
            raise ValidationError("period_s", period_s, "0.01 s (the image's Timer0 tick)")
        if not math.isclose(baud, round(baud)) or round(baud) <= 0:
            raise ValidationError("baud", baud, "a whole rate > 0 bit/s")
        ticks = math.floor(watchdog_s / period_s + 1e-9)
        if not 1 <= ticks < 65535:
            raise ValidationError("watchdog_s", watchdog_s, "1 to 65534 periods")
        self.leg = leg
        self.period_s = float(period_s)
        self.image = build_image(leg, round(baud), ticks)
        self._lib = _load_harness()
        board = self._lib.sb_new(str(self.image.elf).encode(), F_CPU_HZ, self.image.bss_end)
        if not board:
            raise CFirmwareBuildError(["sb_new", str(self.image.elf)], "simavr cannot load it")
        self._board = board
        self._write_eeprom(self._eeprom_start)
        self.pwm = PWMModule()
        self._period_cycles = round(self.period_s * F_CPU_HZ)
        self._byte_cycles = round(10 * F_CPU_HZ / round(baud))
        self._lib.sb_set_byte_cycles(board, self._byte_cycles)
        self._lib.sb_set_snapshot(board, self.image.tx_frame_address, UP_FRAME_BYTES)
        # The encoders drive channel A (PB2, PD2, PD3) and B (PA0-PA2).
        for port, mask in ((0, 0x07), (1, 0x04), (3, 0x0C)):
            self._lib.sb_drive(board, port, mask)
        self._origin_s = 0.0
        self._edges_from = 0
        self._pulses = np.zeros(3, dtype=np.int64)
        self._tx_free_s = -math.inf
        self._promised = bytearray()  # bytes of the current frame the USART has still to send
        self._resets = 0
        self._braked_until_command: int | None = None
        self._before = FirmwareCounters()

    def __del__(self) -> None:
        board = getattr(self, "_board", None)
        if board:
            self._lib.sb_free(board)
            self._board = None

    # The EEPROM: the block the next power-up starts at (a uint16 at address 0).
    @property
    def eeprom_block(self) -> int:
        """The block the next power-up starts at, as the chip's EEPROM holds it."""
        if self._board is None:
            return self._eeprom_start
        raw = (ctypes.c_uint8 * 2)()
        self._lib.sb_eeprom(self._board, 0, raw, 2, 0)
        block = raw[0] | raw[1] << 8
        return 0 if block == 0xFFFF else block

    @eeprom_block.setter
    def eeprom_block(self, block: int) -> None:
        self._eeprom_start = int(block) % 65536
        if self._board is not None:
            self._write_eeprom(self._eeprom_start)

    def _write_eeprom(self, block: int) -> None:
        raw = (ctypes.c_uint8 * 2)(block & 0xFF, block >> 8)
        self._lib.sb_eeprom(self._board, 0, raw, 2, 1)

    def _peek(self, address: int, n: int) -> bytes:
        raw = (ctypes.c_uint8 * n)()
        self._lib.sb_peek(self._board, address, raw, n)
        return bytes(raw)

    def stats(self) -> AvrStats:
        """What the chip measured since its last power-up (:class:`AvrStats`)."""
        out = AvrStats()
        self._lib.sb_stats(self._board, ctypes.byref(out))
        return out

    @property
    def counters(self) -> FirmwareCounters:
        """What the board has seen over all its power-ups (read from the chip's RAM)."""
        raw = self._peek(self.image.board_address + self.image.diag_offset, 96)
        words = np.frombuffer(raw, dtype="<u4").astype(int)
        before = self._before
        delays = dict(before.delay_periods)
        for age in range(_SEQ_MODULO):
            if words[5 + age]:
                delays[age] = delays.get(age, 0) + int(words[5 + age])
        return FirmwareCounters(
            commands=before.commands + int(words[0]),
            bad_crc=before.bad_crc + int(words[1]),
            sync_lost=before.sync_lost + int(words[2]),
            missed_periods=before.missed_periods + int(words[3]),
            watchdog_trips=before.watchdog_trips + int(words[4]),
            resets=self._resets,
            delay_periods=delays,
            stale=before.stale + int(words[21]),
            stops=before.stops + int(words[22]),
            requests=before.requests + int(words[23]),
        )

    def frame_number(self) -> int:
        """Full number of the next up frame (the firmware's counter, read from RAM)."""
        raw = self._peek(self.image.board_address + self.image.counter_offset, 4)
        return int.from_bytes(raw, "little")

    def brake(self) -> None:
        """The bridges braked at 50 % until the chip latches its next fresh command, as the
        other boards' PWM stop (a board in reset: its pins float, the pull-ups brake)."""
        self.pwm.stop()
        self._braked_until_command = self.counters.commands if self._board is not None else 0

    def _cycle(self, t_s: float) -> int:
        return max(0, round((t_s - self._origin_s) * F_CPU_HZ))

    def power_up(self, pulses: NDArray[np.int64], now_s: float) -> None:
        """The chip's reset: it boots from its reset vector up to its first tick.

        Args:
            pulses: Plant pulse counts of the board's three motors, shape (3,).
            now_s: Time of the power-up in [s].

        Raises:
            CFirmwareBuildError: The chip does not reach its first tick within 0.5 s.
        """
        if self._ever_powered:
            self._resets += 1
            self._before = self.counters
        self._ever_powered = True
        self._powered = True
        lib, board = self._lib, self._board
        lib.sb_reset(board)
        for j in range(3):  # the encoders' lines start low
            lib.sb_pin(board, 0, *_CHANNEL_A[j], 0)
            lib.sb_pin(board, 0, 0, _CHANNEL_B[j], 0)
        self.pwm.stop()
        reset_cycle = int(lib.sb_cycle(board))
        while self.stats().first_tick == 0:
            cycle = int(lib.sb_cycle(board)) - reset_cycle
            state = lib.sb_run(board, reset_cycle + cycle + 1000, 0, 0)
            if cycle > F_CPU_HZ // 2 or state in (_STATE_DONE, _STATE_CRASHED):
                raise CFirmwareBuildError(
                    ["simavr", str(self.image.elf)],
                    f"no Timer0 tick within {cycle / F_CPU_HZ:.3f} s of reset (cpu state {state})",
                )
        first_tick = self.stats().first_tick
        periods = math.ceil((first_tick - reset_cycle) / self._period_cycles - 1e-9)
        self._origin_s = (
            now_s + periods * self.period_s + TICK_AFTER_SAMPLE_S - first_tick / F_CPU_HZ
        )
        self._edges_from = int(lib.sb_cycle(board))
        self._pulses = np.asarray(pulses, dtype=np.int64).copy()
        self._arriving.clear()
        self._tx_free_s = -math.inf
        self._promised = bytearray()
        self._braked_until_command = None

    def _feed_bytes(self, now_s: float) -> None:
        """Bytes whose first bit is on the wire by ``now_s`` + :data:`_COMMIT_AHEAD_S` go to
        the chip's receiver (the chip runs up to that far past a sample, and a byte handed
        to simavr's USART after its start would come late, and the bytes queued behind it)."""
        byte_s = self.rx_wire.byte_time_s()
        now_s += _COMMIT_AHEAD_S
        while self._arriving:
            when, data = self._arriving[0]
            n = len(data)
            starts = [when - (n - i) * byte_s for i in range(n)]
            sent = sum(1 for s in starts if s <= now_s + 1e-12)
            for i in range(sent):
                end = when - (n - 1 - i) * byte_s
                self._lib.sb_byte(self._board, self._cycle(end), data[i], self._byte_cycles)
            if sent < n:
                self._arriving[0] = (when, data[sent:])
                break
            self._arriving.popleft()

    def _feed_edges(self, pulses: NDArray[np.int64], to_cycle: int) -> None:
        """This period's pulses of each motor as channel-A edges, spread over the period."""
        now = np.asarray(pulses, dtype=np.int64)
        delta = now - self._pulses
        self._pulses = now.copy()
        start = max(self._edges_from, int(self._lib.sb_cycle(self._board)))
        for j in range(3):
            n = abs(int(delta[j]))
            if n == 0:
                continue
            # At least _EDGE_CYCLES between two edges of a motor (a counter interrupt takes
            # about 50 cycles), the three motors' edges staggered by a third of the spacing;
            # pulses made while the chip was ahead (its boot) come as soon as it can take them.
            span = max(to_cycle - start, _EDGE_CYCLES * n)
            port_a, pin_a = _CHANNEL_A[j]
            # Channel B low counts up (docs/firmware.md), set before the first edge.
            self._lib.sb_pin(self._board, start, 0, _CHANNEL_B[j], 1 if delta[j] < 0 else 0)
            for k in range(n):
                rise = start + (6 * k + 1 + 2 * j) * span // (6 * n)
                self._lib.sb_pin(self._board, rise, port_a, pin_a, 1)
                self._lib.sb_pin(self._board, rise + span // (6 * n), port_a, pin_a, 0)
            self._edges_from = max(self._edges_from, start + span)

    def sample(self, pulses: NDArray[np.int64], now_s: float) -> tuple[bytes, float] | None:
        """One period of the chip: up to its tick, the tick's work and its up frame.

        Args:
            pulses: Plant pulse counts of the board's three motors, shape (3,).
            now_s: Time of the sample in [s].

        Returns:
            The bytes the USART sent and when the last one reaches the PC [s]; None while
            the board boots or sent nothing.

        Raises:
            CFirmwareBuildError: The chip stopped (simavr's crash or done state).
        """
        if self._booting(pulses, now_s):
            return None
        lib, board = self._lib, self._board
        sample_cycle = self._cycle(now_s)
        self._feed_bytes(now_s)
        self._feed_edges(pulses, sample_cycle)
        tick_cycle = self._cycle(now_s + TICK_AFTER_SAMPLE_S)
        # Up to the tick and through its work (the chip sleeps again): the frame is built
        # and its first byte is in UDR; the rest follows during the next period.
        state = lib.sb_run(
            board, tick_cycle + _TICK_GRACE_CYCLES, 1, sample_cycle + self._period_cycles // 2
        )
        if state in (_STATE_DONE, _STATE_CRASHED):
            raise CFirmwareBuildError(["simavr", str(self.image.elf)], f"cpu state {state}")
        out = (ctypes.c_uint8 * 5)()
        lib.sb_outputs(board, out)
        porta, ddra = out[3], out[4]
        brake = 0
        for j, pin in enumerate(_BRAKE_PINS):
            if not (ddra >> pin) & 1 or (porta >> pin) & 1:  # an input is pulled up: braked
                brake |= 1 << j
        held = self._braked_until_command
        if held is not None and self.counters.commands == held:
            self.pwm.stop()  # braked from outside, and no fresh command since
        else:
            self._braked_until_command = None
            self.pwm.levels = (out[0], out[1], out[2])
            self.pwm.brake = brake
        self._edges_from = max(self._edges_from, int(lib.sb_cycle(board)))
        return self._sent()

    def _sent(self) -> tuple[bytes, float] | None:
        """The up frame whose first byte the USART wrote in this run, and its arrival [s].

        The frame is the chip's transmit buffer as it was when its first byte went to UDR,
        so that the PC gets it at its wire time; the bytes the USART then sends are checked
        against it.
        """
        sent = (ctypes.c_uint8 * 256)()
        cycles = (ctypes.c_uint64 * 256)()
        snaps = (ctypes.c_uint8 * (256 * _SNAP_BYTES))()
        n = int(self._lib.sb_take_tx(self._board, sent, cycles, snaps, 256))
        frame: tuple[bytes, float] | None = None
        byte_s = self.tx_wire.byte_time_s()
        for i in range(n):
            if not self._promised:  # a new frame starts
                size = UP_FRAME_BYTES
                raw = bytes(snaps[i * _SNAP_BYTES : i * _SNAP_BYTES + size])
                start_s = max(self._origin_s + cycles[i] / F_CPU_HZ, self._tx_free_s)
                self._tx_free_s = start_s + size * byte_s
                self._promised = bytearray(raw)
                frame = (raw, self._tx_free_s)
            if sent[i] != self._promised[0]:
                raise CFirmwareBuildError(
                    ["simavr", str(self.image.elf)],
                    f"the USART sent 0x{sent[i]:02x} where the frame holds "
                    f"0x{self._promised[0]:02x}",
                )
            del self._promised[0]
        return frame
