"""The C firmware of a planar6 leg board (``firmware_c/``), run on the PC through ctypes.

``firmware_c/leg_core.c`` is the portable core of the board program that
``firmware_c/avr_atmega16.c`` puts on an ATmega16 (docs/firmware.md): parser, CRC, up
frames, counters, PWM latch and watchdog. :func:`build_library` compiles it for this machine
with the system C compiler and :class:`CLegFirmware` wraps it behind the interface of
:class:`biped.robots.planar6.firmware.LegFirmware`, so the emulator can run either and the tests can
compare them byte for byte.

What stays in Python is what is not firmware: the wire time of each byte
(:class:`biped.hw.transport.WireClock`), the silent boot after a reset, and the plant's
encoder pulses, which reach the C counters as the edges counted since the last period.

The C core counts whole periods where :class:`~biped.robots.planar6.firmware.LegFirmware` compares
times: its watchdog trips after more than ``floor(watchdog_s / period_s)`` periods without a
command, which is the Python rule in exact arithmetic. The two agree whenever
``watchdog_s`` is not a whole number of periods, or the times are exact in binary; when it
is, the Python board's float subtraction may land either side of the boundary.

The library is built once per source version: the cache directory
(``$XDG_CACHE_HOME/biped``, else ``~/.cache/biped``) holds one file per hash of the sources,
compiler and flags, written under a temporary name and renamed into place, so concurrent
builds never load a half-written file.
"""

from __future__ import annotations

import ctypes
import functools
import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.hw.c_build import (
    CFirmwareBuildError,
    CompilerNotFoundError,
    build_shared_library,
    find_compiler,
    set_prototypes,
)
from biped.robots.planar6.firmware import BoardShell, FirmwareCounters, PWMModule
from biped.robots.planar6.protocol import LEG_IDS, UP_FRAME_BYTES

__all__ = [
    "SOURCE_DIR",
    "CFirmwareBuildError",
    "CLegFirmware",
    "CompilerNotFoundError",
    "build_library",
    "crc8",
    "crc16",
    "find_compiler",
    "load_library",
]

Array = NDArray[np.float64]

SOURCE_DIR = Path(__file__).parent / "firmware_c"
"""The firmware's C sources (leg_core.c/.h, avr_atmega16.c, Makefile)."""

_SOURCES = ("leg_core.c", "leg_core.h")
_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-fPIC", "-shared")
_LIBRARY = "libleg_core"
_SEQ_MODULO = 16


class _Diag(ctypes.Structure):
    """``struct leg_diag`` of leg_core.h."""

    _fields_ = [
        ("commands", ctypes.c_uint32),
        ("bad_crc", ctypes.c_uint32),
        ("sync_lost", ctypes.c_uint32),
        ("missed_periods", ctypes.c_uint32),
        ("watchdog_trips", ctypes.c_uint32),
        ("delay_periods", ctypes.c_uint32 * _SEQ_MODULO),
        ("stale", ctypes.c_uint32),
        ("stops", ctypes.c_uint32),
        ("requests", ctypes.c_uint32),
    ]


def build_library(cache_dir: Path | None = None, compiler: str | None = None) -> Path:
    """Compile leg_core.c into a shared library, unless this version is built already.

    Args:
        cache_dir: Where the library goes; ``$XDG_CACHE_HOME/biped`` (else
            ``~/.cache/biped``) when None.
        compiler: The C compiler; :func:`find_compiler`'s when None.

    Returns:
        The library's path, named after a hash of the sources, compiler and flags.

    Raises:
        CompilerNotFoundError: No compiler is installed.
        CFirmwareBuildError: The compiler failed, or the cache directory is not writable.
    """
    return build_shared_library(
        _LIBRARY, SOURCE_DIR / "leg_core.c", _SOURCES, _FLAGS, cache=cache_dir, compiler=compiler
    )


