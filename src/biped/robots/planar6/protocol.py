"""planar6's serial frames between the PC and each leg's ATmega16 (seed 000, §2.2-2.3).

One RS-232 link per leg, 9600 bit/s 8N1 (seed 000, §2.2.3), so each direction carries
960 bytes/s: 9.6 bytes per 10 ms control period. Protocol version 3 (docs/protocol.md gives
the full layout and the reasons):

=====================  ==========================================  ======  ===========
direction              layout                                      bytes   at 9600
=====================  ==========================================  ======  ===========
up (leg → PC)          sync 0xA5, seq|status, 3 × int16 count, CRC  9       9.375 ms
up, info frame         sync 0xA5, seq|0x3, leg, version, n, CRC     9       9.375 ms
down (PC → leg)        sync 0x5A, seq|flags, 3 × uint8 duty, CRC16  7       7.292 ms
=====================  ==========================================  ======  ===========

- Counts are the firmware's 16-bit counter registers, little-endian, two's complement.
- Duties are the 8-bit timer compare values; the duty is ``value / 255``.
- Each board numbers its up frames with a 32-bit frame number ``n`` that no boot repeats:
  its high 16 bits are a block number that the board keeps in EEPROM, so a power-up starts
  at a block no earlier boot has used (:data:`BLOCK_FRAMES` frames a block, 655.36 s at
  100 Hz; the board writes the next free block when it starts one, two blocks ahead, so a
  power loss mid-write never goes back). The frame carries the low 4 bits. A down frame
  answers one up frame: it carries that frame's low 4 bits, and its CRC-16 covers, besides
  its own bytes, the board's leg id and the other 28 bits, which are not sent: ``leg,
  sync, block (2 bytes), bits 12-15, bits 4-11, the five other bytes``, so that the low
  16 bits are one contiguous field. The board, which knows its own number, recomputes the
  answered frame's full number, and a command computed for any other frame fails its CRC:
  in the same block, the difference is a burst of at most 16 bits, which CRC-16/CCITT
  always detects; from another block (another boot, or the same boot more than a block
  earlier), the CRC lets it through with probability 2^-16. One meant for the other leg
  fails too (a different key byte). The board applies a command only when it answers one
  of its last :data:`MAX_COMMAND_AGE` frames.
- A command's line bytes never end in :data:`DOWN_SYNC`: where the CRC's high byte would
  be the sync byte, the PC sets bit 3 (:data:`DOWN_SPARE`, no meaning in a keyed frame),
  which changes the CRC's high byte. So a frame that lost its last byte and is read with
  the next frame's sync byte in its place differs from a frame that checks in exactly one
  byte, which the CRC always detects.
- Info frames (status :data:`STATUS_INFO`, a combination a count frame never has) say which
  leg and protocol the board is and its full frame number. A board sends one as its
  first frame after every power-up and one answering each request (a down frame with
  :data:`DOWN_REQUEST` set and key 0). Up frames have no hidden key: a key chosen by a field
  of the frame would let one corrupted byte change the key too and pass by chance.
- Down frames with key 0 and every brake set are stop frames: any board takes them, whatever
  their age (braking is always safe).
- Different sync bytes and lengths in the two directions, and CRCs of different widths and
  keys: a looped-back line never passes for the other side.

:class:`FrameParser` reads a byte stream: in sync it expects a frame where the last one
ended; a failed check or a missing sync byte drops it into a hunt, one byte at a time, for
the next sync byte whose frame checks *and* is followed by the next frame's sync byte (it
waits for that byte). It never raises and never returns a frame whose CRC fails.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass

from biped.errors import ValidationError
from biped.hw.crc import crc8, crc16
from biped.hw.framing import FrameParser, ParserCounters

__all__ = [
    "BLOCK_FRAMES",
    "COUNTER_MODULO",
    "DOWN_FRAME_BYTES",
    "DOWN_REQUEST",
    "DOWN_SPARE",
    "DOWN_SYNC",
    "FIRMWARE_VERSION",
    "LEG_IDS",
    "LEG_LEFT",
    "LEG_RIGHT",
    "MAX_COMMAND_AGE",
    "PROTOCOL_VERSION",
    "SEQ_MODULO",
    "STATUS_BOOTED",
    "STATUS_INFO",
    "STATUS_LINK_ERROR",
    "STATUS_NO_COMMAND",
    "STATUS_WATCHDOG",
    "STOP_DUTY_LEVEL",
    "UP_FRAME_BYTES",
    "UP_SYNC",
    "DownFrame",
    "FrameParser",
    "InfoFrame",
    "ParserCounters",
    "UpFrame",
    "block_of",
    "check_down",
    "check_up",
    "command_age",
    "crc8",
    "crc16",
    "down_parser",
    "duty_levels",
    "up_parser",
]

PROTOCOL_VERSION = 3
"""Version of these frames, sent in every info frame (1: the frames without keys or info;
2: 16-bit frame numbers that restart at 0 on every power-up)."""
FIRMWARE_VERSION = 3
"""Version of the leg-board program (Python and C alike; docs/firmware.md)."""
LEG_RIGHT = 1
"""Leg id of the right leg's board (motors r_ankle, r_knee, r_hip)."""
LEG_LEFT = 2
"""Leg id of the left leg's board (motors l_hip, l_knee, l_ankle)."""
LEG_IDS = {LEG_RIGHT: "right-leg controller", LEG_LEFT: "left-leg controller"}
"""Each leg id and the board's name."""
UP_SYNC = 0xA5
"""First byte of every leg → PC frame (1010 0101: alternating bits, easy on a scope)."""
DOWN_SYNC = 0x5A
"""First byte of every PC → leg frame (the complement of :data:`UP_SYNC`)."""
UP_FRAME_BYTES = 9
"""Length of a leg → PC frame [bytes]."""
DOWN_FRAME_BYTES = 7
"""Length of a PC → leg frame [bytes]."""
PWM_LEVELS = 255
"""Largest compare value of the 8-bit PWM timer: duty = value / 255."""
STOP_DUTY_LEVEL = 128
"""Compare value nearest 50 % (128 / 255 = 50.2 %), sent with the brake in a stop frame."""
SEQ_MODULO = 16
"""Up frames show their number modulo this (4 bits)."""
COUNTER_MODULO = 1 << 32
"""The boards' frame numbers wrap at this (32 bits: 497 days of running at 100 Hz)."""
BLOCK_FRAMES = 1 << 16
"""Frames of one block of frame numbers (655.36 s at 100 Hz): a power-up starts a new one."""
MAX_COMMAND_AGE = 3
"""Oldest command a board applies [periods]: it answers one of the board's last three frames.

The 9600-baud link itself takes 1.87 periods (up frame, phase guard, computing, down frame);
a bound of 2 would leave the PC and its serial adapter 1.3 ms, which a loaded PC (or a USB
adapter's latency timer) overruns: measured over ptys on a busy 2-core machine, in 40 of 109
periods the newest command came 3 periods old and was dropped. 3 periods leave 11.3 ms."""
DOWN_REQUEST = 0x8
"""Bit 3 of a down frame's second byte: in a key-0 frame, a request for an info frame."""
DOWN_SPARE = DOWN_REQUEST
"""Bit 3 in a keyed command: set only so that the frame's last byte is not the sync byte."""

