"""spatial10's boards, emulated: a master that solves the IK each sample, three slaves (§5.2).

The master (dsPIC30F6014) takes the upload of :mod:`biped.robots.spatial10.protocol`,
acknowledging each frame, and on START walks: at sample k it interpolates the COM, places
each ankle (resting on its footprint, or on the uploaded arc while it swings), solves the
solid-geometry IK (:func:`biped.robots.spatial10.inverse_kinematics`) and broadcasts the ten
angles to the slaves; it reads one slave's status a sample in turn and reports to the PC.
A slave (PIC18F4431) runs the LQ servo with observer of §5.1 on its joints
(:class:`biped.sim.closed_loop.LQJointController`, at the 1 ms sample time) from its
potentiometers' ADC codes, bounded to its bridge's ±24 V (Table 5.1's rated voltage). The
servos are designed for the joints the boards drive (:mod:`biped.robots.spatial10.servo`):
seed 001's design on the bare motor with massless legs (``"thesis"``, the joint-level
plant's robot), or on the 50:1 geared motor with the links' inertia (``"geared"``, the
MuJoCo model's).

Watchdogs (assumed, as on planar6): the master stops the walk and brakes the slaves when
no fresh keep-alive came for 100 ms while walking (one answering telemetry at most
``keepalive_window_s`` old: recorded keep-alives go stale); a slave brakes (0 V) when no
reference broadcast came for 10 samples.

Boots and sessions (protocol version 2, :mod:`biped.robots.spatial10.protocol`): the boot
counter lives in :class:`MasterEeprom`, which a reset or power cycle keeps; each power-up
(a new :class:`Spatial10Master` on the same EEPROM) adds one to it before anything is sent
and draws a random value. HELLO opens a session: the slaves are braked, the upload is
dropped (it belonged to the last session), and every PC frame after it must carry the new
session's key in its CRC-16; before the first HELLO the master takes only HELLO and STOP.

The master checks every upload frame before it takes it (:meth:`Spatial10Master.handle_frame`:
sizes that fit each other, a known controller, swings inside the walk that do not overlap,
knots inside the arrays, exact payload lengths) and answers a bad one with ACK code 1
without changing anything; it changes nothing while it walks. An error inside its own
program (frame handling, a sample burst, the slave bus, telemetry) never escapes: it brakes
the slaves (0 V), latches a firmware fault (telemetry status bit 5) with a short text
(:attr:`Spatial10Master.error`) and reports it once in a FAULT frame; the master goes on
answering and reporting, braked, until a new HEADER starts a new upload.
"""

from __future__ import annotations

import contextlib
import logging
import math
import secrets
import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.actuation.lq_servo import LQServoDesign
from biped.actuation.sensors import Potentiometer
from biped.errors import BipedError, ValidationError
from biped.robots import spatial10
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.protocol import (
    ACK,
    ARC,
    ARC_SCALE,
    COM,
    EEPROM_BYTES,
    FAULT,
    HEADER,
    HELLO,
    KEEPALIVE,
    MAX_KNOTS_PER_FRAME,
    POSITION_M,
    PROTOCOL_VERSION,
    SESSION,
    SLAVES,
    START,
    STATUS_BRAKED,
    STATUS_DONE,
    STATUS_FAULT,
    STATUS_SLAVE_ERROR,
    STATUS_UPLOADED,
    STATUS_WALKING,
    STOP,
    SWING,
    TELEMETRY,
    MessageFrame,
    MessageParser,
    Session,
    SlaveGroup,
    Telemetry,
    WalkHeader,
    decode_slave_refs,
    decode_slave_status,
    encode_fault,
    encode_slave_refs,
    encode_slave_status,
    upload_bytes,
)
from biped.robots.spatial10.servo import spatial10_servo_designs
from biped.sim.closed_loop import LQJointController

__all__ = [
    "ACK_BAD",
    "ACK_NOT_READY",
    "ACK_OK",
    "CONTROLLERS",
    "FAULT_BURST",
    "FAULT_BUS",
    "FAULT_FRAMES",
    "FAULT_PLANT",
    "FAULT_TELEMETRY",
    "MasterEeprom",
    "Spatial10Master",
    "Spatial10Slave",
    "Swing",
]

