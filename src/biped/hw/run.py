"""A run of a PC control program on the boards: its settings, stop reasons and result.

Shared by every robot's PC program (planar6's leg boards, spatial10's master).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError

__all__ = [
    "EVENT_COUNTERS",
    "LINE_COUNTERS",
    "STOP_REASONS",
    "ProgramConfig",
    "RunResult",
    "line_trouble",
]

Array = NDArray[np.float64]

STOP_REASONS = (
    "completed",
    "interrupted",
    "tracking_error",
    "link_timeout",
    "port_lost",
    "board_watchdog",
    "board_fault",
    "board_braked",
    "board_stalled",
    "incomplete",
    "stalled",
    "log_error",
)
"""Every stop reason a run reports; only ``completed`` is a success."""


EVENT_COUNTERS = {
    "frames_bad_crc": "bad CRC",
    "sync_lost": "sync lost",
    "frames_dropped": "dropped frames",
    "held_ticks": "held ticks (no fresh frame)",
    "controller_resets": "board resets",
    "commands_missed": "commands missed",
    "link_errors_reported": "link errors reported",
    "watchdog_reports": "watchdog reports",
    "overruns": "overruns",
    "bytes_skipped": "bytes skipped",
}
"""The counters of a run that count faults of the link or the boards, by name, with the
label ``biped run`` prints them under, in that order (the others, such as
``frames_received``, count what went right)."""


LINE_COUNTERS = (
    ("frames_bad_crc", "bad CRC toward the PC", "bad CRC toward the PC"),
    ("sync_lost", "resync toward the PC", "resyncs toward the PC"),
    ("bytes_skipped", "byte skipped toward the PC", "bytes skipped toward the PC"),
    ("frames_dropped", "frame lost toward the PC", "frames lost toward the PC"),
    ("link_errors_reported", "period the board saw bad bytes", "periods the board saw bad bytes"),
    ("commands_missed", "period the board got no command", "periods the board got no command"),
)
"""The counters of one link that say what the line did (name, then the words of
:func:`line_trouble` for one and for more): what the PC saw in the bytes toward it, then
what the board reports of the bytes toward it (its LINK_ERROR and NO_COMMAND status bits)."""


def line_trouble(
    links: Sequence[tuple[str, Mapping[str, int]]],
    duration_s: float,
    recent: Sequence[Mapping[str, int]] | None = None,
    recent_s: float = 1.0,
) -> str:
    """What went wrong on each line, in counts and per second; empty when nothing did.

    Args:
        links: Each link's name and its counters over the run (:data:`LINE_COUNTERS`' names).
        duration_s: How long the run talked to the boards in [s].
        recent: Each link's counters over the run's last ``recent_s`` (the same order as
            ``links``); None to leave them out.
        recent_s: The span of ``recent`` in [s].

    Returns:
        E.g. ``"line trouble in 3.9 s: left-leg controller: 11 periods the board got no
        command (2.8/s; 11 in the last 1.0 s)"``.
    """
    span_s = max(duration_s, 1e-3)
    parts = []
    for i, (name, counters) in enumerate(links):
        found = []
        for key, one, more in LINE_COUNTERS:
            count = counters.get(key, 0)
            if count <= 0:
                continue
            last = (
                "" if recent is None else f"; {recent[i].get(key, 0)} in the last {recent_s:.1f} s"
            )
            found.append(f"{count} {one if count == 1 else more} ({count / span_s:.1f}/s{last})")
        if found:
            parts.append(f"{name}: {', '.join(found)}")
    if not parts:
        return ""
    return f"line trouble in {duration_s:.1f} s: " + "; ".join(parts)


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
        reset_silence_s: Shortest silence before a board's info frame that is taken as a
            reboot [s] (a board is silent for 65 ms while it boots).
        reset_tolerance_rad: Largest joint motion from the reboot pose to the first frame
            after it that is taken as a reboot [rad] (the joints are braked meanwhile).
        finish_margin_s: spatial10: how long after the walk's planned end the PC waits for
            the master's DONE before it stops the run as incomplete [s].
        start_tolerance_rad: planar6: largest distance of a joint from the walk's first
            pose at the start that the walk may begin from without homing [rad].
        home_speed_rad_s: planar6: peak joint speed of the homing step that moves a robot
            which is further from the walk's first pose than ``start_tolerance_rad`` (it
            sagged while braked) to that pose [rad/s]; 0 refuses such a start instead.
        home_settle_s: planar6: how long the homing step holds the first pose before the
            walk begins [s].
    """

    period_s: float = 0.01
    tracking_limit_rad: float = math.radians(45.0)
    link_timeout_s: float = 0.1
    start_timeout_s: float = 2.0
    phase_guard_s: float = 0.001
    flush_interval_s: float = 0.25
    stop_frames: int = 3
    reset_silence_s: float = 0.04
    reset_tolerance_rad: float = math.radians(5.0)
    finish_margin_s: float = 1.0
    start_tolerance_rad: float = math.radians(5.0)
    home_speed_rad_s: float = math.radians(30.0)
    home_settle_s: float = 0.5

    def __post_init__(self) -> None:
        for name in (
            "finish_margin_s",
            "period_s",
            "tracking_limit_rad",
            "link_timeout_s",
            "start_timeout_s",
            "reset_silence_s",
            "reset_tolerance_rad",
            "start_tolerance_rad",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValidationError(name, value, "a number > 0")
        if not 0.0 <= self.phase_guard_s < self.period_s:
            raise ValidationError("phase_guard_s", self.phase_guard_s, "in [0, period_s)")
        for name in ("home_speed_rad_s", "home_settle_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValidationError(name, value, "a number >= 0")
        if self.stop_frames < 1:
            raise ValidationError("stop_frames", self.stop_frames, "an integer >= 1")


@dataclass(frozen=True)
class RunResult:
    """What a run did.

    Attributes:
        ticks: Control ticks run.
        stop_reason: One of :data:`STOP_REASONS`; only ``completed`` is a success.
        message: The stop's explanation (empty when completed).
        t: Time of each tick from the start in [s], shape (ticks,).
        q_ref: Reference angles in [rad], shape (ticks, k).
        q: Measured angles in [rad] (NaN where no frame had come yet), shape (ticks, k).
        tick_ms: Duration of each tick, read → control → write, in [ms], shape (ticks,).
        lateness_ms: How late each tick started after its deadline in [ms], shape (ticks,).
        counters: Fault and link counters by name.
        events: Events in order (also in the log).
        log_path: The log file, if any.
        home_ticks: planar6: ticks of the homing step before the walk (0: none; they are
            the first ``home_ticks`` of ``t``, ``q_ref`` and ``q``).
        home_from_deg: planar6: largest distance of a joint from the walk's first pose
            when the run began in [deg].
        line: What went wrong on the lines (:func:`line_trouble`); empty when nothing.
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
    home_ticks: int = 0
    home_from_deg: float = 0.0
    line: str = ""

    @property
    def p99_tick_ms(self) -> float:
        """99th percentile of the tick duration in [ms]."""
        return float(np.percentile(self.tick_ms, 99)) if self.tick_ms.size else 0.0

    @property
    def worst_tick_ms(self) -> float:
        """Longest tick in [ms] (0 when none ran)."""
        return float(np.max(self.tick_ms)) if self.tick_ms.size else 0.0

    @property
    def worst_lateness_ms(self) -> float:
        """Latest start of a tick after its deadline in [ms] (0 when none ran)."""
        return float(np.max(self.lateness_ms)) if self.lateness_ms.size else 0.0

    @property
    def max_tracking_error_deg(self) -> float:
        """Largest |reference - measured| over joints and ticks in [deg]."""
        error = np.abs(self.q_ref - self.q)
        return float(np.degrees(np.nanmax(error))) if np.isfinite(error).any() else 0.0

    def event_counts(self) -> list[tuple[str, int]]:
        """Each fault counter the run's program keeps (:data:`EVENT_COUNTERS`), as
        (label, count), zeros included."""
        return [
            (label, self.counters[name])
            for name, label in EVENT_COUNTERS.items()
            if name in self.counters
        ]

    def as_dict(self) -> dict[str, object]:
        """The figures of ``biped run --json``."""
        return {
            "ticks": self.ticks,
            "frames_bad_crc": self.counters.get("frames_bad_crc", 0),
            "frames_dropped": self.counters.get("frames_dropped", 0),
            "p99_tick_ms": self.p99_tick_ms,
            "worst_tick_ms": self.worst_tick_ms,
            "worst_lateness_ms": self.worst_lateness_ms,
            "home_ticks": self.home_ticks,
            "home_from_deg": self.home_from_deg,
            "line": self.line,
            "max_tracking_error_deg": self.max_tracking_error_deg,
            "stop_reason": self.stop_reason,
            "message": self.message,
            "counters": dict(self.counters),
            "log": None if self.log_path is None else str(self.log_path),
        }