STATUS_BOOTED = 0x1
"""Status bit: no valid command since power-up or reset (the counters restarted at zero)."""
STATUS_WATCHDOG = 0x2
"""Status bit: the watchdog has braked the motors (no fresh command for the watchdog time)."""
STATUS_LINK_ERROR = 0x4
"""Status bit: a PC → leg frame failed its check, lost sync or came stale since the last
up frame."""
STATUS_NO_COMMAND = 0x8
"""Status bit: no fresh PC → leg command arrived during the last control period."""
STATUS_INFO = STATUS_BOOTED | STATUS_WATCHDOG
"""Status nibble of an info frame: BOOTED and WATCHDOG are never set together otherwise (the
watchdog cannot trip before the first command)."""

_COUNT_MIN, _COUNT_MAX = -32768, 32767


def _down_crc(frame: bytes, leg: int, counter: int) -> int:
    """CRC-16 of a down frame: over leg, sync, the block, number bits 12-15 and 4-11, then
    bytes 1-4.

    Args:
        frame: At least the first five bytes of the frame.
        leg: The key: the board's leg id (0 for requests and stops).
        counter: Full number of the answered up frame (0 with key 0).
    """
    hidden = bytes(
        (
            leg,
            frame[0],
            (counter >> 24) & 0xFF,
            (counter >> 16) & 0xFF,
            (counter >> 12) & 0x0F,
            (counter >> 4) & 0xFF,
        )
    )
    return crc16(hidden + bytes(frame[1:5]))


