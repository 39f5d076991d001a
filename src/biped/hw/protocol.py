"""planar6's serial frames between the PC and each leg's ATmega16 (seed 000, §2.2-2.3).

One RS-232 link per leg, 9600 bit/s 8N1 (seed 000, §2.2.3), so each direction carries
960 bytes/s: 9.6 bytes per 10 ms control period. Both frames fit that budget (docs/protocol.md
gives the full layout and the reasons):

=====================  ==========================================  ======  ===========
direction              layout                                      bytes   at 9600
=====================  ==========================================  ======  ===========
up (leg → PC)          sync 0xA5, seq|status, 3 × int16 count, CRC  9       9.375 ms
down (PC → leg)        sync 0x5A, seq|brake, 3 × uint8 duty, CRC    6       6.250 ms
=====================  ==========================================  ======  ===========

- Counts are the firmware's 16-bit counter registers, little-endian (the AVR's byte order),
  two's complement: ±32767 counts is ±1241° at a knee (500 pulses × 19.5), far beyond any
  joint range, so they never wrap in a walk.
- Duties are the 8-bit timer compare values (``motors.toml`` [h_bridge] pwm_bits = 8); the
  duty is ``value / 255``. 50 % cannot be written exactly: the stop frame sends 128 (50.2 %)
  with the brake set, and the brake shorts the motor whatever the duty.
- The sequence number (4 bits) counts up frames modulo 16. Sixteen frames are 160 ms,
  longer than the PC's 100 ms link timeout, so a gap is never ambiguous before the link is
  declared lost. A down frame carries the sequence number of the up frame its duties were
  computed from, so the firmware can tell how many periods old a command is and which of
  its frames went unanswered.
- The CRC is CRC-8 with polynomial 0x2F (x⁸ + x⁵ + x³ + x² + x + 1), initial value 0xFF, over
  every byte before it, sync included. That polynomial keeps a Hamming distance of 4 up to
  119 data bits (Koopman and Chakravarty, 2004), so any 1-3 flipped bits and any burst of
  up to 8 bits (one corrupted byte) in a frame are always detected.
- Different sync bytes in the two directions: a looped-back line never passes for the
  other side.

:class:`FrameParser` reads a byte stream: in sync it expects a frame where the last one
ended; a bad CRC or a missing sync byte drops it into a hunt, one byte at a time, for the
next sync byte whose frame checks. It never raises and never returns a frame whose CRC
fails. After garbage it is back in sync on the first intact frame, unless a misaligned
window that straddles garbage and frame happens to pass the CRC (1 chance in 256 per
sync-valued byte in the garbage), which costs that first frame: it resynchronises within two
frames.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

from biped.errors import ValidationError

__all__ = [
    "DOWN_FRAME_BYTES",
    "DOWN_SYNC",
    "STATUS_BOOTED",
    "STATUS_LINK_ERROR",
    "STATUS_NO_COMMAND",
    "STATUS_WATCHDOG",
    "STOP_DUTY_LEVEL",
    "UP_FRAME_BYTES",
    "UP_SYNC",
    "DownFrame",
    "FrameParser",
    "ParserCounters",
    "UpFrame",
    "crc8",
    "down_parser",
    "duty_levels",
    "up_parser",
]

UP_SYNC = 0xA5
"""First byte of every leg → PC frame (1010 0101: alternating bits, easy on a scope)."""
DOWN_SYNC = 0x5A
"""First byte of every PC → leg frame (the complement of :data:`UP_SYNC`)."""
UP_FRAME_BYTES = 9
"""Length of a leg → PC frame [bytes]."""
DOWN_FRAME_BYTES = 6
"""Length of a PC → leg frame [bytes]."""
PWM_LEVELS = 255
"""Largest compare value of the 8-bit PWM timer: duty = value / 255."""
STOP_DUTY_LEVEL = 128
"""Compare value nearest 50 % (128 / 255 = 50.2 %), sent with the brake in a stop frame."""
SEQ_MODULO = 16
"""Sequence numbers count frames modulo this (4 bits)."""

STATUS_BOOTED = 0x1
"""Status bit: no valid command since power-up or reset (the counters restarted at zero)."""
STATUS_WATCHDOG = 0x2
"""Status bit: the watchdog has braked the motors (no command for the watchdog time)."""
STATUS_LINK_ERROR = 0x4
"""Status bit: a PC → leg frame failed its CRC or lost sync since the last up frame."""
STATUS_NO_COMMAND = 0x8
"""Status bit: no new PC → leg frame arrived during the last control period."""

_COUNT_MIN, _COUNT_MAX = -32768, 32767


def _crc8_table(polynomial: int) -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ polynomial) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return tuple(table)


_CRC8_TABLE = _crc8_table(0x2F)


def crc8(data: bytes | bytearray | memoryview, initial: int = 0xFF) -> int:
    """CRC-8, polynomial 0x2F, MSB first, no reflection, no final XOR.

    Args:
        data: The bytes.
        initial: Register value before the first byte (0xFF so leading zeros count).
    """
    crc = initial
    table = _CRC8_TABLE
    for byte in data:
        crc = table[crc ^ byte]
    return crc


def _seq(seq: int) -> int:
    if isinstance(seq, bool) or not 0 <= seq < SEQ_MODULO:
        raise ValidationError("seq", seq, f"an integer in [0, {SEQ_MODULO - 1}]")
    return seq


@dataclass(frozen=True)
class UpFrame:
    """Leg → PC: the three encoder counts the counter module holds, and the status.

    Attributes:
        seq: Sequence number, 0-15.
        status: Status bits (``STATUS_*``), 0-15.
        counts: Counter registers of motors 1, 2, 3 (INT2, INT0, INT1 of seed 000 §2.2.2),
            each in [-32768, 32767].
    """

    seq: int
    status: int
    counts: tuple[int, int, int]

    def __post_init__(self) -> None:
        _seq(self.seq)
        if isinstance(self.status, bool) or not 0 <= self.status < 16:
            raise ValidationError("status", self.status, "4 status bits, 0-15")
        if len(self.counts) != 3 or not all(_COUNT_MIN <= c <= _COUNT_MAX for c in self.counts):
            raise ValidationError("counts", self.counts, "three 16-bit signed counts")

    def encode(self) -> bytes:
        """The 9 bytes on the line."""
        body = struct.pack("<BB3h", UP_SYNC, (self.seq << 4) | self.status, *self.counts)
        return body + bytes((crc8(body),))

    @classmethod
    def decode(cls, frame: bytes) -> UpFrame:
        """Fields of a frame whose sync and CRC have been checked.

        Args:
            frame: The 9 bytes.
        """
        _, head, c1, c2, c3 = struct.unpack_from("<BB3h", frame)
        return cls(head >> 4, head & 0xF, (c1, c2, c3))


@dataclass(frozen=True)
class DownFrame:
    """PC → leg: three PWM compare values and the brake inputs.

    Attributes:
        seq: Sequence number, 0-15.
        brake: Brake inputs of motors 1, 2, 3 as bits 0, 1, 2 (0-7).
        levels: Compare values of motors 1, 2, 3 (OCR1B, OCR1A, OCR2), each 0-255.
    """

    seq: int
    brake: int
    levels: tuple[int, int, int]

    def __post_init__(self) -> None:
        _seq(self.seq)
        if isinstance(self.brake, bool) or not 0 <= self.brake < 8:
            raise ValidationError("brake", self.brake, "3 brake bits, 0-7")
        if len(self.levels) != 3 or not all(0 <= v <= PWM_LEVELS for v in self.levels):
            raise ValidationError("levels", self.levels, "three compare values in [0, 255]")

    @classmethod
    def stop(cls, seq: int) -> DownFrame:
        """Duties to 50 % and every brake on: the frame of a clean stop.

        Args:
            seq: Sequence number.
        """
        return cls(seq, 0b111, (STOP_DUTY_LEVEL,) * 3)

    @property
    def duties(self) -> tuple[float, float, float]:
        """Duty cycles as fractions in [0, 1]."""
        a, b, c = (v / PWM_LEVELS for v in self.levels)
        return (a, b, c)

    def encode(self) -> bytes:
        """The 6 bytes on the line."""
        body = struct.pack("<BB3B", DOWN_SYNC, (self.seq << 4) | self.brake, *self.levels)
        return body + bytes((crc8(body),))

    @classmethod
    def decode(cls, frame: bytes) -> DownFrame:
        """Fields of a frame whose sync and CRC have been checked.

        Args:
            frame: The 6 bytes.
        """
        _, head, a, b, c = struct.unpack_from("<BB3B", frame)
        return cls(head >> 4, head & 0x7, (a, b, c))


def duty_levels(duties: tuple[float, ...] | list[float]) -> tuple[int, int, int]:
    """Compare values of three duty fractions, rounded and saturated to [0, 255].

    Args:
        duties: Three duty cycles as fractions (values outside [0, 1] saturate).
    """
    a, b, c = (min(PWM_LEVELS, max(0, round(d * PWM_LEVELS))) for d in duties)
    return (a, b, c)


F = TypeVar("F")


@dataclass
class ParserCounters:
    """What a parser has seen so far.

    Attributes:
        frames: Frames accepted.
        bad_crc: Frames that started where one was expected, with the sync byte, but failed
            the CRC (corrupted in transit).
        sync_lost: Times the byte where a frame was expected was not a sync byte.
        bytes_skipped: Bytes discarded while hunting for a frame.
    """

    frames: int = 0
    bad_crc: int = 0
    sync_lost: int = 0
    bytes_skipped: int = 0


class FrameParser(Generic[F]):
    """Streaming parser of fixed-length frames ``sync … CRC-8``.

    Args:
        sync: The sync byte.
        length: Frame length in [bytes], sync and CRC included (>= 3).
        decode: Builds the frame from its checked bytes.
    """

    def __init__(self, sync: int, length: int, decode: Callable[[bytes], F]) -> None:
        if length < 3:
            raise ValidationError("length", length, "a frame of >= 3 bytes")
        self.sync = sync
        self.length = length
        self._decode = decode
        self._buffer = bytearray()
        self.in_sync = False
        self.counters = ParserCounters()

    def feed(self, data: bytes) -> list[F]:
        """Add bytes; return every frame completed by them, oldest first. Never raises.

        Args:
            data: Bytes as they came off the line, any length.
        """
        buffer = self._buffer
        buffer += data
        frames: list[F] = []
        n = self.length
        start = 0
        counters = self.counters
        while len(buffer) - start >= n:
            if buffer[start] != self.sync:
                if self.in_sync:
                    counters.sync_lost += 1
                    self.in_sync = False
                found = buffer.find(self.sync, start + 1)
                stop = len(buffer) if found < 0 else found
                counters.bytes_skipped += stop - start
                start = stop
                continue
            candidate = bytes(buffer[start : start + n])
            if crc8(candidate[:-1]) == candidate[-1]:
                try:
                    frames.append(self._decode(candidate))
                except (ValueError, struct.error):
                    # Unreachable for the frames here (every bit pattern decodes); a
                    # custom decoder that refuses a field is treated like a bad CRC.
                    pass
                else:
                    counters.frames += 1
                    self.in_sync = True
                    start += n
                    continue
            if self.in_sync:
                counters.bad_crc += 1
                self.in_sync = False
            counters.bytes_skipped += 1
            start += 1
        del buffer[:start]
        return frames


def up_parser() -> FrameParser[UpFrame]:
    """A parser of leg → PC frames (the PC's side)."""
    return FrameParser(UP_SYNC, UP_FRAME_BYTES, UpFrame.decode)


def down_parser() -> FrameParser[DownFrame]:
    """A parser of PC → leg frames (the firmware's side)."""
    return FrameParser(DOWN_SYNC, DOWN_FRAME_BYTES, DownFrame.decode)