Array = NDArray[np.float64]
LOGGER = logging.getLogger("biped.hw.spatial10")

ACK_OK, ACK_BAD, ACK_NOT_READY = 0, 1, 2

CONTROLLERS = (0,)
"""Joint controllers the slaves know (0: the LQ servo with observer of §5.1)."""

FAULT_FRAMES, FAULT_BURST, FAULT_BUS, FAULT_TELEMETRY, FAULT_PLANT = 1, 2, 3, 4, 5
_FAULT_WHERE = {
    FAULT_FRAMES: "frame handling",
    FAULT_BURST: "sample burst",
    FAULT_BUS: "slave bus",
    FAULT_TELEMETRY: "telemetry",
    FAULT_PLANT: "plant",
}
_ERROR_CHARS = 200  # the master keeps this much of a fault's text

_SLAVE_WATCHDOG_SAMPLES = 10
_BRIDGE_V = 24.0
_NO_REFS = np.zeros(0)


@dataclass
class MasterEeprom:
    """What the master keeps over resets and power cycles: its boot counter.

    Attributes:
        boots: Power-ups so far (32 bits: a boot a second would take 136 years to wrap).
    """

    boots: int = 0


@dataclass(frozen=True)
class Swing:
    """One swing of the upload.

    Attributes:
        foot: 0 right, 1 left.
        start: First sample of the swing.
        end: Last sample (touchdown).
        p0_m: Lift-off point (x, y) in [m].
        p1_m: Touchdown point (x, y) in [m].
    """

    foot: int
    start: int
    end: int
    p0_m: tuple[float, float]
    p1_m: tuple[float, float]


class Spatial10Slave:
    """One slave board: its joints' LQ servos and potentiometers.

    Args:
        group: Address and joints.
        potentiometer: The joints' potentiometer and ADC.
        sample_s: Sample time in [s].
        designs: One servo design per joint of the group; seed 001's (``"thesis"``) at
            every joint when None.
    """

    def __init__(
        self,
        group: SlaveGroup,
        potentiometer: Potentiometer,
        sample_s: float,
        designs: Sequence[LQServoDesign] | None = None,
    ) -> None:
        self.group = group
        self.potentiometer = potentiometer
        k = len(group.joints)
        if designs is None:
            designs = spatial10_servo_designs("thesis", sample_s)[:k]
        if len(designs) != k:
            raise ValidationError("designs", len(designs), f"one per joint of the group ({k})")
        # Joints that share a design share one controller (indices into the group's joints).
        self._shared: list[tuple[LQServoDesign, list[int]]] = []
        for i, design in enumerate(designs):
            for known, members in self._shared:
                if known is design:
                    members.append(i)
                    break
            else:
                self._shared.append((design, [i]))
        self._controllers: list[LQJointController] | None = None
        self._refs: Array | None = None
        self._age = _SLAVE_WATCHDOG_SAMPLES
        self.bad_messages = 0

    def hear(self, message: bytes) -> None:
        """A general-call message on the bus.

        Args:
            message: The bytes.
        """
        decoded = decode_slave_refs(message)
        if decoded is None:
            if message[1:2] == b"\x02":
                self.brake()  # brake broadcast
            else:
                self.bad_messages += 1
            return
        self._refs = np.array(decoded[1])[list(self.group.joints)]
        self._age = 0

    def brake(self) -> None:
        """Drop the references: 0 V from the next sample until a reference broadcast."""
        self._refs = None
        self._controllers = None
        self._age = _SLAVE_WATCHDOG_SAMPLES

    def control(self, codes: NDArray[np.int64]) -> Array:
        """Voltages of its joints for this sample (0 V when braked).

        Args:
            codes: ADC codes of its joints.
        """
        angles = self.potentiometer.angle(codes)
        self._age += 1
        if self._refs is None or self._age > _SLAVE_WATCHDOG_SAMPLES:
            self._controllers = None
            return np.zeros(len(self.group.joints))
        if self._controllers is None:
            self._controllers = [
                LQJointController(design, angles[members]) for design, members in self._shared
            ]
        volts = np.empty(len(self.group.joints))
        for controller, (_, members) in zip(self._controllers, self._shared, strict=True):
            volts[members] = controller.step(
                self._refs[members], np.zeros(len(members)), angles[members]
            )
        result: Array = np.clip(volts, -_BRIDGE_V, _BRIDGE_V)
        return result

    def status(self, codes: NDArray[np.int64]) -> bytes:
        """Its answer to a status read.

        Args:
            codes: ADC codes of its joints.
        """
        fresh = self._refs is not None and self._age <= _SLAVE_WATCHDOG_SAMPLES
        bits = (1 if fresh else 0) | (0 if fresh else 2) | (4 if self.bad_messages else 0)
        return encode_slave_status(self.group.address, bits, tuple(int(c) for c in codes))