def block_of(counter: int) -> int:
    """The block of a frame number (its high 16 bits).

    Args:
        counter: The frame number.
    """
    return counter // BLOCK_FRAMES


def _byte(name: str, value: int, low: int, high: int) -> int:
    if isinstance(value, bool) or not low <= value <= high:
        raise ValidationError(name, value, f"an integer in [{low}, {high}]")
    return value


def command_age(counter: int, seq: int) -> int:
    """How many periods before frame ``counter`` the frame numbered ``… seq`` (mod 16) went.

    Args:
        counter: The board's counter: the number of the up frame it sends next.
        seq: The 4-bit number a down frame carries.
    """
    return (counter - seq) % SEQ_MODULO


@dataclass(frozen=True)
class UpFrame:
    """Leg → PC: the three encoder counts the counter module holds, and the status.

    Attributes:
        seq: Low 4 bits of the frame's number, 0-15.
        status: Status bits (``STATUS_*``), 0-15, never :data:`STATUS_INFO`.
        counts: Counter registers of motors 1, 2, 3 (INT2, INT0, INT1 of seed 000 §2.2.2),
            each in [-32768, 32767].
    """

    seq: int
    status: int
    counts: tuple[int, int, int]

    def __post_init__(self) -> None:
        _byte("seq", self.seq, 0, SEQ_MODULO - 1)
        _byte("status", self.status, 0, 15)
        if self.status == STATUS_INFO:
            raise ValidationError("status", self.status, "not BOOTED | WATCHDOG (an info frame)")
        if len(self.counts) != 3 or not all(_COUNT_MIN <= c <= _COUNT_MAX for c in self.counts):
            raise ValidationError("counts", self.counts, "three 16-bit signed counts")

    def encode(self) -> bytes:
        """The 9 bytes on the line."""
        body = struct.pack("<BB3h", UP_SYNC, (self.seq << 4) | self.status, *self.counts)
        return body + bytes((crc8(body),))


@dataclass(frozen=True)
class InfoFrame:
    """Leg → PC: which board this is, and its full frame number.

    Attributes:
        leg: Leg id (:data:`LEG_IDS`; any other value is an unknown board).
        protocol: Protocol version (:data:`PROTOCOL_VERSION`).
        counter: The frame's full 32-bit number.
        flags: The status bits a count frame would have carried (0-15).
    """

    leg: int
    protocol: int
    counter: int
    flags: int

    def __post_init__(self) -> None:
        for name in ("leg", "protocol"):
            _byte(name, getattr(self, name), 0, 255)
        _byte("flags", self.flags, 0, 15)
        _byte("counter", self.counter, 0, COUNTER_MODULO - 1)

    @property
    def seq(self) -> int:
        """Low 4 bits of the frame's number."""
        return self.counter % SEQ_MODULO

    def encode(self) -> bytes:
        """The 9 bytes on the line."""
        # Bytes 4-7: number bits 4-31 (its low 4 are in byte 1), then the status nibble.
        word = (self.counter >> 4) | (self.flags << 28)
        body = struct.pack(
            "<BBBBI", UP_SYNC, (self.seq << 4) | STATUS_INFO, self.leg, self.protocol, word
        )
        return body + bytes((crc8(body),))


