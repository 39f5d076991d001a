"""spatial10's messages: PC ↔ master over RS-232, master ↔ slaves over an I²C-like bus.

Seed 001 §5.2: the PC uploads once the COM trajectory and the swinging foot's arc to the
master (a dsPIC30F6014), which keeps them in EEPROM, solves the IK at every sample and sends
the angles to three slaves (PIC18F4431) as their references; the slaves run the joint
controllers of §5.1. docs/protocol.md gives the byte layouts; the choices are:

PC ↔ master frame: ``sync 0xC3, type, seq, length, header CRC-8, payload (<= 200 bytes),
CRC-16``: the CRC-8 of planar6 over the four header bytes, so that a sync byte met in the
middle of a frame is rejected at once instead of making the parser wait for the payload
length it seems to announce; then CRC-16/CCITT (polynomial 0x1021, initial 0xFFFF) over every
byte before it, little-endian.
Upload frames are long (up to 206 bytes), so a 16-bit CRC (Hamming distance 4 up to 32 751
bits) replaces planar6's CRC-8. Every upload frame is acknowledged; the PC resends on a
missing or negative acknowledgement.

- The COM is uploaded at one knot every ``knot_samples`` samples (10 ms at the 1 ms sample
  time) and interpolated linearly by the master: the dsPIC30F6014 has 4 KB of EEPROM, which
  holds 1000 knots of (x, y) in 0.1 mm steps — a 10 s walk at 10 ms, not at 1 ms. Linear
  interpolation of a COM moving at 1 m/s² is off by a·T²/8 = 12 µm between 10 ms knots.
- The swing arc is uploaded once, as a profile (fraction s of the step along the ground,
  height z) over the single-support time, at the same knots; every swing moves its ankle by
  ``p0 + s (p1 - p0) + z ẑ`` (:mod:`biped.gait.swing`: each profile is affine in p0, p1).
- The swings (which foot, start and end sample, lift-off and touchdown points) and each
  foot's first footprint are uploaded so that the master knows where each ankle is.

Positions are int16 in 0.1 mm (±3.27 m), angles int16 in 1e-4 rad (±3.27 rad).

Master ↔ slave (I²C-like, 7-bit addresses): ``address << 1 | R/W, command, payload,
CRC-8``. The master broadcasts all ten references at once to the general-call address 0 (one
25-byte write: 0.56 ms at 400 kbit/s, 9 bits a byte) and reads one slave's status per
sample in turn (11 bytes, 0.25 ms): 0.81 ms of bus time per 1 ms sample.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from biped.errors import ValidationError
from biped.hw.protocol import ParserCounters, crc8

__all__ = [
    "ACK",
    "ARC",
    "COM",
    "GENERAL_CALL",
    "HEADER",
    "KEEPALIVE",
    "MAX_PAYLOAD",
    "SLAVES",
    "START",
    "STOP",
    "SWING",
    "SYNC",
    "TELEMETRY",
    "MessageFrame",
    "MessageParser",
    "SlaveGroup",
    "Telemetry",
    "WalkHeader",
    "crc16",
    "decode_slave_refs",
    "decode_slave_status",
    "encode_slave_refs",
    "encode_slave_status",
    "i2c_bus_time_s",
]

SYNC = 0xC3
"""First byte of every PC ↔ master frame."""
MAX_PAYLOAD = 200
"""Longest payload [bytes]."""
OVERHEAD = 7
"""Bytes of a frame besides its payload: sync, type, seq, length, header CRC, CRC-16."""

HEADER, SWING, COM, ARC, START, STOP, KEEPALIVE = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07
ACK, TELEMETRY = 0x81, 0x82

GENERAL_CALL = 0x00
"""I²C general-call address: the reference broadcast."""
CMD_REFS, CMD_BRAKE = 0x01, 0x02

POSITION_M = 1e-4
"""One position unit on the wire [m] (0.1 mm)."""
ANGLE_RAD = 1e-4
"""One angle unit on the wire [rad]."""
ARC_SCALE = 65535
"""Fraction of a step on the wire: s = value / 65535."""

I2C_BIT_RATE = 400_000.0
"""I²C fast mode [bit/s] (assumed: the PIC18F4431 and dsPIC30F6014 both support it)."""


@dataclass(frozen=True)
class SlaveGroup:
    """One slave board and the joints it drives.

    Attributes:
        address: 7-bit I²C address.
        joints: Indices into θ1…θ10 (0-based).
    """

    address: int
    joints: tuple[int, ...]


SLAVES: tuple[SlaveGroup, ...] = (
    SlaveGroup(0x10, (0, 1, 2, 3)),
    SlaveGroup(0x11, (4, 5, 6)),
    SlaveGroup(0x12, (7, 8, 9)),
)
"""Three PIC18F4431 slaves (seed 001 §5.2). The split is assumed (Fig. 5.18 is not in the
text): at most four motors a board, the PIC18F4431's four PWM generators, in the order of
the joints along the legs."""


def _crc16_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
        table.append(crc)
    return tuple(table)


_CRC16_TABLE = _crc16_table()


def crc16(data: bytes | bytearray | memoryview) -> int:
    """CRC-16/CCITT: polynomial 0x1021, initial 0xFFFF, MSB first, no final XOR.

    Args:
        data: The bytes.
    """
    crc = 0xFFFF
    table = _CRC16_TABLE
    for byte in data:
        crc = ((crc << 8) & 0xFFFF) ^ table[(crc >> 8) ^ byte]
    return crc


@dataclass(frozen=True)
class MessageFrame:
    """One PC ↔ master frame.

    Attributes:
        kind: Message type (``HEADER`` … ``TELEMETRY``).
        seq: Sequence number, 0-255.
        payload: Payload bytes, at most :data:`MAX_PAYLOAD`.
    """

    kind: int
    seq: int
    payload: bytes = b""

    def __post_init__(self) -> None:
        if not 0 <= self.kind <= 0xFF or not 0 <= self.seq <= 0xFF:
            raise ValidationError("kind/seq", (self.kind, self.seq), "bytes 0-255")
        if len(self.payload) > MAX_PAYLOAD:
            raise ValidationError("payload", len(self.payload), f"at most {MAX_PAYLOAD} bytes")

    def encode(self) -> bytes:
        """The frame's bytes on the line."""
        head = bytes((SYNC, self.kind, self.seq, len(self.payload)))
        body = head + bytes((crc8(head),)) + self.payload
        return body + struct.pack("<H", crc16(body))


