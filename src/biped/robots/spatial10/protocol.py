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
Upload frames are long (up to 202 bytes), so a 16-bit CRC (Hamming distance 4 up to 32 751
bits) replaces planar6's CRC-8. Every upload frame is acknowledged; the PC resends on a
missing or negative acknowledgement.

Every type has the payload lengths of :func:`payload_length_ok` (a fixed one, or 3 + 4 × count
for COM and ARC), so :class:`MessageParser` takes a header only when its type is known, its
length is one that type can have and its CRC-8 checks; and a header whose payload has not all
arrived is given up as soon as a complete frame behind it checks (a header-shaped run of bytes
in garbage would otherwise hold the frames after it back while it waits for the length it
announces: up to 193 bytes measured, 201 ms at 9600 bit/s, longer than the watchdogs).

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

Protocol version 2 binds the PC's frames to one boot of the master and one run of the PC
program. At every power-up the master adds one to a boot counter kept in its EEPROM (written
before its first frame, so no boot repeats one) and draws a random 32-bit value. A run
opens with HELLO (the PC's random run value); the master brakes, drops any upload, counts a
new session of this boot and answers SESSION (protocol version, boot counter, boot random
value, session number, the run value echoed). Every other PC frame's CRC-16 is then keyed:
it runs over the 16 bytes of :func:`session_key` before the frame's own bytes (the key is
never sent), so a frame of another boot, another session or another run fails its CRC
(2^-16 per frame, by chance). Only HELLO and STOP (braking is always safe) pass with the
plain CRC-16. A KEEPALIVE carries the sample of the newest telemetry the PC has seen; the
master lets it feed its watchdog only when that sample is at most its window behind its
own, so recorded keep-alives go stale as the walk goes on.

Master ↔ slave (I²C-like, 7-bit addresses): ``address << 1 | R/W, command, payload,
CRC-8``. The master broadcasts all ten references at once to the general-call address 0 (one
25-byte write: 0.56 ms at 400 kbit/s, 9 bits a byte) and reads one slave's status per
sample in turn (11 bytes, 0.25 ms): 0.81 ms of bus time per 1 ms sample.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass

from biped.errors import ValidationError
from biped.hw.crc import crc8, crc16
from biped.hw.framing import ParserCounters

__all__ = [
    "ACK",
    "ARC",
    "COM",
    "EEPROM_BYTES",
    "FAULT",
    "FAULT_TEXT_BYTES",
    "GENERAL_CALL",
    "HEADER",
    "HELLO",
    "KEEPALIVE",
    "MAX_KNOTS_PER_FRAME",
    "MAX_PAYLOAD",
    "OPEN_KINDS",
    "PROTOCOL_VERSION",
    "SESSION",
    "SLAVES",
    "START",
    "STATUS_BRAKED",
    "STATUS_DONE",
    "STATUS_FAULT",
    "STATUS_SLAVE_ERROR",
    "STATUS_UPLOADED",
    "STATUS_WALKING",
    "STOP",
    "SWING",
    "SYNC",
    "TELEMETRY",
    "MessageFrame",
    "MessageParser",
    "Session",
    "SlaveGroup",
    "Telemetry",
    "WalkHeader",
    "crc16",
    "decode_fault",
    "decode_slave_refs",
    "decode_slave_status",
    "encode_fault",
    "encode_slave_refs",
    "encode_slave_status",
    "i2c_bus_time_s",
    "payload_length_ok",
    "session_key",
    "upload_bytes",
]

SYNC = 0xC3
"""First byte of every PC ↔ master frame."""
MAX_PAYLOAD = 200
"""Longest payload [bytes]."""
OVERHEAD = 7
"""Bytes of a frame besides its payload: sync, type, seq, length, header CRC, CRC-16."""

PROTOCOL_VERSION = 2
"""Version of these frames, sent in SESSION (1: no HELLO, the PC's CRC-16 not keyed)."""

