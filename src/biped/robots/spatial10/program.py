"""The PC's side of spatial10 (seed 001, §5.2): upload the walk once, start it, watch it.

0. Handshake (protocol version 2): HELLO with a random value of this run; the master
   answers SESSION (its boot counter, the random value of its boot, the session's number,
   the run value echoed), and every frame after it carries that session's key in its
   CRC-16 (:func:`biped.robots.spatial10.protocol.session_key`), so that no frame of this
   run checks on a master that has rebooted since, or in another run. HELLO also brakes
   the master and drops any upload (it replaces version 1's opening STOP). A master that
   answers another version is refused.
1. Upload: the walk's COM at one knot every ``knot_samples`` samples, the swing arc once,
   the swings and the first footprints (:mod:`biped.robots.spatial10.protocol`), one frame at
   a time, each resent until the master acknowledges it (5 tries, each waiting twice the
   frame's wire time plus 100 ms).
2. START, then a 100 Hz loop on absolute deadlines: the newest telemetry is compared with
   the planned angles of its sample and logged; a keep-alive frame carrying the newest
   telemetry's sample feeds the master's watchdog. The joint control itself runs on the
   slaves.
3. A clean stop (STOP: the master brakes the slaves; the port's unsent bytes are discarded
   first, so that the STOP frames do not queue behind a backlog) for one of these reasons
   (:data:`STOP_REASONS`):

   - ``completed``: the master reported the walk done (status bit 2), and only then;
   - ``board_fault``: the master reported a firmware fault (status bit 5, with its reason
     from its FAULT frame when that arrived);
   - ``board_braked``: the master reported its slaves braked (status bit 3) although the PC
     sent no STOP: its watchdog (no frame for 100 ms) or a fault braked them;
   - ``board_stalled``: the master's sample counter did not advance for longer than
     ``link_timeout_s`` while the walk should run (it still talks but does not walk);
   - ``incomplete``: the tick limit (the walk's length and 1 s) came without the walk done;
   - ``stalled``: this loop fell behind its deadline by more than ``link_timeout_s`` (the
     process was paused or starved): the master's watchdog cannot have been fed, so the
     walk is not trusted (the gap is logged as ``stalled:<ms>ms``);
   - ``log_error``: the log could not be written (:attr:`biped.hw.datalog.RunLog.error`);
   - ``tracking_error``, ``link_timeout``, ``port_lost``, ``interrupted``: as on planar6.
"""

from __future__ import annotations

import contextlib
import math
import secrets
import struct
import time
from pathlib import Path

import numpy as np

from biped.errors import BipedError, ValidationError
from biped.gait.swing import swing_trajectory
from biped.hw.clock import SYSTEM_CLOCK, Clock, DeadlineClock
from biped.hw.datalog import RunLog
from biped.hw.loop_logging import offloaded_logging
from biped.hw.run import STOP_REASONS as PROGRAM_STOP_REASONS
from biped.hw.run import ProgramConfig, RunResult, line_trouble
from biped.hw.transport import LinkTimeoutError, Transport, TransportError, wire_time_s
from biped.robots.spatial10.gait import Spatial10Walk
from biped.robots.spatial10.protocol import (
    ACK,
    ARC,
    ARC_SCALE,
    COM,
    FAULT,
    HEADER,
    HELLO,
    KEEPALIVE,
    MAX_KNOTS_PER_FRAME,
    POSITION_M,
    PROTOCOL_VERSION,
    SESSION,
    START,
    STATUS_BRAKED,
    STATUS_DONE,
    STATUS_FAULT,
    STOP,
    SWING,
    TELEMETRY,
    MessageFrame,
    MessageParser,
    Session,
    Telemetry,
    WalkHeader,
    decode_fault,
)

__all__ = ["STOP_REASONS", "ProtocolVersionError", "run_spatial10", "upload_frames"]

STOP_REASONS = tuple(r for r in PROGRAM_STOP_REASONS if r != "board_watchdog")
"""Every stop reason of :func:`run_spatial10` (the module notes say when each is given): the
control programs' one vocabulary, less ``board_watchdog`` (a leg board's report; the
master's watchdog shows as ``board_braked``)."""

_CHUNK = MAX_KNOTS_PER_FRAME  # knots a frame: 3 + 48 × 4 = 195 payload bytes
_TRIES = 5
_NAME = "master controller"
_ACK_CODES = {1: "bad (refused)", 2: "not ready"}