class MessageParser:
    """Streaming parser of :class:`MessageFrame`; never raises, never accepts a bad CRC."""

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.in_sync = False
        self.counters = ParserCounters()

    def feed(self, data: bytes) -> list[MessageFrame]:
        """Add bytes; return the frames they complete, oldest first.

        Args:
            data: Bytes off the line.
        """
        buffer = self._buffer
        buffer += data
        out: list[MessageFrame] = []
        start = 0
        counters = self.counters
        while len(buffer) - start >= OVERHEAD:
            if buffer[start] != SYNC:
                if self.in_sync:
                    counters.sync_lost += 1
                    self.in_sync = False
                found = buffer.find(SYNC, start + 1)
                stop = len(buffer) if found < 0 else found
                counters.bytes_skipped += stop - start
                start = stop
                continue
            length = buffer[start + 3]
            if length <= MAX_PAYLOAD and crc8(buffer[start : start + 4]) == buffer[start + 4]:
                end = start + 5 + length + 2
                if end > len(buffer):
                    break  # wait for the rest
                (crc,) = struct.unpack_from("<H", buffer, end - 2)
                if crc16(memoryview(buffer)[start : end - 2]) == crc:
                    kind, seq = buffer[start + 1], buffer[start + 2]
                    out.append(MessageFrame(kind, seq, bytes(buffer[start + 5 : end - 2])))
                    counters.frames += 1
                    self.in_sync = True
                    start = end
                    continue
            if self.in_sync:
                counters.bad_crc += 1
                self.in_sync = False
            counters.bytes_skipped += 1
            start += 1
        del buffer[:start]
        return out


_HEADER = struct.Struct("<HBIHHBh4hB")


@dataclass(frozen=True)
class WalkHeader:
    """The first upload frame: sizes and constants of the walk.

    Attributes:
        sample_period_s: The master's sample time T in [s] (whole microseconds).
        knot_samples: Samples between two uploaded knots, 1-255.
        samples: Samples of the walk.
        knots: COM knots that follow.
        arc_knots: Swing-arc knots that follow.
        swings: Swings that follow.
        pelvis_height_m: Constant pelvis height z_cd in [m].
        right_foot_m: First right footprint (x, y) in [m].
        left_foot_m: First left footprint (x, y) in [m].
        controller: Joint controller of the slaves (0: LQ servo with observer).
    """

    sample_period_s: float
    knot_samples: int
    samples: int
    knots: int
    arc_knots: int
    swings: int
    pelvis_height_m: float
    right_foot_m: tuple[float, float]
    left_foot_m: tuple[float, float]
    controller: int = 0

    def encode(self) -> bytes:
        """The payload."""
        return _HEADER.pack(
            round(self.sample_period_s * 1e6),
            self.knot_samples,
            self.samples,
            self.knots,
            self.arc_knots,
            self.swings,
            _position(self.pelvis_height_m),
            *(_position(v) for v in (*self.right_foot_m, *self.left_foot_m)),
            self.controller,
        )

    @classmethod
    def decode(cls, payload: bytes) -> WalkHeader:
        """Parse a payload.

        Args:
            payload: The bytes.

        Raises:
            struct.error: Wrong length.
        """
        us, every, n, knots, arcs, swings, z, rx, ry, lx, ly, ctl = _HEADER.unpack(payload)
        p = POSITION_M
        return cls(
            us * 1e-6, every, n, knots, arcs, swings, z * p, (rx * p, ry * p), (lx * p, ly * p), ctl
        )


