"""The PC's side of spatial10 (seed 001, §5.2): upload the walk once, start it, watch it.

1. Upload: the walk's COM at one knot every ``knot_samples`` samples, the swing arc once,
   the swings and the first footprints (:mod:`biped.hw.spatial10_protocol`), one frame at
   a time, each resent until the master acknowledges it (5 tries, each waiting twice the
   frame's wire time plus 100 ms).
2. START, then a 100 Hz loop on absolute deadlines: the newest telemetry is compared with
   the planned angles of its sample and logged; a keep-alive frame feeds the master's
   watchdog. The joint control itself runs on the slaves.
3. A clean stop (STOP: the master brakes the slaves) when the master reports the walk done,
   on Ctrl-C, on a tracking error above the limit, on a link timeout or a lost port.
"""

from __future__ import annotations

import math
import struct
import time
from pathlib import Path

import numpy as np

from biped.errors import ValidationError
from biped.gait.spatial10_walk import Spatial10Walk
from biped.gait.swing import swing_trajectory
from biped.hw.board_link import DeadlineClock
from biped.hw.control_program import ProgramConfig, RunResult
from biped.hw.datalog import RunLog
from biped.hw.spatial10_protocol import (
    ACK,
    ARC,
    ARC_SCALE,
    COM,
    HEADER,
    KEEPALIVE,
    POSITION_M,
    START,
    STOP,
    SWING,
    TELEMETRY,
    MessageFrame,
    MessageParser,
    Telemetry,
    WalkHeader,
)
from biped.hw.transport import LinkTimeoutError, Transport, TransportError, wire_time_s

__all__ = ["run_spatial10", "upload_frames"]

_CHUNK = 48  # knots a frame: 3 + 48 × 4 = 195 payload bytes
_TRIES = 5
STATUS_DONE = 4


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
    def __init__(self, transport: Transport, baud: float) -> None:
        self.transport = transport
        self.baud = baud
        self.parser = MessageParser()
        self.acks: dict[int, int] = {}
        self.telemetry: Telemetry | None = None
        self.last_seq: int | None = None
        self.dropped = 0
        self.last_heard_s = time.monotonic()
        self.fresh = False

    def poll(self) -> None:
        for frame in self.parser.feed(self.transport.read()):
            self.last_heard_s = time.monotonic()
            if self.last_seq is not None:
                self.dropped += (frame.seq - self.last_seq - 1) % 256
            self.last_seq = frame.seq
            if frame.kind == ACK and len(frame.payload) == 3:
                self.acks[frame.payload[1]] = frame.payload[2]
            elif frame.kind == TELEMETRY:
                try:
                    self.telemetry = Telemetry.decode(frame.payload)
                    self.fresh = True
                except struct.error:
                    pass

    def request(self, frame: MessageFrame) -> None:
        """Send and wait for a positive acknowledgement, resending as needed."""
        wait = 2.0 * wire_time_s(len(frame.encode()), self.baud) + 0.1
        for _ in range(_TRIES):
            self.acks.pop(frame.seq, None)
            self.transport.write(frame.encode())
            deadline = time.monotonic() + wait
            while time.monotonic() < deadline:
                self.poll()
                if self.acks.get(frame.seq) == 0:
                    return
                time.sleep(0.001)
        raise LinkTimeoutError(
            "master controller",
            _TRIES * wait,
            f"frame {frame.seq} was never acknowledged: is the emulator running?",
        )


def run_spatial10(
    transport: Transport,
    walk: Spatial10Walk,
    baud: float,
    config: ProgramConfig | None = None,
    log_path: Path | None = None,
) -> RunResult:
    """Upload a walk to the master, run it and watch it (see the module notes).

    Args:
        transport: The master's port.
        walk: The walk, sampled at the master's 1 ms sample time.
        baud: Line rate in [bit/s] (for the acknowledgement timeouts).
        config: Settings (period 10 ms, limits); defaults when None.
        log_path: CSV log file; None for no file.

    Raises:
        LinkTimeoutError: The master never acknowledged a frame of the upload.
    """
    cfg = config or ProgramConfig()
    link = _Link(transport, baud)
    joints = list(walk.joints.joints)
    columns = ["tick", "t_s", "unix_s", "tick_ms", "sample"]
    columns += [f"q_ref_{j}" for j in joints] + [f"q_{j}" for j in joints]
    log = RunLog(log_path, columns, ["biped run spatial10"], cfg.flush_interval_s)
    n = walk.joints.t.shape[0]
    limit_ticks = math.ceil((walk.joints.t[-1] + 1.0) / cfg.period_s)
    rows_ref, rows_q, tick_ms, late_ms = [], [], [], []
    reason, message = "completed", ""
    clock: DeadlineClock | None = None
    seq = 0
    try:
        transport.read()
        frames = upload_frames(walk)
        for frame in frames:
            link.request(frame)
        seq = len(frames)
        link.request(MessageFrame(START, seq % 256))
        seq += 1
        clock = DeadlineClock(cfg.period_s, time.monotonic())
        while True:
            tick, late = clock.wait()
            begin = time.monotonic()
            link.poll()
            if link.fresh and link.telemetry is not None:
                sample = min(link.telemetry.sample, n - 1)
                q = np.array(link.telemetry.angles_rad)
                ref = walk.joints.q[sample]
                rows_ref.append(ref)
                rows_q.append(q)
                log.row([tick, tick * cfg.period_s, time.time(), 0.0, sample, *ref, *q])
                error = float(np.max(np.abs(ref - q)))
                if error > cfg.tracking_limit_rad:
                    reason = "tracking_error"
                    message = f"tracking error {math.degrees(error):.1f} deg at sample {sample}"
                    break
                if link.telemetry.status & STATUS_DONE:
                    break
            link.fresh = False
            silent = begin - link.last_heard_s
            if silent > cfg.link_timeout_s:
                reason = "link_timeout"
                message = str(LinkTimeoutError("master controller", silent, "is it still on?"))
                break
            transport.write(
                MessageFrame(KEEPALIVE, seq % 256, struct.pack("<H", tick & 0xFFFF)).encode()
            )
            seq += 1
            tick_ms.append(1e3 * (time.monotonic() - begin))
            late_ms.append(1e3 * late)
            if tick >= limit_ticks:
                break
    except TransportError as error:
        reason, message = "port_lost", f"the master controller is lost: {error}"
    except KeyboardInterrupt:
        reason, message = "interrupted", "interrupted (Ctrl-C)"
    finally:
        for _ in range(cfg.stop_frames):
            try:
                transport.write(MessageFrame(STOP, seq % 256).encode())
                seq += 1
            except TransportError:
                break
        log.event(f"stop:{reason}")
        log.close()
    q_ref = np.array(rows_ref).reshape(-1, 10)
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
            "frames_received": link.parser.counters.frames,
            "upload_frames": seq,
            "overruns": 0 if clock is None else clock.overruns,
        },
        events=tuple(log.events),
        log_path=log_path,
    )
