"""The PC control program of seed 000, §2.3.2, for planar6 over its two serial links.

Its modules, as the thesis lists them:

- initialisation: the links are emptied of stale bytes, and each board is asked who it is
  (an info request, repeated every period) until every board has answered with its info
  frame and a first count frame (:class:`biped.hw.transport.LinkTimeoutError` after
  ``start_timeout_s``). Swapped, duplicated, unknown or outdated boards and looped-back lines
  are refused (:class:`biped.robots.planar6.board_link.BoardIdentityError`) before any motor moves.
  Then the start pose: the boards zero their counters at power-up, where the robot was
  placed at its homing pose (the walk's first pose), and report BOOTED until their first
  command; the angles are the homing pose plus the counts. A board without BOOTED (driven
  since its power-up, e.g. by a program that was killed) is refused
  (:class:`biped.robots.planar6.board_link.StartPoseError`, naming each joint's counts).
  A robot that sagged while braked, further than ``start_tolerance_rad`` from the first
  pose, is first moved there by the homing step: a minimum-jerk move at a peak speed of
  ``home_speed_rad_s``, then ``home_settle_s`` at the pose, under the same controller and
  checks as the walk (``home_speed_rad_s = 0`` refuses such a start instead);
- the interrupt module: every tick reads whatever each board has sent and keeps the newest
  frame, counting CRC failures, lost sync and gaps in the frame numbers (``frames_dropped``);
- the desired trajectory: the planned joint trajectory, one sample a tick;
- the joint controllers (PD/PID on duty, eq. 5.4) and PWM generation (duty → compare value),
  each command answering the newest frame of its board (protocol version 3: a board applies
  only commands that answer one of its last three frames);
- data saving: one log row a tick (:class:`biped.hw.datalog.RunLog`).

The loop runs at 100 Hz on absolute deadlines ``t0 + k T`` (no drift: a late tick does not
delay the next deadline; a tick later than a whole period is counted as an overrun, the
skipped ticks are marked in the log and the reference skips to the current deadline's
sample). ``t0`` is set just after the first frames arrived (``phase_guard_s`` later), so each
tick finds the frame the boards sent at their last sample.

Faults, and what the loop does (docs/protocol.md has the table):

- a tick without a fresh frame from a board (corrupted, dropped, stalled): hold — that
  board's last duties go out again (its joints' controllers see its last angles), the other
  board is controlled as usual; counted in ``held_ticks``;
- a board reset that looks like one (silence, an info frame numbered 0, counts near zero):
  its counters are re-referenced on the last angles the board reported (the joints were
  braked during the reboot); counted in ``controller_resets``;
- a clean stop, with duties to 50 % and brakes on every link still open (after its pending
  output is dropped) and the log flushed and closed, on: the end of the trajectory
  (``completed``); no frame from a board for ``link_timeout_s`` (``link_timeout``); a port
  that disappears (``port_lost``); a board that reports its watchdog braked it
  (``board_watchdog``); a board that claims a reset that does not look like one, or answers
  as another board (``board_fault``); the loop itself falling behind by more than
  ``link_timeout_s``, e.g. a paused process (``stalled``); a failing log (``log_error``); a
  tracking error above ``tracking_limit_rad`` (``tracking_error``); Ctrl-C (``interrupted``).
  Only ``completed`` is a success.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory
from biped.hw.datalog import RunLog
from biped.hw.loop_logging import offloaded_logging
from biped.hw.run import LINE_COUNTERS, STOP_REASONS, ProgramConfig, RunResult, line_trouble
from biped.hw.transport import LinkTimeoutError, Transport, TransportError
from biped.robots.planar6.board_link import (
    SYSTEM_CLOCK,
    BoardLink,
    Clock,
    DeadlineClock,
    StartPoseError,
    check_identities,
)
from biped.robots.planar6.protocol import LEG_LEFT, LEG_RIGHT
from biped.sim.closed_loop import JointController

__all__ = [
    "STOP_REASONS",
    "BoardLink",
    "DeadlineClock",
    "ProgramConfig",
    "RunResult",
    "run_planar6",
]

Array = NDArray[np.float64]


def _start(links: Sequence[BoardLink], config: ProgramConfig, log: RunLog, clock: Clock) -> float:
    """Initialisation: empty the links, ask each board who it is, wait for its counts.

    Returns:
        When the last board's first count frame was read [s]; the read polls every
        millisecond, so the deadlines that follow sit just after the boards' frames.
    """
    for link in links:
        link.transport.read()  # stale bytes from before the program started
        link.transport.discard_output()
    begin = clock.monotonic()
    asked = -math.inf
    while True:
        now = clock.monotonic()
        for link in links:
            link.poll(now, log)
        if now - asked >= config.period_s:  # one request a period until the board answers
            asked = now
            for link in links:
                if link.info is None:
                    link.request_info()
        if all(link.info is not None for link in links):
            check_identities(list(links))
            if all(link.newest is not None for link in links):
                return max(link.last_frame_s for link in links)
        if now - begin > config.start_timeout_s:
            # What did answer may still say what is wrong (a wrong board, a looped line).
            for link in links:
                if link.info is not None or link.echoed:
                    check_identities([link])
            waiting = [link for link in links if link.info is None or link.newest is None]
            raise LinkTimeoutError(
                waiting[0].name,
                now - begin,
                "is the emulator running, and is the board's firmware protocol version 3?",
            )
        clock.sleep(0.001)


def _home(
    links: Sequence[BoardLink],
    first_rad: Array,
    joints: Sequence[str],
    config: ProgramConfig,
) -> tuple[Array, Array, float]:
    """The start pose and, where the robot is not at the walk's first pose, the homing step.

    Args:
        links: The links, each with its board's first count frame.
        first_rad: The walk's first pose, the homing pose, in [rad], shape (6,).
        joints: The joints' names, for messages.
        config: Settings (start tolerance, homing speed and settling time).

    Returns:
        The homing step's reference angles [rad] and speeds [rad/s], shape (m, 6) each
        (m = 0 when none is needed), and the largest joint distance from the first pose [rad].

    Raises:
        StartPoseError: A board has been driven since its power-up, or the robot is off the
            first pose and ``home_speed_rad_s`` is 0.
    """
    for i, link in enumerate(links):
        link.home(first_rad[3 * i : 3 * i + 3], tuple(joints[3 * i : 3 * i + 3]))
    q_rad = np.concatenate([link.angles() for link in links])
    delta_rad = first_rad - q_rad
    distance_rad = float(np.max(np.abs(delta_rad)))
    empty = np.zeros((0, 6))
    if distance_rad <= config.start_tolerance_rad:
        return empty, empty, distance_rad
    if config.home_speed_rad_s <= 0.0:
        named = ", ".join(
            f"{j} {math.degrees(q):.1f} deg (first pose {math.degrees(f):.1f})"
            for j, q, f in zip(joints, q_rad, first_rad, strict=True)
        )
        counts = tuple(c for link in links for c in (link.newest.counts if link.newest else ()))
        raise StartPoseError(
            "both boards",
            counts,
            f"the robot is {math.degrees(distance_rad):.1f} deg from the walk's first pose "
            f"(more than {math.degrees(config.start_tolerance_rad):.1f}): {named}; place it "
            "there, or allow the homing step (home_speed_rad_s > 0)",
        )
    # Minimum-jerk move s(u) = 10u^3 - 15u^4 + 6u^5: peak speed 15/8 of the mean.
    period_s = config.period_s
    move = max(2, math.ceil(1.875 * distance_rad / config.home_speed_rad_s / period_s))
    u = np.arange(move) / move
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    ds = 30.0 * u**2 * (1.0 - u) ** 2 / (move * period_s)
    settle = round(config.home_settle_s / period_s)
    q_home = np.vstack([q_rad + np.outer(s, delta_rad), np.tile(first_rad, (settle, 1))])
    dq_home = np.vstack([np.outer(ds, delta_rad), np.zeros((settle, 6))])
    return q_home, dq_home, distance_rad


class _StopError(Exception):
    """Leaves the loop for a clean stop."""

    def __init__(self, reason: str, message: str, event: str) -> None:
        self.reason = reason
        self.message = message
        self.event = event
        super().__init__(message)


def run_planar6(
    transports: Sequence[Transport],
    trajectory: JointTrajectory,
    controller: JointController,
    count_rad: Array,
    config: ProgramConfig | None = None,
    log_path: Path | None = None,
    names: Sequence[str] = ("right-leg controller", "left-leg controller"),
    clock: Clock = SYSTEM_CLOCK,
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
        clock: Time source and sleep (the system's; a virtual one in tests).

    Returns:
        The run; safety stops are reported in it, not raised.

    Raises:
        LinkTimeoutError: A board sent nothing at the start.
        BoardIdentityError: The boards are swapped, duplicated, unknown or outdated, or a
            line is looped back (nothing was commanded).
        StartPoseError: A board has been driven since its power-up, so the pose its
            counts start from is not known (nothing was commanded).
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
        BoardLink(
            name,
            t,
            scale[3 * i : 3 * i + 3],
            leg,
            cfg.reset_silence_s,
            cfg.reset_tolerance_rad,
        )
        for i, (name, t, leg) in enumerate(
            zip(names, transports, (LEG_RIGHT, LEG_LEFT), strict=True)
        )
    ]
    joints = [f"j{i}" for i in range(6)] if not trajectory.joints else list(trajectory.joints)
    columns = ["tick", "t_s", "unix_s", "tick_ms"] + [f"q_ref_{j}" for j in joints]
    columns += [f"q_{j}" for j in joints] + [f"duty_{j}" for j in joints]
    log = RunLog(
        log_path,
        columns,
        ["biped run planar6", f"period_s = {cfg.period_s}"],
        cfg.flush_interval_s,
        background=clock is SYSTEM_CLOCK,
    )
    q_ref, dq_ref = trajectory.q, trajectory.dq
    home_ticks, home_from_rad = 0, 0.0
    q_log = np.full((n, 6), np.nan)
    tick_ms, lateness_ms = np.zeros(n), np.zeros(n)
    trouble = np.zeros((n, 2, len(LINE_COUNTERS)), dtype=np.int64)  # each tick's counters
    done = 0
    reason, message = "completed", ""
    held = 0
    duties = np.full(6, 0.5)
    row = np.zeros(len(columns))
    deadlines: DeadlineClock | None = None
    started_s = math.nan
    try:
        with offloaded_logging():
            first = _start(links, cfg, log, clock)
            q_home, dq_home, home_from_rad = _home(links, trajectory.q[0], joints, cfg)
            home_ticks = q_home.shape[0]
            if home_ticks:
                q_ref = np.vstack([q_home, trajectory.q])
                dq_ref = np.vstack([dq_home, trajectory.dq])
                n = q_ref.shape[0]
                q_log = np.full((n, 6), np.nan)
                tick_ms, lateness_ms = np.zeros(n), np.zeros(n)
                trouble = np.zeros((n, 2, len(LINE_COUNTERS)), dtype=np.int64)
                log.event(
                    f"home:{math.degrees(home_from_rad):.1f}deg:{home_ticks * cfg.period_s:.2f}s"
                )
            controller.reset()
            deadlines = DeadlineClock(cfg.period_s, first + cfg.phase_guard_s, clock)
            started_s = clock.monotonic()
            previous = -math.inf
            while True:
                tick, late = deadlines.wait()
                if tick >= n:
                    break
                begin = clock.monotonic()
                gap = begin - previous
                if gap > cfg.link_timeout_s and math.isfinite(previous):
                    raise _StopError(
                        "stalled",
                        f"the control loop stalled for {gap * 1e3:.0f} ms (more than the "
                        f"{cfg.link_timeout_s * 1e3:.0f} ms link timeout): is the machine "
                        "overloaded, or was the program paused?",
                        f"stalled:{gap * 1e3:.0f}ms",
                    )
                if deadlines.skipped:
                    log.event(f"skipped:{deadlines.skipped}")
                previous = begin
                _tick_links(links, tick, begin, cfg, log)
                for i, link in enumerate(links):
                    trouble[done, i] = _line_counts(link)
                q = np.concatenate([link.angles() for link in links])
                command = controller.step(q_ref[tick], dq_ref[tick], q)
                for i, link in enumerate(links):
                    if link.fresh:
                        duties[3 * i : 3 * i + 3] = command[3 * i : 3 * i + 3]
                if not all(link.fresh for link in links):
                    held += 1
                    for link in links:
                        silent = begin - link.last_frame_s
                        if silent > cfg.link_timeout_s:
                            raise _StopError(
                                "link_timeout",
                                str(LinkTimeoutError(link.name, silent, "is it still on?")),
                                f"link_timeout:{link.name}",
                            )
                for i, link in enumerate(links):
                    try:
                        link.command(duties[3 * i : 3 * i + 3])
                    except TransportError as error:
                        link.alive = False
                        raise _StopError(
                            "port_lost",
                            f"the {link.name} is lost: {error}",
                            f"port_lost:{link.name}",
                        ) from error
                written = clock.monotonic()
                for link in links:
                    link.fresh = False
                q_log[tick] = q
                row[0], row[1], row[2] = tick, tick * cfg.period_s, time.time()
                row[3] = 1e3 * (written - begin)
                row[4:10], row[10:16], row[16:22] = q_ref[tick], q, duties
                log.row(row)
                lateness_ms[done] = 1e3 * late
                # The whole tick, the log row included: what the loop's deadline must hold.
                tick_ms[done] = 1e3 * (clock.monotonic() - begin)
                done += 1
                if log.error is not None:
                    raise _StopError("log_error", log.error, "log_error")
                error_rad = float(np.max(np.abs(q_ref[tick] - q)))
                if error_rad > cfg.tracking_limit_rad:
                    raise _StopError(
                        "tracking_error",
                        f"tracking error {math.degrees(error_rad):.1f} deg at t = "
                        f"{tick * cfg.period_s:.2f} s exceeds the limit of "
                        f"{math.degrees(cfg.tracking_limit_rad):.1f} deg: lower the gains or "
                        "slow the gait",
                        "tracking_error",
                    )
    except _StopError as stop:
        reason, message = stop.reason, stop.message
        log.event(stop.event)
    except KeyboardInterrupt:
        reason, message = "interrupted", "interrupted (Ctrl-C)"
        log.event("interrupted")
    finally:
        for link in links:
            link.stop(cfg.stop_frames)
        log.event(f"stop:{reason}")
        if done:
            worst = int(np.argmax(tick_ms[:done]))
            log.comment(
                f"worst tick {tick_ms[worst]:.3f} ms (tick {worst}), latest start "
                f"{float(np.max(lateness_ms[:done])):.3f} ms after its deadline, overruns "
                f"{0 if deadlines is None else deadlines.overruns}"
            )
        log.close()
    if reason == "completed" and log.error is not None:
        reason, message = "log_error", log.error  # the log could not be closed whole
    counters = _counters(links, held, 0 if deadlines is None else deadlines.overruns)
    talked_s = done * cfg.period_s if math.isfinite(started_s) else 0.0
    window = round(1.0 / cfg.period_s)  # the last second's ticks
    totals = [_line_counts(link) for link in links]
    before = trouble[done - window] if done > window else np.zeros_like(trouble[0])
    line = line_trouble(
        [(link.name, _named(total)) for link, total in zip(links, totals, strict=True)],
        talked_s,
        [_named(np.subtract(total, base)) for total, base in zip(totals, before, strict=True)],
        min(window, done) * cfg.period_s,
    )
    if line and reason != "completed":
        message = f"{message}; {line}"
    ticks_run = np.flatnonzero(np.isfinite(q_log[:, 0]))
    return RunResult(
        ticks=done,
        stop_reason=reason,
        message=message,
        t=np.asarray(ticks_run * cfg.period_s, dtype=np.float64),
        q_ref=q_ref[ticks_run],
        q=q_log[ticks_run],
        tick_ms=tick_ms[:done],
        lateness_ms=lateness_ms[:done],
        counters=counters,
        events=tuple(log.events),
        log_path=log_path,
        home_ticks=home_ticks,
        home_from_deg=math.degrees(home_from_rad),
        line=line,
    )


def _tick_links(
    links: Sequence[BoardLink], tick: int, now_s: float, cfg: ProgramConfig, log: RunLog
) -> None:
    """The interrupt module's part of a tick: read every link, stop on what they report."""
    for link in links:
        try:
            link.poll(now_s, log)
        except TransportError as error:
            link.alive = False
            raise _StopError(
                "port_lost", f"the {link.name} is lost: {error}", f"port_lost:{link.name}"
            ) from error
    for link in links:
        if link.fault:
            raise _StopError("board_fault", link.fault + ": stopped", "board_fault")
        if not link.armed and tick * cfg.period_s > cfg.link_timeout_s:
            raise _StopError(
                "board_fault",
                f"the {link.name} does not take this program's commands (still "
                f"braked after {tick * cfg.period_s * 1e3:.0f} ms): stopped",
                f"board_fault:{link.name}",
            )
        if link.watchdog:
            raise _StopError(
                "board_watchdog",
                f"the {link.name} reports that its watchdog braked its motors (no "
                "fresh command for its watchdog time): check the link",
                f"board_watchdog:{link.name}",
            )