def _position(value_m: float) -> int:
    units = round(value_m / POSITION_M)
    if not -32768 <= units <= 32767:
        raise ValidationError("position", value_m, "within ±3.27 m of the origin")
    return units


_TELEMETRY = struct.Struct("<IBB10h")


@dataclass(frozen=True)
class Telemetry:
    """Master → PC, once a sample when the line is free: progress and measured angles.

    Attributes:
        sample: Index of the sample the angles belong to.
        status: Bits: 0 uploaded, 1 walking, 2 walk done, 3 braked by a watchdog, 4 a slave
            did not answer or sent a bad CRC.
        slaves_ok: Bit i set when slave i's last status was valid.
        angles_rad: Measured θ1…θ10 in [rad] (the slaves' ADC readings).
    """

    sample: int
    status: int
    slaves_ok: int
    angles_rad: tuple[float, ...]

    def encode(self) -> bytes:
        """The payload."""
        units = (max(-32768, min(32767, round(a / ANGLE_RAD))) for a in self.angles_rad)
        return _TELEMETRY.pack(self.sample, self.status, self.slaves_ok, *units)

    @classmethod
    def decode(cls, payload: bytes) -> Telemetry:
        """Parse a payload.

        Args:
            payload: The bytes.

        Raises:
            struct.error: Wrong length.
        """
        sample, status, ok, *units = _TELEMETRY.unpack(payload)
        return cls(sample, status, ok, tuple(u * ANGLE_RAD for u in units))


def encode_slave_refs(sample: int, refs_rad: tuple[float, ...] | list[float]) -> bytes:
    """The general-call write of all ten references.

    Args:
        sample: Sample index (its low 16 bits go on the bus).
        refs_rad: θ1…θ10 references in [rad].
    """
    units = (max(-32768, min(32767, round(r / ANGLE_RAD))) for r in refs_rad)
    body = struct.pack("<BBH10h", GENERAL_CALL << 1, CMD_REFS, sample & 0xFFFF, *units)
    return body + bytes((crc8(body),))


def decode_slave_refs(message: bytes) -> tuple[int, tuple[float, ...]] | None:
    """Sample and references of a reference broadcast; None if it fails its CRC.

    Args:
        message: The bytes on the bus.
    """
    if len(message) != 25 or crc8(message[:-1]) != message[-1] or message[1] != CMD_REFS:
        return None
    _, _, sample, *units = struct.unpack_from("<BBH10h", message)
    return sample, tuple(u * ANGLE_RAD for u in units)


def encode_slave_status(address: int, status: int, codes: tuple[int, ...]) -> bytes:
    """A slave's answer to a status read: status bits and its joints' ADC codes.

    Args:
        address: The slave's 7-bit address.
        status: Bits: 0 references fresh, 1 braked, 2 a bad message seen.
        codes: 10-bit ADC code of each of its joints.
    """
    body = struct.pack(f"<BB{len(codes)}H", (address << 1) | 1, status, *codes)
    return body + bytes((crc8(body),))


def decode_slave_status(
    message: bytes, address: int, joints: int
) -> tuple[int, tuple[int, ...]] | None:
    """Status and ADC codes of a slave's answer; None if it is not valid from that slave.

    Args:
        message: The bytes on the bus.
        address: The slave that was read.
        joints: How many joints it drives.
    """
    if len(message) != 3 + 2 * joints or crc8(message[:-1]) != message[-1]:
        return None
    if message[0] != (address << 1) | 1:
        return None
    _, status, *codes = struct.unpack_from(f"<BB{joints}H", message)
    return status, tuple(codes)


def i2c_bus_time_s(n_bytes: int, bit_rate: float = I2C_BIT_RATE) -> float:
    """Bus time of a message of ``n_bytes`` (8 data bits and an acknowledge a byte) in [s].

    Args:
        n_bytes: Bytes, address included.
        bit_rate: Bus clock in [bit/s].
    """
    return n_bytes * 9 / bit_rate