@dataclass(frozen=True)
class DownFrame:
    """PC → leg: three PWM compare values and the brake inputs, answering one up frame.

    Attributes:
        answers: Full number of the up frame the command was computed from (0 for key 0).
        brake: Brake inputs of motors 1, 2, 3 as bits 0, 1, 2 (0-7).
        levels: Compare values of motors 1, 2, 3 (OCR1B, OCR1A, OCR2), each 0-255.
        leg: Leg id of the board it is for; 0 for a request or a stop any board takes.
        request: Whether it asks for an info frame (key 0; carries no command).
    """

    answers: int
    brake: int
    levels: tuple[int, int, int]
    leg: int
    request: bool = False

    def __post_init__(self) -> None:
        _byte("answers", self.answers, 0, COUNTER_MODULO - 1)
        _byte("brake", self.brake, 0, 7)
        if len(self.levels) != 3 or not all(0 <= v <= PWM_LEVELS for v in self.levels):
            raise ValidationError("levels", self.levels, "three compare values in [0, 255]")
        _byte("leg", self.leg, 0, 255)
        if self.leg == 0 and self.answers != 0:
            raise ValidationError("answers", self.answers, "0 in a key-0 frame")
        if self.request and self.leg != 0:
            raise ValidationError("leg", self.leg, "0 in a request")

    @classmethod
    def stop(cls) -> DownFrame:
        """Duties to 50 % and every brake on, key 0: the frame of a clean stop."""
        return cls(0, 0b111, (STOP_DUTY_LEVEL,) * 3, 0)

    @classmethod
    def info_request(cls) -> DownFrame:
        """A request for an info frame (braked levels; a board does not latch it)."""
        return cls(0, 0b111, (STOP_DUTY_LEVEL,) * 3, 0, request=True)

    @property
    def seq(self) -> int:
        """The 4 bits of ``answers`` on the line."""
        return self.answers % SEQ_MODULO

    @property
    def is_stop(self) -> bool:
        """Whether it is a key-0 stop frame (every brake on)."""
        return self.leg == 0 and not self.request and self.brake == 0b111

    @property
    def duties(self) -> tuple[float, float, float]:
        """Duty cycles as fractions in [0, 1]."""
        a, b, c = (v / PWM_LEVELS for v in self.levels)
        return (a, b, c)

    def encode(self) -> bytes:
        """The 7 bytes on the line."""
        head = (self.seq << 4) | (DOWN_REQUEST if self.request else 0) | self.brake
        body = struct.pack("<BB3B", DOWN_SYNC, head, *self.levels)
        crc = _down_crc(body, self.leg, self.answers)
        if crc >> 8 == DOWN_SYNC and self.leg != 0:
            # Never end on the sync byte (see the module notes): flip the spare bit.
            body = struct.pack("<BB3B", DOWN_SYNC, head | DOWN_SPARE, *self.levels)
            crc = _down_crc(body, self.leg, self.answers)
        return body + struct.pack("<H", crc)


def duty_levels(duties: tuple[float, ...] | list[float]) -> tuple[int, int, int]:
    """Compare values of three duty fractions, rounded and saturated to [0, 255].

    Args:
        duties: Three duty cycles as fractions (values outside [0, 1] saturate).
    """
    a, b, c = (min(PWM_LEVELS, max(0, round(d * PWM_LEVELS))) for d in duties)
    return (a, b, c)


def check_up(frame: bytes) -> UpFrame | InfoFrame | None:
    """The frame in 9 bytes that start with the sync byte, if its CRC checks.

    Args:
        frame: The 9 bytes.
    """
    if crc8(frame[:-1]) != frame[-1]:
        return None
    if frame[1] & 0xF == STATUS_INFO:
        _, head, leg_id, protocol, word = struct.unpack_from("<BBBBI", frame)
        counter = ((word & 0x0FFFFFFF) << 4) | (head >> 4)
        return InfoFrame(leg_id, protocol, counter, word >> 28)
    _, head, c1, c2, c3 = struct.unpack_from("<BB3h", frame)
    return UpFrame(head >> 4, head & 0xF, (c1, c2, c3))


def check_down(frame: bytes, leg: int, counter: int) -> DownFrame | None:
    """The frame in 7 bytes that start with the sync byte, if it checks on board ``leg``.

    A command checks when its CRC holds for the up frame among the board's last 16 whose
    low bits it carries; a key-0 frame when it is a request or a stop.

    Args:
        frame: The 7 bytes.
        leg: The board's leg id.
        counter: The board's period counter (the number of the up frame it sends next).
    """
    (crc,) = struct.unpack_from("<H", frame, 5)
    head = frame[1]
    seq, request, brake = head >> 4, bool(head & DOWN_REQUEST), head & 0x7
    levels = (frame[2], frame[3], frame[4])
    answers = (counter - command_age(counter, seq)) % COUNTER_MODULO
    if _down_crc(frame, leg, answers) == crc:  # bit 3 is the spare bit here
        return DownFrame(answers, brake, levels, leg)
    if seq == 0 and _down_crc(frame, 0, 0) == crc and (request or brake == 0b111):
        return DownFrame(0, brake, levels, 0, request)
    return None


def up_parser() -> FrameParser[UpFrame | InfoFrame]:
    """A parser of leg → PC frames (the PC's side)."""
    return FrameParser(UP_SYNC, UP_FRAME_BYTES, check_up, strict=True)


def down_parser(leg: int, counter: Callable[[], int]) -> FrameParser[DownFrame]:
    """A parser of PC → leg frames (a board's side).

    Args:
        leg: The board's leg id.
        counter: The board's period counter now (the number of its next up frame).
    """
    return FrameParser(DOWN_SYNC, DOWN_FRAME_BYTES, lambda frame: check_down(frame, leg, counter()))