HEADER, SWING, COM, ARC, START, STOP, KEEPALIVE = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07
HELLO = 0x08
ACK, TELEMETRY, FAULT, SESSION = 0x81, 0x82, 0x83, 0x84
OPEN_KINDS = frozenset((HELLO, STOP))
"""PC frames the master takes with the plain CRC-16 (any boot, any run): HELLO, which opens
a session and brakes, and STOP, which brakes."""

EEPROM_BYTES = 4096
"""The dsPIC30F6014's data EEPROM, where the master keeps the upload [bytes] (§5.2)."""
MAX_KNOTS_PER_FRAME = 48
"""Most knots a COM or ARC frame carries (3 + 48 × 4 = 195 payload bytes)."""
FAULT_TEXT_BYTES = 63
"""Length of a FAULT frame's text [bytes] (ASCII, NUL-padded), after its code byte."""

STATUS_UPLOADED = 0x01
"""Telemetry status bit 0: the whole walk has been uploaded."""
STATUS_WALKING = 0x02
"""Telemetry status bit 1: walking (the master sends references to the slaves)."""
STATUS_DONE = 0x04
"""Telemetry status bit 2: the walk's last sample has been reached (the pose is held)."""
STATUS_BRAKED = 0x08
"""Telemetry status bit 3: the slaves are braked (0 V): by STOP, the watchdog or a fault."""
STATUS_SLAVE_ERROR = 0x10
"""Telemetry status bit 4: a slave did not answer or sent a bad CRC."""
STATUS_FAULT = 0x20
"""Telemetry status bit 5: a firmware fault (an error in the master's own program) braked
the slaves; it stays set until a new HEADER starts a new upload."""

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

    def encode(self, key: bytes = b"") -> bytes:
        """The frame's bytes on the line.

        Args:
            key: The session's key (:func:`session_key`), which the CRC-16 covers before the
                frame's bytes; empty for the plain CRC-16 (HELLO, STOP, the master's frames).
        """
        head = bytes((SYNC, self.kind, self.seq, len(self.payload)))
        body = head + bytes((crc8(head),)) + self.payload
        return body + struct.pack("<H", crc16(body, _initial(key)))


def _initial(key: bytes) -> int:
    """The CRC-16 register after the key: where a keyed frame's CRC starts."""
    return crc16(key) if key else 0xFFFF


_SESSION = struct.Struct("<BIIII")


@dataclass(frozen=True)
class Session:
    """What binds the PC's frames to one boot of the master and one run of the PC program.

    Attributes:
        version: The master's protocol version (:data:`PROTOCOL_VERSION`).
        boot: The master's boot counter (EEPROM, one more at every power-up; never repeats).
        boot_random: A random value the master drew at that power-up.
        session: Sessions the master opened in this boot, this one included.
        run: The PC program's random value for this run (HELLO's payload, echoed).
    """

    version: int
    boot: int
    boot_random: int
    session: int
    run: int

    def encode(self) -> bytes:
        """SESSION's payload."""
        return _SESSION.pack(self.version, self.boot, self.boot_random, self.session, self.run)

    @classmethod
    def decode(cls, payload: bytes) -> Session:
        """Parse SESSION's payload.

        Args:
            payload: The bytes.

        Raises:
            struct.error: Wrong length.
        """
        return cls(*_SESSION.unpack(payload))

    @property
    def key(self) -> bytes:
        """The CRC-16 key of the session's PC frames (:func:`session_key`)."""
        return session_key(self.boot, self.boot_random, self.session, self.run)


def session_key(boot: int, boot_random: int, session: int, run: int) -> bytes:
    """The 16 bytes a session's PC frames carry in their CRC-16, not on the line.

    Args:
        boot: The master's boot counter.
        boot_random: Its random value of that boot.
        session: The session's number in that boot.
        run: The PC's random value of the run.
    """
    return struct.pack("<IIII", boot, boot_random, session, run)


_FIXED_PAYLOAD = {HEADER: 23, SWING: 18, START: 0, STOP: 0, KEEPALIVE: 2, ACK: 3, TELEMETRY: 26}
_FIXED_PAYLOAD[FAULT] = 1 + FAULT_TEXT_BYTES
_FIXED_PAYLOAD[HELLO] = 4
_FIXED_PAYLOAD[SESSION] = _SESSION.size
_KNOT_FRAMES = (COM, ARC)
# (type << 8 | length) of every legal header: one set look-up per candidate.
_LEGAL = frozenset(
    [kind << 8 | n for kind, n in _FIXED_PAYLOAD.items()]
    + [kind << 8 | (3 + 4 * c) for kind in _KNOT_FRAMES for c in range(MAX_KNOTS_PER_FRAME + 1)]
)