class ProtocolVersionError(BipedError):
    """The master speaks another protocol version than this program.

    Args:
        version: The master's version.
    """

    def __init__(self, version: int) -> None:
        self.version = version
        super().__init__(
            f"the {_NAME} speaks protocol version {version}, this program {PROTOCOL_VERSION}: "
            "update the master's program or this one"
        )


def upload_frames(walk: Spatial10Walk, knot_samples: int = 10) -> list[MessageFrame]:
    """The upload of a walk, in order (sequence numbers 0, 1, …).

    Args:
        walk: A spatial10 walk sampled at the master's sample time.
        knot_samples: Samples between two uploaded knots.

    Raises:
        ValidationError: Swings of different lengths, or phases off the sample grid.
    """
    dt = walk.gait.dt_s
    n = walk.joints.t.shape[0]
    com = walk.com.com[::knot_samples]
    if (n - 1) % knot_samples:
        com = np.vstack([com, walk.com.com[-1:]])  # the last sample as a knot
    swings = []
    plan = walk.footsteps
    for phase in walk.reference.phases:
        if len(phase.feet) != 1 or phase.feet[0] - 1 < 0 or phase.feet[0] + 1 >= plan.count:
            continue
        lift, land = phase.feet[0] - 1, phase.feet[0] + 1
        start, end = round(phase.start_s / dt), round(phase.end_s / dt)
        if abs(start * dt - phase.start_s) > 1e-9 or abs(end * dt - phase.end_s) > 1e-9:
            raise ValidationError("swing timing", phase.start_s, "whole samples of dt")
        foot = 0 if plan.foot[lift] == "right" else 1
        swings.append(
            (foot, start, end, plan.x_m[lift], plan.y_m[lift], plan.x_m[land], plan.y_m[land])
        )
    spans = {end - start for _, start, end, *_ in swings}
    if len(spans) != 1 or next(iter(spans)) % knot_samples:
        raise ValidationError("swings", sorted(spans), f"one length, a multiple of {knot_samples}")
    span = next(iter(spans))
    tau = np.arange(0, span + 1, knot_samples) * dt
    unit = swing_trajectory(
        tau,
        np.zeros(3),
        np.array([1.0, 0.0, 0.0]),
        0.0,
        span * dt,
        walk.gait.swing_profile,
        walk.gait.swing_height_m,
    )
    arc = np.column_stack([unit.position_m[:, 0], unit.position_m[:, 2]])
    first = {f: plan.foot.index(f) for f in ("right", "left")}
    header = WalkHeader(
        dt,
        knot_samples,
        n,
        com.shape[0],
        arc.shape[0],
        len(swings),
        walk.robot.z_cd_m,
        (plan.x_m[first["right"]], plan.y_m[first["right"]]),
        (plan.x_m[first["left"]], plan.y_m[first["left"]]),
    )
    payloads: list[tuple[int, bytes]] = [(HEADER, header.encode())]
    for i, (foot, start, end, *xy) in enumerate(swings):
        units = [round(v / POSITION_M) for v in xy]
        payloads.append((SWING, struct.pack("<BBII4h", i, foot, start, end, *units)))
    for kind, values, scale in (
        (COM, com, (POSITION_M, POSITION_M)),
        (ARC, arc, (1 / ARC_SCALE, POSITION_M)),
    ):
        units = np.rint(values / np.array(scale)).astype(int)
        fmt = "<hh" if kind == COM else "<Hh"
        for begin in range(0, units.shape[0], _CHUNK):
            chunk = units[begin : begin + _CHUNK]
            body = b"".join(struct.pack(fmt, *row) for row in chunk)
            payloads.append((kind, struct.pack("<HB", begin, chunk.shape[0]) + body))
    return [MessageFrame(kind, i % 256, payload) for i, (kind, payload) in enumerate(payloads)]