class Spatial10Master:
    """The master board: upload, IK each sample, the slaves, telemetry.

    Its public methods never raise: an error inside them is a firmware fault (see the
    module notes), which brakes the slaves and is reported.

    Args:
        robot: Robot parameters (for the IK).
        potentiometer: The joints' potentiometer (to report angles).
        sample_s: Sample time in [s].
        watchdog_s: Stop the walk after this long without a frame from the PC [s].
        servo: The slaves' servo design, one of
            :data:`biped.robots.spatial10.servo.SERVO_DESIGNS`.
        eeprom: The EEPROM it powers up with (kept over resets); a blank one when None.
        keepalive_window_s: Oldest telemetry a keep-alive may answer and still feed the
            watchdog [s]; twice the watchdog when None.
    """

    def __init__(
        self,
        robot: Spatial10Params,
        potentiometer: Potentiometer,
        sample_s: float = 1e-3,
        watchdog_s: float = 0.1,
        servo: str = "thesis",
        eeprom: MasterEeprom | None = None,
        keepalive_window_s: float | None = None,
    ) -> None:
        self.robot = robot
        self.potentiometer = potentiometer
        self.sample_s = sample_s
        self.watchdog_s = watchdog_s
        self.servo = servo
        designs = spatial10_servo_designs(servo, sample_s)
        self.slaves = [
            Spatial10Slave(g, potentiometer, sample_s, [designs[j] for j in g.joints])
            for g in SLAVES
        ]
        window_s = 2.0 * watchdog_s if keepalive_window_s is None else keepalive_window_s
        if not (math.isfinite(window_s) and window_s > 0.0):
            raise ValidationError("keepalive_window_s", window_s, "a time > 0 s")
        self.keepalive_window_s = window_s
        # Power-up: the next boot number is written before any frame goes out, so that a
        # power loss at any point never lets a later boot reuse this one.
        self.eeprom = MasterEeprom() if eeprom is None else eeprom
        self.eeprom.boots = (self.eeprom.boots + 1) & 0xFFFFFFFF
        self.boot = self.eeprom.boots
        self.boot_random = secrets.randbits(32)
        self.session: Session | None = None
        self.sessions = 0
        self.stale_keepalives = 0
        self.parser = MessageParser(keyed=True)
        self.header: WalkHeader | None = None
        self.swings: dict[int, Swing] = {}
        self._com: Array = np.zeros((0, 2))
        self._arc: Array = np.zeros((0, 2))
        # Which knots have arrived: a walk is uploaded only when every one has.
        self._com_have = np.zeros(0, dtype=bool)
        self._arc_have = np.zeros(0, dtype=bool)
        self.walking = False
        self.done = False
        self.braked = False
        self.sample = 0
        self._last_heard_s = -math.inf
        self._tx_seq = 0
        self._status_codes: dict[int, tuple[int, ...]] = {}
        self._slave_ok = 0
        self._polls = 0
        self.watchdog_trips = 0
        self.refused = 0
        self.refusal = ""
        self.ignored = 0
        self.error: str = ""
        self.fault_code = 0
        self.faults = 0
        self._fault_unreported = False

    # -- communication module --------------------------------------------------------------
    def handle(self, data: bytes, now_s: float) -> list[bytes]:
        """Frames from the PC that have fully arrived; return the answers to send.

        Args:
            data: Bytes off the line.
            now_s: Time in [s].
        """
        try:
            frames = self.parser.feed(data)
        except Exception as error:  # a fault: brake, start the parser afresh
            self.record_fault(FAULT_FRAMES, error)
            key = self.parser.key
            self.parser = MessageParser(keyed=True)
            self.parser.key = key
            return []
        answers = []
        for frame in frames:
            answer = self.handle_frame(frame, now_s)
            if answer is not None:
                answers.append(answer)
        return answers

    def handle_frame(self, frame: MessageFrame, now_s: float) -> bytes | None:
        """One frame from the PC: check it, apply it; its acknowledgement (None: no answer).

        A frame that fails a check is answered with ACK code 1 (:data:`ACK_BAD`) and changes
        nothing (:attr:`refusal` says why); one that cannot be taken now (an upload frame
        before the HEADER or while walking, START before the whole walk is here or after a
        fault) with code 2 (:data:`ACK_NOT_READY`). HELLO is answered with SESSION, KEEPALIVE
        not at all. Only a START taken and a keep-alive answering recent telemetry feed the
        watchdog. The master's own frame types (ACK, TELEMETRY, FAULT, SESSION: a looped-back
        line) are ignored.

        Args:
            frame: The frame (its CRCs checked).
            now_s: Time in [s].
        """
        if frame.kind in (ACK, TELEMETRY, FAULT, SESSION):
            self.ignored += 1
            return None
        try:
            if frame.kind == HELLO and len(frame.payload) == 4:
                return self._frame(SESSION, self._open_session(frame.payload).encode())
            was_walking = self.walking
            code = self._apply(frame)
            if code == ACK_OK and (
                (frame.kind == START and not was_walking) or self._keepalive_fresh(frame)
            ):
                self._last_heard_s = now_s
        except Exception as error:
            self.record_fault(FAULT_FRAMES, error)
            code = ACK_BAD
        if code == ACK_BAD:
            self.refused += 1
        if frame.kind == KEEPALIVE:
            return None
        return self._frame(ACK, bytes((frame.kind, frame.seq, code)))

    def _open_session(self, payload: bytes) -> Session:
        """HELLO: brake, drop the upload, key every later PC frame to a new session."""
        (run,) = struct.unpack("<I", payload)
        self._brake()
        self.header, self.swings = None, {}
        self._com_have = np.zeros(0, dtype=bool)
        self._arc_have = np.zeros(0, dtype=bool)
        self.done = False
        self.sessions += 1
        self.session = Session(PROTOCOL_VERSION, self.boot, self.boot_random, self.sessions, run)
        self.parser.key = self.session.key
        return self.session

    def _keepalive_fresh(self, frame: MessageFrame) -> bool:
        """Whether a keep-alive answers telemetry at most the window old (the low 16 bits
        of the sample it saw, at most the window behind the next sample to run)."""
        if frame.kind != KEEPALIVE or not self.walking:
            return False
        (seen,) = struct.unpack("<H", frame.payload)
        behind = (self.sample - seen) & 0xFFFF
        if behind <= self.keepalive_window_s / self.sample_s:
            return True
        self.stale_keepalives += 1
        return False

    def _frame(self, kind: int, payload: bytes) -> bytes:
        frame = MessageFrame(kind, self._tx_seq, payload).encode()
        self._tx_seq = (self._tx_seq + 1) % 256
        return frame

    def _refuse(self, reason: str) -> int:
        self.refusal = reason
        return ACK_BAD

    def _apply(self, frame: MessageFrame) -> int:
        kind, payload = frame.kind, frame.payload
        if kind == STOP:
            self._brake()  # braking is always safe: whatever its payload
            return ACK_OK
        if kind == HELLO:
            return self._refuse(f"HELLO of {len(payload)} bytes, not 4")
        if kind == KEEPALIVE:
            return ACK_OK if len(payload) == 2 else self._refuse("KEEPALIVE of the wrong length")
        if kind == START:
            return self._start(payload)
        if kind not in (HEADER, SWING, COM, ARC):
            return self._refuse(f"unknown frame type 0x{kind:02X}")
        if self.walking:
            return ACK_NOT_READY  # never change the walk under the slaves
        if kind == HEADER:
            return self._take_header(payload)
        if self.header is None:
            return ACK_NOT_READY
        if kind == SWING:
            return self._take_swing(self.header, payload)
        return self._take_knots(kind, payload)

    def _take_header(self, payload: bytes) -> int:
        if len(payload) != _HEADER_BYTES:
            return self._refuse(f"HEADER of {len(payload)} bytes, not {_HEADER_BYTES}")
        h = WalkHeader.decode(payload)
        problem = self._header_problem(h)
        if problem:
            return self._refuse(f"HEADER: {problem}")
        self.header = h
        self._com = np.zeros((h.knots, 2))
        self._arc = np.zeros((h.arc_knots, 2))
        self._com_have = np.zeros(h.knots, dtype=bool)
        self._arc_have = np.zeros(h.arc_knots, dtype=bool)
        self.swings = {}
        self.walking = self.done = False
        # A new upload is a new start: the fault latched by the last one is cleared.
        self.error, self.fault_code, self._fault_unreported = "", 0, False
        return ACK_OK

    def _header_problem(self, h: WalkHeader) -> str:
        """Why a header cannot be a walk this master runs ("" when it can)."""
        us, own_us = round(h.sample_period_s * 1e6), round(self.sample_s * 1e6)
        if us <= 0 or us != own_us:
            return f"sample time {us} us (the master samples every {own_us} us)"
        if h.knot_samples < 1:
            return "0 samples per knot"
        if h.samples < 2:
            return f"{h.samples} samples (at least 2)"
        # upload_frames: a knot every knot_samples samples from sample 0, and the last sample.
        knots = -(-(h.samples - 1) // h.knot_samples) + 1
        if h.knots != knots:
            return f"{h.knots} COM knots ({h.samples} samples at {h.knot_samples} need {knots})"
        if h.arc_knots < 2:
            return f"{h.arc_knots} arc knots (at least 2)"
        if h.controller not in CONTROLLERS:
            return f"unknown controller {h.controller}"
        if not h.pelvis_height_m > 0.0:
            return f"pelvis height {h.pelvis_height_m} m (above the ground, > 0)"
        if upload_bytes(h) > EEPROM_BYTES:
            return f"an upload of {upload_bytes(h)} bytes (the EEPROM holds {EEPROM_BYTES})"
        return ""

    def _take_swing(self, h: WalkHeader, payload: bytes) -> int:
        if len(payload) != _SWING.size:
            return self._refuse(f"SWING of {len(payload)} bytes, not {_SWING.size}")
        i, foot, start, end, *xy = _SWING.unpack(payload)
        span = (h.arc_knots - 1) * h.knot_samples
        if i >= h.swings:
            return self._refuse(f"SWING {i} of {h.swings}")
        if foot not in (0, 1):
            return self._refuse(f"SWING {i}: foot {foot} (0 right, 1 left)")
        if not start < end < h.samples:
            return self._refuse(f"SWING {i}: samples {start}-{end} outside 0-{h.samples - 1}")
        if end - start != span:
            return self._refuse(f"SWING {i}: {end - start} samples, the arc lasts {span}")
        for j, other in self.swings.items():
            if j != i and not (other.end < start or end < other.start):
                return self._refuse(f"SWING {i}: samples {start}-{end} overlap swing {j}")
        p = [v * POSITION_M for v in xy]
        self.swings[i] = Swing(foot, start, end, (p[0], p[1]), (p[2], p[3]))
        return ACK_OK

    def _take_knots(self, kind: int, payload: bytes) -> int:
        name = "COM" if kind == COM else "ARC"
        if len(payload) < 3:
            return self._refuse(f"{name} of {len(payload)} bytes")
        first, count = struct.unpack_from("<HB", payload)
        if not 1 <= count <= MAX_KNOTS_PER_FRAME or len(payload) != 3 + 4 * count:
            return self._refuse(f"{name}: {count} knots in {len(payload)} bytes")
        target, have = (self._com, self._com_have) if kind == COM else (self._arc, self._arc_have)
        if first + count > target.shape[0]:
            return self._refuse(f"{name}: knots {first}-{first + count - 1} of {target.shape[0]}")
        fmt = "<hh" if kind == COM else "<Hh"
        values = np.array(list(struct.iter_unpack(fmt, payload[3:])), dtype=float)
        scale = (POSITION_M, POSITION_M) if kind == COM else (1 / ARC_SCALE, POSITION_M)
        target[first : first + count] = values * np.array(scale)
        have[first : first + count] = True
        return ACK_OK

    def _start(self, payload: bytes) -> int:
        if payload:
            return self._refuse("START with a payload")
        if self.walking:
            return ACK_OK  # a START resent because its ACK was lost: the walk goes on
        if self.error or not self.uploaded:
            return ACK_NOT_READY
        self.walking, self.done, self.braked, self.sample = True, False, False, 0
        return ACK_OK

    @property
    def uploaded(self) -> bool:
        """Whether the whole walk has been received (every knot and every swing)."""
        h = self.header
        return (
            h is not None
            and bool(self._com_have.all() and self._arc_have.all())
            and len(self.swings) == h.swings
        )

    def _brake(self) -> None:
        self.walking = False
        self.braked = True
        for slave in self.slaves:
            with contextlib.suppress(Exception):  # braking must reach every slave it can
                slave.brake()

    def record_fault(self, code: int, error: BaseException) -> None:
        """A firmware fault: brake the slaves, keep the first fault's text, report it.

        Args:
            code: Where it happened (``FAULT_FRAMES`` … ``FAULT_PLANT``).
            error: The error.
        """
        self._brake()
        self.faults += 1
        text = f"{_FAULT_WHERE.get(code, 'fault')}: {type(error).__name__}: {error}"
        if not self.error:
            self.error, self.fault_code = text[:_ERROR_CHARS], code
            self._fault_unreported = True
            LOGGER.error("the master controller braked on a firmware fault: %s", self.error)

    def fault_report(self) -> bytes | None:
        """The FAULT frame of a fault not reported yet (sent once), else None."""
        if not self._fault_unreported:
            return None
        self._fault_unreported = False
        try:
            return self._frame(FAULT, encode_fault(self.fault_code, self.error))
        except Exception:  # the telemetry's fault bit still tells the PC
            return None

    # -- data processing: the IK of each sample --------------------------------------------
    def references(self, samples: NDArray[np.int64]) -> Array:
        """θ1…θ10 references at some samples, from the uploaded walk, shape (m, 10).

        Args:
            samples: Sample indices.

        Raises:
            BipedError: No walk has been uploaded.
        """
        h = self.header
        if h is None:
            raise BipedError("no walk has been uploaded")
        k = np.clip(samples, 0, h.samples - 1).astype(float)
        knots = np.arange(h.knots)
        com = np.column_stack(
            [np.interp(k / h.knot_samples, knots, self._com[:, i]) for i in (0, 1)]
        )
        pelvis = np.column_stack([com, np.full(k.shape, h.pelvis_height_m)])
        feet = [
            np.tile([*h.right_foot_m, 0.0], (k.size, 1)),
            np.tile([*h.left_foot_m, 0.0], (k.size, 1)),
        ]
        arc_knots = np.arange(h.arc_knots)
        for swing in sorted(self.swings.values(), key=lambda s: s.start):
            p0, p1 = np.array([*swing.p0_m, 0.0]), np.array([*swing.p1_m, 0.0])
            during = (k >= swing.start) & (k <= swing.end)
            after = k > swing.end
            a = (k[during] - swing.start) / h.knot_samples
            s = np.interp(a, arc_knots, self._arc[:, 0])
            z = np.interp(a, arc_knots, self._arc[:, 1])
            position = p0 + s[:, None] * (p1 - p0)
            position[:, 2] += z
            feet[swing.foot][during] = position
            feet[swing.foot][after] = p1
        return spatial10.inverse_kinematics(self.robot, k * self.sample_s, pelvis, feet[0], feet[1])

    # -- one burst of samples ---------------------------------------------------------------
    def run_samples(self, plant_codes: NDArray[np.int64], count: int, now_s: float) -> Array:
        """The watchdog, then the references and the slaves' voltages of ``count`` samples.

        Args:
            plant_codes: ADC codes of all ten joints at the burst's start.
            count: Samples in the burst.
            now_s: Time in [s].

        Returns:
            References, shape (count, 10), or (0, 10) when not walking; the caller steps
            the plant and the slaves with :meth:`slave_voltages` sample by sample.
        """
        try:
            if self.walking and now_s - self._last_heard_s > self.watchdog_s:
                self.watchdog_trips += 1
                self._brake()
            if not self.walking:
                return np.zeros((0, 10))
            samples = np.arange(self.sample, self.sample + count)
            refs = self.references(samples)
            if refs.shape != (count, 10) or not np.isfinite(refs).all():
                bad = samples[~np.isfinite(refs).all(axis=1)] if refs.ndim == 2 else samples
                raise BipedError(f"the IK has no solution at sample {int(bad[0])}")
        except Exception as error:
            self.record_fault(FAULT_BURST, error)
            return np.zeros((0, 10))
        return refs

    def slave_voltages(self, refs_rad: Array, codes: NDArray[np.int64]) -> Array:
        """One sample on the bus: broadcast, control, one status read; voltages (10,).

        Args:
            refs_rad: θ1…θ10 references in [rad] (empty when not walking).
            codes: ADC codes of all ten joints.

        Returns:
            The slaves' voltages in [V]; 0 V on every joint after a fault.
        """
        try:
            return self._slave_voltages(refs_rad, codes)
        except Exception as error:
            self.record_fault(FAULT_BUS, error)
            return np.zeros(10)

    def _slave_voltages(self, refs_rad: Array, codes: NDArray[np.int64]) -> Array:
        # Only while walking: a burst's later references must not wake the slaves again
        # after a fault or the watchdog braked them in its middle.
        if refs_rad.size and self.walking:
            message = encode_slave_refs(self.sample, list(refs_rad))
            for slave in self.slaves:
                slave.hear(message)
        volts = np.zeros(10)
        for slave in self.slaves:
            joints = list(slave.group.joints)
            volts[joints] = slave.control(codes[joints])
        polled = self._polls % len(self.slaves)
        self._polls += 1
        slave = self.slaves[polled]
        joints = list(slave.group.joints)
        answer = decode_slave_status(slave.status(codes[joints]), slave.group.address, len(joints))
        if answer is None:
            self._slave_ok &= ~(1 << polled)
        else:
            self._status_codes[polled] = answer[1]
            self._slave_ok |= 1 << polled
        if self.walking:
            h = self.header
            self.sample += 1
            if h is not None and self.sample >= h.samples:
                self.sample = h.samples - 1
                self.done = True
        return volts

    def status(self) -> int:
        """The telemetry status bits (``STATUS_*`` of :mod:`biped.robots.spatial10.protocol`)."""
        return (
            (STATUS_UPLOADED if self.uploaded else 0)
            | (STATUS_WALKING if self.walking else 0)
            | (STATUS_DONE if self.done else 0)
            | (STATUS_BRAKED if self.braked else 0)
            | (STATUS_SLAVE_ERROR if self._slave_ok != 0b111 else 0)
            | (STATUS_FAULT if self.error else 0)
        )

    def telemetry(self) -> bytes:
        """The telemetry frame of the current sample (angles 0 if they cannot be read)."""
        try:
            return self._telemetry()
        except Exception as error:
            self.record_fault(FAULT_TELEMETRY, error)
        try:
            payload = Telemetry(self.sample, self.status(), 0, (0.0,) * 10).encode()
            return self._frame(TELEMETRY, payload)
        except Exception:  # nothing to send this time; the PC's link timeout stops it
            return b""

    def _telemetry(self) -> bytes:
        angles = np.zeros(10)
        for i, slave in enumerate(self.slaves):
            if i in self._status_codes:
                angles[list(slave.group.joints)] = self.potentiometer.angle(
                    np.array(self._status_codes[i])
                )
        # The angles belong to the last sample run (the counter already points past it).
        last = self.sample if self.done else max(self.sample - 1, 0)
        payload = Telemetry(last, self.status(), self._slave_ok, tuple(angles)).encode()
        return self._frame(TELEMETRY, payload)


_HEADER_BYTES = len(WalkHeader(1e-3, 1, 2, 2, 2, 0, 0.1, (0.0, 0.0), (0.0, 0.0)).encode())
_SWING = struct.Struct("<BBII4h")