def payload_length_ok(kind: int, length: int) -> bool:
    """Whether a frame of type ``kind`` can have a payload of ``length`` bytes.

    HEADER 23, SWING 18, START and STOP 0, KEEPALIVE 2, HELLO 4, ACK 3, TELEMETRY 26, FAULT
    64, SESSION 17; COM
    and ARC 3 + 4 × count with a count of 0-48 (the master refuses a count of 0 itself); no
    other type exists.

    Args:
        kind: Message type.
        length: Payload length in [bytes].
    """
    return (kind << 8 | length) in _LEGAL


class MessageParser:
    """Streaming parser of :class:`MessageFrame`; never raises, never accepts a bad CRC.

    A frame is taken when its header (sync, a known type, a length that type can have, a
    CRC-8 that checks; for COM and ARC a count byte that agrees with the length) and its
    CRC-16 check. Anything else is skipped one byte at a time to the next sync byte.

    While a header waits for the rest of its payload, the bytes behind it are searched for
    a complete frame that checks; if one is found the waiting header is given up (counted
    in ``counters.bytes_skipped``, and in ``counters.bad_crc`` when it stood where a frame
    was expected) and parsing goes on at that frame. So a frame comes out of the
    :meth:`feed` that brings its last byte, whatever false header came before it (hold-back
    0 bytes), unless it lies inside an earlier frame that checks. The price: a long frame
    whose payload happens to hold a complete, checking frame (a header CRC-8 and a CRC-16
    both passing by chance, about 1 in 2^24 per sync byte in it, and a legal type and
    length) is lost to that inner frame when the inner one completes first; the PC resends
    an upload frame that is not acknowledged.

    Args:
        keyed: The master's parser: a frame checks only with the CRC-16 keyed by
            :attr:`key` (no frame before a key is set), or, for :data:`OPEN_KINDS`, the
            plain CRC-16. False (the PC's parser): the plain CRC-16 for every frame.
    """

    def __init__(self, keyed: bool = False) -> None:
        self.keyed = keyed
        self._key = b""
        self._initial: int | None = None if keyed else 0xFFFF
        self._buffer = bytearray()
        self.in_sync = False
        self.counters = ParserCounters()
        # The search behind a header waiting at buffer[0] when the last feed ended: the
        # next position to look at, and the headers seen behind it that were incomplete.
        self._hunt: tuple[int, list[int]] | None = None

    @property
    def key(self) -> bytes:
        """The session key of a keyed parser (empty: none yet, only open kinds check)."""
        return self._key

    @key.setter
    def key(self, key: bytes) -> None:
        if not self.keyed:
            raise ValidationError("key", len(key), "a key on a keyed parser only")
        self._key = bytes(key)
        self._initial = _initial(self._key) if key else None

    def _ok(self, buffer: bytearray, i: int, end: int) -> bool:
        """Whether the complete frame at ``i`` (header checked) passes its CRC-16."""
        crc = buffer[end - 2] | buffer[end - 1] << 8  # little-endian
        body = memoryview(buffer)[i : end - 2]
        if self._initial is not None and crc16(body, self._initial) == crc:
            return True
        return self.keyed and buffer[i + 1] in OPEN_KINDS and crc16(body) == crc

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
        hunt, self._hunt = self._hunt, None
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
            if _header_ok(buffer, start):
                end = start + OVERHEAD + buffer[start + 3]
                if end <= len(buffer):
                    if self._ok(buffer, start, end):
                        kind, seq = buffer[start + 1], buffer[start + 2]
                        out.append(MessageFrame(kind, seq, bytes(buffer[start + 5 : end - 2])))
                        counters.frames += 1
                        self.in_sync = True
                        start = end
                        continue
                else:
                    # Incomplete: is a complete frame that checks already behind it?
                    scan, pending = (start + 1, list[int]()) if start or hunt is None else hunt
                    later, scan, pending = _complete_frame_after(buffer, scan, pending, self._ok)
                    if later is None:
                        self._hunt = (scan - start, [p - start for p in pending])
                        break  # wait for the rest
                    if self.in_sync:
                        counters.bad_crc += 1
                        self.in_sync = False
                    counters.bytes_skipped += later - start
                    start = later
                    continue
            if self.in_sync:
                counters.bad_crc += 1
                self.in_sync = False
            counters.bytes_skipped += 1
            start += 1
        del buffer[:start]
        return out