class _Link:
    def __init__(self, transport: Transport, baud: float, clock: Clock) -> None:
        self.clock = clock
        self.transport = transport
        self.baud = baud
        self.parser = MessageParser()
        self.acks: dict[tuple[int, int], int] = {}  # (type, seq) acknowledged -> code
        self.telemetry: Telemetry | None = None
        self.telemetry_s = -math.inf
        self.fault: str | None = None
        self.last_seq: int | None = None
        self.dropped = 0
        self.last_heard_s = clock.monotonic()
        self.fresh = False
        self.log: RunLog | None = None  # where the link's faults go as they happen
        # The acknowledgement after which telemetry and faults count (START's): what the
        # master sent before it took START describes the time before the walk.
        self.forget_at: tuple[int, int] | None = None
        self.sessions: dict[int, Session] = {}  # SESSION answers, by the run value echoed
        self.key = b""  # the session's key: every frame but HELLO carries it in its CRC

    def poll(self) -> None:
        counters = self.parser.counters
        before = (counters.bad_crc, counters.sync_lost)
        frames = self.parser.feed(self.transport.read())
        if self.log is not None:
            if counters.bad_crc > before[0]:
                self.log.event(f"bad_crc:{_NAME}:{counters.bad_crc - before[0]}")
            if counters.sync_lost > before[1]:
                self.log.event(f"sync_lost:{_NAME}:{counters.sync_lost - before[1]}")
        for frame in frames:
            now = self.clock.monotonic()
            self.last_heard_s = now
            if self.last_seq is not None:
                gap = (frame.seq - self.last_seq - 1) % 256
                self.dropped += gap
                if gap and self.log is not None:
                    self.log.event(f"dropped:{_NAME}:{gap}")
            self.last_seq = frame.seq
            if frame.kind == ACK and len(frame.payload) == 3:
                key = (frame.payload[0], frame.payload[1])
                self.acks[key] = frame.payload[2]
                if key == self.forget_at and frame.payload[2] == 0:
                    self.telemetry, self.fresh, self.fault = None, False, None
            elif frame.kind == TELEMETRY:
                try:
                    self.telemetry = Telemetry.decode(frame.payload)
                    self.telemetry_s = now
                    self.fresh = True
                except struct.error:
                    pass
            elif frame.kind == FAULT:
                decoded = decode_fault(frame.payload)
                self.fault = "no reason given" if decoded is None else decoded[1]
            elif frame.kind == SESSION:
                with contextlib.suppress(struct.error):
                    session = Session.decode(frame.payload)
                    self.sessions[session.run] = session

    def open_session(self, seq: int) -> Session:
        """HELLO with a fresh random run value until the master answers it; key the link.

        Raises:
            LinkTimeoutError: No answer.
            ProtocolVersionError: The master answered another version.
        """
        run = secrets.randbits(32)
        encoded = MessageFrame(HELLO, seq, struct.pack("<I", run)).encode()
        wait = 2.0 * wire_time_s(len(encoded), self.baud) + 0.1
        for _ in range(_TRIES):
            self.transport.write(encoded)
            deadline = self.clock.monotonic() + wait
            while self.clock.monotonic() < deadline:
                self.poll()
                session = self.sessions.get(run)
                if session is not None:
                    if session.version != PROTOCOL_VERSION:
                        raise ProtocolVersionError(session.version)
                    self.key = session.key
                    return session
                self.clock.sleep(0.001)
        raise LinkTimeoutError(
            _NAME,
            _TRIES * wait,
            f"HELLO was never answered: is the emulator running, with protocol version "
            f"{PROTOCOL_VERSION}?",
        )

    def request(self, frame: MessageFrame) -> None:
        """Send and wait for a positive acknowledgement, resending as needed."""
        encoded = frame.encode(self.key)
        wait = 2.0 * wire_time_s(len(encoded), self.baud) + 0.1
        key = (frame.kind, frame.seq)
        answered: int | None = None
        for _ in range(_TRIES):
            self.acks.pop(key, None)
            self.transport.write(encoded)
            deadline = self.clock.monotonic() + wait
            while self.clock.monotonic() < deadline:
                self.poll()
                code = self.acks.get(key)
                if code == 0:
                    return
                answered = answered if code is None else code
                self.clock.sleep(0.001)
        if answered is None:
            hint = "is the emulator running?"
        else:
            hint = f"the master answered {_ACK_CODES.get(answered, str(answered))}"
            if self.fault:
                hint += f" after a firmware fault ({self.fault})"
        raise LinkTimeoutError(
            _NAME, _TRIES * wait, f"frame {frame.seq} was never acknowledged: {hint}"
        )