def _line_counts(link: BoardLink) -> tuple[int, int, int, int, int, int]:
    """One link's line counters, in the order of :data:`biped.hw.run.LINE_COUNTERS`."""
    parsed = link.parser.counters
    counts = link.counts
    return (
        parsed.bad_crc,
        parsed.sync_lost,
        parsed.bytes_skipped,
        counts["dropped"],
        counts["link_error"],
        counts["no_command"],
    )


def _named(counts: Sequence[int] | NDArray[np.int64]) -> dict[str, int]:
    return {key: int(c) for (key, _, _), c in zip(LINE_COUNTERS, counts, strict=True)}


def _counters(links: Sequence[BoardLink], held: int, overruns: int) -> dict[str, int]:
    total = {
        "frames_bad_crc": sum(link.parser.counters.bad_crc for link in links),
        "frames_dropped": sum(link.counts["dropped"] for link in links),
        "sync_lost": sum(link.parser.counters.sync_lost for link in links),
        "bytes_skipped": sum(link.parser.counters.bytes_skipped for link in links),
        "frames_received": sum(link.parser.counters.frames for link in links),
        "held_ticks": held,
        "overruns": overruns,
        "controller_resets": sum(link.counts["resets"] for link in links),
        "commands_missed": sum(link.counts["no_command"] for link in links),
        "link_errors_reported": sum(link.counts["link_error"] for link in links),
        "watchdog_reports": sum(link.counts["watchdog"] for link in links),
    }
    return total