@functools.cache
def load_library() -> ctypes.PyDLL:
    """The firmware core, built if needed (:func:`build_library`), with its prototypes."""
    # PyDLL keeps the GIL during each call: the calls take microseconds, and a thread that
    # reads the outputs never sees the emulator's thread halfway through a period.
    lib = ctypes.PyDLL(str(build_library()))
    state = ctypes.c_void_p
    u8, u16 = ctypes.c_uint8, ctypes.c_uint16
    prototypes: dict[str, tuple[object, list[object]]] = {
        "leg_init": (None, [state, u16, u8, u16]),
        "leg_next_block": (u16, [state]),
        "leg_rx": (None, [state, ctypes.c_char_p, u16]),
        "leg_rx_byte": (None, [state, u8]),
        "leg_count_add": (None, [state, u8, u16]),
        "leg_tick": (None, [state, ctypes.c_char_p]),
        "leg_stop": (None, [state]),
        "leg_level": (u8, [state, u8]),
        "leg_brake": (u8, [state]),
        "leg_count": (ctypes.c_int16, [state, u8]),
        "leg_counter": (ctypes.c_uint32, [state]),
        "leg_diagnostics": (ctypes.POINTER(_Diag), [state]),
        "leg_crc8": (u8, [ctypes.c_char_p, u16, u8]),
        "leg_crc16": (u16, [ctypes.c_char_p, u16, u16]),
        "leg_state_size": (ctypes.c_size_t, []),
        "leg_diag_size": (ctypes.c_size_t, []),
    }
    set_prototypes(lib, prototypes)
    if lib.leg_diag_size() != ctypes.sizeof(_Diag):
        raise CFirmwareBuildError(["leg_diag_size"], "struct leg_diag does not match _Diag")
    return lib


def crc8(data: bytes, initial: int = 0xFF) -> int:
    """The C core's CRC-8 (to compare with :func:`biped.robots.planar6.protocol.crc8`).

    Args:
        data: The bytes (at most 65535).
        initial: Register value before the first byte.

    Raises:
        ValidationError: More than 65535 bytes, or an initial value outside 0-255.
    """
    if len(data) > 0xFFFF or not 0 <= initial <= 0xFF:
        raise ValidationError("data", (len(data), initial), "<= 65535 bytes, initial 0-255")
    return int(load_library().leg_crc8(bytes(data), len(data), initial))


def crc16(data: bytes, initial: int = 0xFFFF) -> int:
    """The C core's CRC-16/CCITT (to compare with :func:`biped.hw.crc.crc16`).

    Args:
        data: The bytes (at most 65535).
        initial: Register value before the first byte.

    Raises:
        ValidationError: More than 65535 bytes, or an initial value outside 0-65535.
    """
    if len(data) > 0xFFFF or not 0 <= initial <= 0xFFFF:
        raise ValidationError("data", (len(data), initial), "<= 65535 bytes, initial 0-65535")
    return int(load_library().leg_crc16(bytes(data), len(data), initial))


class _CPWM:
    """The C core's PWM module, read through: the interface of :class:`PWMModule`."""

    def __init__(self, lib: ctypes.PyDLL, state: ctypes.Array[ctypes.c_uint64]) -> None:
        self._lib = lib
        self._state = state

    @property
    def levels(self) -> tuple[int, int, int]:
        """Compare values, 0-255 (duty = level / 255)."""
        a, b, c = (int(self._lib.leg_level(self._state, j)) for j in range(3))
        return (a, b, c)

    @property
    def brake(self) -> int:
        """Brake bits of motors 1-3."""
        return int(self._lib.leg_brake(self._state))

    def stop(self) -> None:
        """Duties to 50 % and every brake on."""
        self._lib.leg_stop(self._state)

    def duties(self) -> Array:
        """Duty fractions the bridges see; exactly 0.5 (0 V) where braking, shape (3,)."""
        return PWMModule(self.levels, self.brake).duties()


class _CCounter:
    """The C core's counter module, fed the plant's pulses: the interface of CounterModule."""

    def __init__(self, lib: ctypes.PyDLL, state: ctypes.Array[ctypes.c_uint64]) -> None:
        self._lib = lib
        self._state = state
        self._pulses = np.zeros(3, dtype=np.int64)

    def zero(self, pulses: NDArray[np.int64]) -> None:
        """Clear the counters at the plant's current pulse counts.

        Args:
            pulses: Pulses counted since the plant's reference, shape (3,).
        """
        for j in range(3):
            count = int(self._lib.leg_count(self._state, j))
            self._lib.leg_count_add(self._state, j, -count % 65536)
        self._pulses = np.asarray(pulses, dtype=np.int64).copy()

    def registers(self, pulses: NDArray[np.int64]) -> tuple[int, int, int]:
        """Count the edges since the last reading, then read the three registers.

        Args:
            pulses: Pulses counted since the plant's reference, shape (3,).
        """
        now = np.asarray(pulses, dtype=np.int64)
        for j, delta in enumerate(now - self._pulses):
            if delta:
                self._lib.leg_count_add(self._state, j, int(delta) % 65536)
        self._pulses = now.copy()
        a, b, c = (int(self._lib.leg_count(self._state, j)) for j in range(3))
        return (a, b, c)