def run_spatial10(
    transport: Transport,
    walk: Spatial10Walk,
    baud: float,
    config: ProgramConfig | None = None,
    log_path: Path | None = None,
    clock: Clock = SYSTEM_CLOCK,
) -> RunResult:
    """Upload a walk to the master, run it and watch it (see the module notes).

    Args:
        transport: The master's port.
        walk: The walk, sampled at the master's 1 ms sample time.
        baud: Line rate in [bit/s] (for the acknowledgement timeouts).
        config: Settings (period 10 ms, limits); defaults when None.
        log_path: CSV log file; None for no file.
        clock: Time source and sleep (the system's; a virtual one in tests).

    Returns:
        The run; ``stop_reason`` is ``completed`` only when the master reported the walk
        done, every other stop (:data:`STOP_REASONS`) is reported in it, not raised.

    Raises:
        LinkTimeoutError: The master never answered HELLO or acknowledged a frame of the
            upload.
        ProtocolVersionError: The master speaks another protocol version.
        ValidationError: The walk cannot be uploaded (:func:`upload_frames`).
    """
    cfg = config or ProgramConfig()
    frames = upload_frames(walk)  # before anything is sent: a walk that cannot go up raises
    link = _Link(transport, baud, clock)
    joints = list(walk.joints.joints)
    columns = ["tick", "t_s", "unix_s", "tick_ms", "sample"]
    columns += [f"q_ref_{j}" for j in joints] + [f"q_{j}" for j in joints]
    log = RunLog(
        log_path,
        columns,
        ["biped run spatial10"],
        cfg.flush_interval_s,
        background=clock is SYSTEM_CLOCK,
    )
    link.log = log
    n = walk.joints.t.shape[0]
    limit_ticks = math.ceil((walk.joints.t[-1] + cfg.finish_margin_s) / cfg.period_s)
    rows_ref, rows_q, tick_ms, late_ms = [], [], [], []
    # Nothing is a success until the master says the walk is done.
    reason, message = "incomplete", ""
    deadlines: DeadlineClock | None = None
    seq = 0
    timeout_ms = 1e3 * cfg.link_timeout_s
    # Records and log rows leave the loop through threads (no stall on stderr or disk).
    with offloaded_logging():
        try:
            try:
                transport.read()
                # A session of this boot and this run; the master is idle after it.
                session = link.open_session(0xFF)
                log.event(f"session:boot{session.boot}:{session.session}")
                for frame in frames:
                    link.request(frame)
                seq = len(frames)
                link.forget_at = (START, seq % 256)
                link.request(MessageFrame(START, seq % 256))
                seq += 1
            except LinkTimeoutError as lost:
                reason, message = "link_timeout", str(lost)
                raise
            deadlines = DeadlineClock(cfg.period_s, clock.monotonic(), clock)
            last_sample, last_advance_s = -1, clock.monotonic()
            while True:
                due = deadlines.t0_s + (deadlines.k + 1) * deadlines.period_s
                tick, late = deadlines.wait()
                begin = clock.monotonic()
                behind = begin - due
                if behind > cfg.link_timeout_s:
                    # Paused or starved: no keep-alive went out for that long, so the master's
                    # watchdog may have braked mid-step; nothing measured since is trusted.
                    log.event(f"stalled:{1e3 * behind:.0f}ms")
                    reason = "stalled"
                    message = (
                        f"the PC program fell {1e3 * behind:.0f} ms behind its deadline (more than "
                        f"the {timeout_ms:.0f} ms link timeout): was the process paused?"
                    )
                    break
                link.poll()
                telemetry = link.telemetry if link.fresh else None
                link.fresh = False
                if telemetry is not None:
                    sample = min(telemetry.sample, n - 1)
                    q = np.array(telemetry.angles_rad)
                    ref = walk.joints.q[sample]
                    rows_ref.append(ref)
                    rows_q.append(q)
                    log.row([tick, tick * cfg.period_s, time.time(), 0.0, sample, *ref, *q])
                    error_rad = float(np.max(np.abs(ref - q)))
                    if log.error is not None:
                        reason, message = "log_error", log.error
                        break
                status = 0 if telemetry is None else telemetry.status
                if link.fault is not None or status & STATUS_FAULT:
                    reason = "board_fault"
                    why = link.fault or "no reason received"
                    message = f"the {_NAME} braked on a firmware fault: {why}"
                    break
                if telemetry is not None:
                    if status & STATUS_BRAKED:
                        reason = "board_braked"
                        message = (
                            f"the {_NAME} braked its slaves at sample {telemetry.sample} of {n} "
                            "although no STOP was sent: its watchdog (no frame from the PC within "
                            "its watchdog time: a jammed line, or the PC late) or a fault braked it"
                        )
                        break
                    if error_rad > cfg.tracking_limit_rad:
                        reason = "tracking_error"
                        message = (
                            f"tracking error {math.degrees(error_rad):.1f} deg at sample {sample}"
                        )
                        break
                    if status & STATUS_DONE:
                        reason, message = "completed", ""
                        break
                    if telemetry.sample != last_sample:
                        last_sample, last_advance_s = telemetry.sample, link.telemetry_s
                silent = begin - link.last_heard_s
                if silent > cfg.link_timeout_s:
                    reason = "link_timeout"
                    message = str(LinkTimeoutError(_NAME, silent, "is it still on?"))
                    break
                still = begin - last_advance_s
                if still > cfg.link_timeout_s:
                    reason = "board_stalled"
                    message = (
                        f"the {_NAME} talks but its sample counter has not advanced for "
                        f"{1e3 * still:.0f} ms (stuck at sample {max(last_sample, 0)} of {n})"
                    )
                    break
                # The newest telemetry's sample: a recorded keep-alive is soon too old to count.
                seen = 0 if link.telemetry is None else link.telemetry.sample & 0xFFFF
                transport.write(
                    MessageFrame(KEEPALIVE, seq % 256, struct.pack("<H", seen)).encode(link.key)
                )
                seq += 1
                tick_ms.append(1e3 * (clock.monotonic() - begin))
                late_ms.append(1e3 * late)
                if log.error is not None:
                    reason, message = "log_error", log.error
                    break
                if tick >= limit_ticks:
                    message = (
                        f"the {_NAME} did not report the walk done within {limit_ticks} ticks "
                        f"(last sample {max(last_sample, 0)} of {n})"
                    )
                    break
        except TransportError as error:
            reason, message = "port_lost", f"the {_NAME} is lost: {error}"
        except KeyboardInterrupt:
            reason, message = "interrupted", "interrupted (Ctrl-C)"
        finally:
            # The STOP frames must not queue behind a backlog. (AttributeError: a transport
            # written before Transport had discard_output.)
            with contextlib.suppress(TransportError, AttributeError):
                transport.discard_output()
            for _ in range(cfg.stop_frames):
                try:
                    transport.write(MessageFrame(STOP, seq % 256).encode(link.key))
                    seq += 1
                except TransportError:
                    break
            log.event(f"stop:{reason}")
            if tick_ms:
                log.comment(
                    f"worst tick {max(tick_ms):.3f} ms, latest start {max(late_ms):.3f} ms "
                    f"after its deadline, overruns {0 if deadlines is None else deadlines.overruns}"
                )
            log.close()
    if log.error is not None and reason != "log_error":
        if reason == "completed":  # the walk was done, but its record is not whole
            reason, message = "log_error", log.error
        else:
            message = f"{message}; and {log.error}"
    q_ref = np.array(rows_ref).reshape(-1, 10)
    line_counters = {
        "frames_bad_crc": link.parser.counters.bad_crc,
        "sync_lost": link.parser.counters.sync_lost,
        "bytes_skipped": link.parser.counters.bytes_skipped,
        "frames_dropped": link.dropped,
    }
    line = line_trouble([(_NAME, line_counters)], len(tick_ms) * cfg.period_s)
    if line and reason != "completed":
        message = f"{message}; {line}"
    return RunResult(
        ticks=len(tick_ms),
        stop_reason=reason,
        message=message,
        t=np.asarray(np.arange(q_ref.shape[0]) * cfg.period_s, dtype=np.float64),
        q_ref=q_ref,
        q=np.array(rows_q).reshape(-1, 10),
        tick_ms=np.array(tick_ms),
        lateness_ms=np.array(late_ms),
        counters={
            "frames_bad_crc": link.parser.counters.bad_crc,
            "frames_dropped": link.dropped,
            "sync_lost": link.parser.counters.sync_lost,
            "bytes_skipped": link.parser.counters.bytes_skipped,
            "frames_received": link.parser.counters.frames,
            "upload_frames": seq,
            "overruns": 0 if deadlines is None else deadlines.overruns,
        },
        events=tuple(log.events),
        log_path=log_path,
        line=line,
    )