def _header_ok(buffer: bytearray, i: int) -> bool:
    """Whether the 5 bytes at ``i`` (all present) are a legal header; COM/ARC: count too."""
    if buffer[i + 1] << 8 | buffer[i + 3] not in _LEGAL or crc8(buffer[i : i + 4]) != buffer[i + 4]:
        return False
    if buffer[i + 1] in _KNOT_FRAMES and i + 7 < len(buffer):
        return 3 + 4 * buffer[i + 7] == buffer[i + 3]
    return True


def _complete_frame_after(
    buffer: bytearray,
    scan: int,
    pending: list[int],
    frame_ok: Callable[[bytearray, int, int], bool],
) -> tuple[int | None, int, list[int]]:
    """The first complete frame that checks, looking at ``pending`` then from ``scan`` on.

    Each position is looked at once, except a header that checks but whose frame has not
    all arrived: it is kept in the pending list and looked at again in later feeds.

    Returns:
        The frame's position (or None), where to go on looking, the headers still pending.
    """
    n = len(buffer)
    still: list[int] = []
    for i in pending:
        if not _header_ok(buffer, i):  # a COM/ARC count byte that has arrived since
            continue
        end = i + OVERHEAD + buffer[i + 3]
        if end > n:
            still.append(i)
        elif frame_ok(buffer, i, end):
            return i, scan, still
    i = scan
    while True:
        i = buffer.find(SYNC, i)
        if i < 0:
            return None, n, still
        if i + 5 > n:
            return None, i, still  # its header is not all here yet
        if _header_ok(buffer, i):
            end = i + OVERHEAD + buffer[i + 3]
            if end > n:
                still.append(i)
            elif frame_ok(buffer, i, end):
                return i, i + 1, still
        i += 1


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
        status: Bits (``STATUS_*``): 0 uploaded, 1 walking, 2 walk done, 3 braked (0 V: by
            STOP, by the watchdog or by a fault), 4 a slave did not answer or sent a bad
            CRC, 5 firmware fault (an error inside the master's program braked the slaves;
            a FAULT frame says where and why).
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


def encode_fault(code: int, text: str) -> bytes:
    """The payload of a FAULT frame: where the master's program failed, and why.

    Args:
        code: Where (the master's ``FAULT_*`` codes: 1 frame handling, 2 sample burst,
            3 slave bus, 4 telemetry, 5 the plant behind the emulator).
        text: A short explanation; cut to :data:`FAULT_TEXT_BYTES` ASCII bytes.
    """
    raw = text.encode("ascii", "replace")[:FAULT_TEXT_BYTES]
    return bytes((code & 0xFF,)) + raw.ljust(FAULT_TEXT_BYTES, b"\0")


def decode_fault(payload: bytes) -> tuple[int, str] | None:
    """Code and text of a FAULT payload; None if it has the wrong length.

    Args:
        payload: The bytes.
    """
    if len(payload) != 1 + FAULT_TEXT_BYTES:
        return None
    return payload[0], payload[1:].rstrip(b"\0").decode("ascii", "replace")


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


def upload_bytes(header: WalkHeader) -> int:
    """EEPROM the master needs for a walk's upload [bytes]: the header, 4 bytes a COM or arc
    knot (two int16), 17 bytes a swing (foot, two u32 samples, four int16 positions).

    Args:
        header: The walk's header.
    """
    return _HEADER.size + 4 * (header.knots + header.arc_knots) + 17 * header.swings
