"""The PC control program of seed 000, §2.3.2, for planar6 over its two serial links.

Its modules, as the thesis lists them:

- initialisation: the links are emptied of stale bytes, a stop frame (50 %, brake) goes to
  each board, and the program waits for the first frame of every board
  (:class:`biped.hw.transport.LinkTimeoutError` after ``start_timeout_s``). The robot starts
  from standstill at the trajectory's first pose, and each board's counters are taken as
  zero there (the boards zero them at power-up, where the robot was placed);
- the interrupt module: every tick reads whatever each board has sent and keeps the newest
  frame, counting CRC failures, lost sync and sequence gaps (``frames_dropped``);
- the desired trajectory: the planned joint trajectory, one sample a tick;
- the joint controllers (PD/PID on duty, eq. 5.4) and PWM generation (duty → compare value);
- data saving: one log row a tick (:class:`biped.hw.datalog.RunLog`).

The loop runs at 100 Hz on absolute deadlines ``t0 + k T`` (no drift: a late tick does not
delay the next deadline; a tick later than a whole period is counted as an overrun and the
reference skips to the current deadline's sample). ``t0`` is set just after the first
frames arrived (``phase_guard_s`` later), so each tick finds the frame the boards sent at
their last sample.

Faults, and what the loop does (docs/protocol.md has the table):

- a tick without a fresh frame from a board (corrupted, dropped, stalled): hold — that
  board's last duties go out again (its joints' controllers see its last angles), the other
  board is controlled as usual; counted in ``held_ticks``;
- a board reset (BOOTED status bit after the board had been commanded): its counters
  restarted at zero, so they are re-referenced on the last angles the board reported (the
  joints were braked during the reboot); counted in ``controller_resets``;
- no frame from a board for ``link_timeout_s`` (100 ms), a port that disappears, a tracking
  error above ``tracking_limit_rad``, Ctrl-C, or the end of the trajectory: a clean stop —
  duties to 50 % and brake on every link still open, the log flushed and closed.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory
from biped.hw.board_link import BoardLink, DeadlineClock
from biped.hw.datalog import RunLog
from biped.hw.protocol import DownFrame, duty_levels
from biped.hw.transport import LinkTimeoutError, Transport, TransportError
from biped.sim.closed_loop import JointController

__all__ = ["BoardLink", "DeadlineClock", "ProgramConfig", "RunResult", "run_planar6"]

Array = NDArray[np.float64]

STOP_REASONS = ("completed", "interrupted", "tracking_error", "link_timeout", "port_lost")


@dataclass(frozen=True)
class ProgramConfig:
    """Settings of the control program.

    Attributes:
        period_s: Control period T in [s] (seed 000: 10 ms).
        tracking_limit_rad: Stop when a joint's |reference - measured| exceeds this [rad]
            (45°: twice the worst error of the chapter-6 PID over the 9600-baud link).
        link_timeout_s: Stop when a board has sent nothing for this long [s] (10 periods;
            the boards' watchdog is as long).
        start_timeout_s: Give up when a board's first frame takes longer [s].
        phase_guard_s: Deadlines start this long after the first frames arrived [s].
        flush_interval_s: Longest time between two log flushes [s], at most 1.
        stop_frames: How many stop frames go to each board at the end (any one suffices).
    """

    period_s: float = 0.01
    tracking_limit_rad: float = math.radians(45.0)
    link_timeout_s: float = 0.1
    start_timeout_s: float = 2.0
    phase_guard_s: float = 0.001
    flush_interval_s: float = 0.25
    stop_frames: int = 3

    def __post_init__(self) -> None:
        for name in ("period_s", "tracking_limit_rad", "link_timeout_s", "start_timeout_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValidationError(name, value, "a number > 0")
        if not 0.0 <= self.phase_guard_s < self.period_s:
            raise ValidationError("phase_guard_s", self.phase_guard_s, "in [0, period_s)")
        if self.stop_frames < 1:
            raise ValidationError("stop_frames", self.stop_frames, "an integer >= 1")


@dataclass(frozen=True)
class RunResult:
    """What a run did.

    Attributes:
        ticks: Control ticks run.
        stop_reason: One of ``completed``, ``interrupted``, ``tracking_error``,
            ``link_timeout``, ``port_lost``.
        message: The stop's explanation (empty when completed).
        t: Time of each tick from the start in [s], shape (ticks,).
        q_ref: Reference angles in [rad], shape (ticks, k).
        q: Measured angles in [rad] (NaN where no frame had come yet), shape (ticks, k).
        tick_ms: Duration of each tick, read → control → write, in [ms], shape (ticks,).
        lateness_ms: How late each tick started after its deadline in [ms], shape (ticks,).
        counters: Fault and link counters by name.
        events: Events in order (also in the log).
        log_path: The log file, if any.
    """

    ticks: int
    stop_reason: str
    message: str
    t: Array
    q_ref: Array
    q: Array
    tick_ms: Array
    lateness_ms: Array
    counters: dict[str, int] = field(default_factory=dict)
    events: tuple[str, ...] = ()
    log_path: Path | None = None

    @property
    def p99_tick_ms(self) -> float:
        """99th percentile of the tick duration in [ms]."""
        return float(np.percentile(self.tick_ms, 99)) if self.tick_ms.size else 0.0

    @property
    def max_tracking_error_deg(self) -> float:
        """Largest |reference - measured| over joints and ticks in [deg]."""
        error = np.abs(self.q_ref - self.q)
        return float(np.degrees(np.nanmax(error))) if np.isfinite(error).any() else 0.0

    def as_dict(self) -> dict[str, object]:
        """The figures of ``biped run --json``."""
        return {
            "ticks": self.ticks,
            "frames_bad_crc": self.counters.get("frames_bad_crc", 0),
            "frames_dropped": self.counters.get("frames_dropped", 0),
            "p99_tick_ms": self.p99_tick_ms,
            "max_tracking_error_deg": self.max_tracking_error_deg,
            "stop_reason": self.stop_reason,
            "message": self.message,
            "counters": dict(self.counters),
            "log": None if self.log_path is None else str(self.log_path),
        }


def _start(links: Sequence[BoardLink], config: ProgramConfig, log: RunLog) -> float:
    """Initialisation: empty the links, stop frames out, wait for every board's first frame."""
    for link in links:
        link.transport.read()  # stale bytes from before the program started
        link.stop(1)
    begin = time.monotonic()
    while True:
        now = time.monotonic()
        for link in links:
            link.poll(now, log)
        waiting = [link for link in links if link.newest is None]
        if not waiting:
            return max(link.last_frame_s for link in links)
        if now - begin > config.start_timeout_s:
            raise LinkTimeoutError(waiting[0].name, now - begin)
        time.sleep(0.001)


def run_planar6(
    transports: Sequence[Transport],
    trajectory: JointTrajectory,
    controller: JointController,
    count_rad: Array,
    config: ProgramConfig | None = None,
    log_path: Path | None = None,
    names: Sequence[str] = ("right-leg controller", "left-leg controller"),
) -> RunResult:
    """Drive planar6's two boards along a joint trajectory (see the module notes).

    Args:
        transports: The right leg's port, then the left leg's.
        trajectory: Six-joint reference sampled at ``config.period_s``.
        controller: Joint controller giving duties in [0, 1].
        count_rad: Joint angle of one encoder count of each joint in [rad], shape (6,).
        config: Settings; defaults when None.
        log_path: CSV log file; None for no file.
        names: The boards' names, for messages.

    Returns:
        The run; safety stops are reported in it, not raised.

    Raises:
        LinkTimeoutError: A board sent nothing at the start.
        ValidationError: Two ports are not given, or the trajectory does not fit.
    """
    cfg = config or ProgramConfig()
    if len(transports) != 2:
        raise ValidationError("--port", len(transports), "two ports: right leg, then left leg")
    n, k = trajectory.q.shape
    if k != 6 or abs(trajectory.dt_s - cfg.period_s) > 1e-9:
        raise ValidationError("trajectory", (n, k), f"six joints sampled every {cfg.period_s} s")
    scale = np.asarray(count_rad, dtype=float)
    links = [
        BoardLink(name, t, scale[3 * i : 3 * i + 3])
        for i, (name, t) in enumerate(zip(names, transports, strict=True))
    ]
    joints = [f"j{i}" for i in range(6)] if not trajectory.joints else list(trajectory.joints)
    columns = ["tick", "t_s", "unix_s", "tick_ms"] + [f"q_ref_{j}" for j in joints]
    columns += [f"q_{j}" for j in joints] + [f"duty_{j}" for j in joints]
    log = RunLog(
        log_path, columns, ["biped run planar6", f"period_s = {cfg.period_s}"], cfg.flush_interval_s
    )
    q_log = np.full((n, 6), np.nan)
    tick_ms, lateness_ms = np.zeros(n), np.zeros(n)
    done = 0
    reason, message = "completed", ""
    held = 0
    duties = np.full(6, 0.5)
    clock: DeadlineClock | None = None
    try:
        first = _start(links, cfg, log)
        for i, link in enumerate(links):
            link.home(trajectory.q[0, 3 * i : 3 * i + 3])
        controller.reset()
        clock = DeadlineClock(cfg.period_s, first + cfg.phase_guard_s)
        while True:
            tick, late = clock.wait()
            if tick >= n:
                break
            begin = time.monotonic()
            for link in links:
                try:
                    link.poll(begin, log)
                except TransportError as error:
                    link.alive = False
                    reason, message = "port_lost", f"the {link.name} is lost: {error}"
                    log.event(f"port_lost:{link.name}")
                    raise _StopError from error
            q = np.concatenate([link.angles() for link in links])
            command = controller.step(trajectory.q[tick], trajectory.dq[tick], q)
            for i, link in enumerate(links):
                if link.fresh:
                    duties[3 * i : 3 * i + 3] = command[3 * i : 3 * i + 3]
            if not all(link.fresh for link in links):
                held += 1
                for link in links:
                    silent = begin - link.last_frame_s
                    if silent > cfg.link_timeout_s:
                        reason = "link_timeout"
                        message = str(LinkTimeoutError(link.name, silent, "is it still on?"))
                        log.event(f"link_timeout:{link.name}")
                        raise _StopError
            for i, link in enumerate(links):
                seq = 0 if link.newest is None else link.newest.seq
                frame = DownFrame(seq, 0, duty_levels(list(duties[3 * i : 3 * i + 3])))
                try:
                    link.send(frame)
                except TransportError as error:
                    link.alive = False
                    reason, message = "port_lost", f"the {link.name} is lost: {error}"
                    log.event(f"port_lost:{link.name}")
                    raise _StopError from error
            end = time.monotonic()
            for link in links:
                link.fresh = False
            q_log[tick] = q
            tick_ms[done] = 1e3 * (end - begin)
            lateness_ms[done] = 1e3 * late
            done += 1
            log.row(
                [
                    tick,
                    tick * cfg.period_s,
                    time.time(),
                    tick_ms[done - 1],
                    *trajectory.q[tick],
                    *q,
                    *duties,
                ]
            )
            error_rad = float(np.max(np.abs(trajectory.q[tick] - q)))
            if error_rad > cfg.tracking_limit_rad:
                reason = "tracking_error"
                message = (
                    f"tracking error {math.degrees(error_rad):.1f} deg at t = "
                    f"{tick * cfg.period_s:.2f} s exceeds the limit of "
                    f"{math.degrees(cfg.tracking_limit_rad):.1f} deg: lower the gains or "
                    "slow the gait"
                )
                log.event("tracking_error")
                raise _StopError
    except _StopError:
        pass
    except KeyboardInterrupt:
        reason, message = "interrupted", "interrupted (Ctrl-C)"
        log.event("interrupted")
    finally:
        for link in links:
            link.stop(cfg.stop_frames)
        log.event(f"stop:{reason}")
        log.close()
    counters = _counters(links, held, 0 if clock is None else clock.overruns)
    ticks_run = np.flatnonzero(np.isfinite(q_log[:, 0]))
    return RunResult(
        ticks=done,
        stop_reason=reason,
        message=message,
        t=np.asarray(ticks_run * cfg.period_s, dtype=np.float64),
        q_ref=trajectory.q[ticks_run],
        q=q_log[ticks_run],
        tick_ms=tick_ms[:done],
        lateness_ms=lateness_ms[:done],
        counters=counters,
        events=tuple(log.events),
        log_path=log_path,
    )


class _StopError(Exception):
    """Leaves the loop for a clean stop."""


def _counters(links: Sequence[BoardLink], held: int, overruns: int) -> dict[str, int]:
    total = {
        "frames_bad_crc": sum(link.parser.counters.bad_crc for link in links),
        "frames_dropped": sum(link.counts["dropped"] for link in links),
        "sync_lost": sum(link.parser.counters.sync_lost for link in links),
        "frames_received": sum(link.parser.counters.frames for link in links),
        "held_ticks": held,
        "overruns": overruns,
        "controller_resets": sum(link.counts["resets"] for link in links),
        "commands_missed": sum(link.counts["no_command"] for link in links),
        "link_errors_reported": sum(link.counts["link_error"] for link in links),
        "watchdog_reports": sum(link.counts["watchdog"] for link in links),
    }
    return total