class CLegFirmware(BoardShell):
    """One leg's board running the C core: the interface of :class:`LegFirmware`.

    Sample it once every ``period_s``, at the start of each control period, as the
    emulator does; the C core counts periods, not seconds.

    Args:
        name: The board, for messages (e.g. ``"left-leg controller"``).
        baud: Line rate in [bit/s].
        watchdog_s: Brake after this long without a valid command in [s].
        boot_s: Silent time after a reset in [s].
        period_s: Control period in [s] (seed 000: 10 ms).
        leg: Its leg id (:data:`biped.robots.planar6.protocol.LEG_IDS`).

    Raises:
        ValidationError: A time is out of range.
        CompilerNotFoundError: The core is not built yet and no C compiler is installed.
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
        super().__init__(name, baud, watchdog_s, boot_s)
        if leg not in LEG_IDS:
            raise ValidationError("leg", leg, f"one of {sorted(LEG_IDS)}")
        self.leg = leg
        if not (math.isfinite(period_s) and period_s > 0.0):
            raise ValidationError("period_s", period_s, "a period > 0 s")
        ticks = math.floor(watchdog_s / period_s + 1e-9)
        if ticks >= 65535:
            raise ValidationError("watchdog_s", watchdog_s, f"under {65535 * period_s:g} s")
        self.period_s = float(period_s)
        self.watchdog_ticks = ticks
        self._lib = load_library()
        words = (self._lib.leg_state_size() + 7) // 8
        self._state = (ctypes.c_uint64 * words)()  # 8-byte aligned
        self._lib.leg_init(self._state, ticks, leg, 0)
        self.counter = _CCounter(self._lib, self._state)
        self.pwm = _CPWM(self._lib, self._state)
        self._frame = ctypes.create_string_buffer(UP_FRAME_BYTES)
        self._resets = 0
        self._before = FirmwareCounters()  # the diagnostics of earlier power-ups

    @property
    def counters(self) -> FirmwareCounters:
        """What the board has seen over all its power-ups (the C core counts since its last)."""
        diag = self._lib.leg_diagnostics(self._state).contents
        before = self._before
        delays = dict(before.delay_periods)
        for age in range(_SEQ_MODULO):
            if diag.delay_periods[age]:
                delays[age] = delays.get(age, 0) + int(diag.delay_periods[age])
        return FirmwareCounters(
            commands=before.commands + int(diag.commands),
            bad_crc=before.bad_crc + int(diag.bad_crc),
            sync_lost=before.sync_lost + int(diag.sync_lost),
            missed_periods=before.missed_periods + int(diag.missed_periods),
            watchdog_trips=before.watchdog_trips + int(diag.watchdog_trips),
            resets=self._resets,
            delay_periods=delays,
            stale=before.stale + int(diag.stale),
            stops=before.stops + int(diag.stops),
            requests=before.requests + int(diag.requests),
        )

    def brake(self) -> None:
        """All three outputs braked at 50 % (the C core's PWM stop)."""
        self.pwm.stop()

    def power_up(self, pulses: NDArray[np.int64], now_s: float) -> None:
        """Initialisation module (``leg_init``): counters zeroed, PWM at 50 % braked.

        Args:
            pulses: Plant pulse counts of the board's three motors, shape (3,).
            now_s: Time in [s].
        """
        if self._ever_powered:
            self._resets += 1
            self._before = self.counters
        self._ever_powered = True
        self._powered = True
        block = self.eeprom_block % 65536
        self._lib.leg_init(self._state, self.watchdog_ticks, self.leg, block)
        self.eeprom_block = int(self._lib.leg_next_block(self._state))  # before any frame
        self.counter.zero(pulses)
        self._arriving.clear()

    def frame_number(self) -> int:
        """Full number of the next up frame."""
        return int(self._lib.leg_counter(self._state))

    def sample(self, pulses: NDArray[np.int64], now_s: float) -> tuple[bytes, float] | None:
        """One control period starts: the C core's ``leg_tick``.

        Args:
            pulses: Plant pulse counts of the board's three motors, shape (3,).
            now_s: Time of the period's start in [s].

        Returns:
            The up frame and when its last byte reaches the PC [s]; None while booting.
        """
        if self._booting(pulses, now_s):
            return None
        lib, state = self._lib, self._state
        for data in self._arrived(now_s):
            for start in range(0, len(data), 65535):
                chunk = data[start : start + 65535]
                lib.leg_rx(state, chunk, len(chunk))
        self.counter.registers(pulses)  # the edges of the last period reach the counters
        lib.leg_tick(state, self._frame)
        self.eeprom_block = int(lib.leg_next_block(state))  # the HAL's EEPROM write
        frame = self._frame.raw
        if self.tx_wire.busy(now_s):
            return None  # the USART is still sending the last frame: skip this one
        return frame, self.tx_wire.send(UP_FRAME_BYTES, now_s)
