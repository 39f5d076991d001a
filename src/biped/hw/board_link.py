"""The PC's side of the links: a clock on absolute deadlines and one board's link.

:class:`DeadlineClock` ticks at ``t0 + k T`` (seed 000 §2.3.2's 100 Hz loop) without drift.
:class:`BoardLink` reads one planar6 board: it parses its up frames, counts sequence gaps,
reads its status bits and turns its counters into joint angles, re-referencing them when the
board has reset (see :mod:`biped.hw.control_program` for what the loop does with them).
"""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import NDArray

from biped.hw.datalog import RunLog
from biped.hw.protocol import (
    STATUS_BOOTED,
    STATUS_LINK_ERROR,
    STATUS_NO_COMMAND,
    STATUS_WATCHDOG,
    DownFrame,
    UpFrame,
    up_parser,
)
from biped.hw.transport import Transport, TransportError

__all__ = ["BoardLink", "DeadlineClock"]

Array = NDArray[np.float64]


class DeadlineClock:
    """Ticks at ``t0 + k T`` on the monotonic clock, skipping deadlines already past.

    Args:
        period_s: The period T in [s].
        t0_s: Time of tick 0 on ``time.monotonic()`` in [s].
    """

    def __init__(self, period_s: float, t0_s: float) -> None:
        self.period_s = period_s
        self.t0_s = t0_s
        self.k = -1
        self.overruns = 0

    def wait(self) -> tuple[int, float]:
        """Sleep until the next deadline; return its index and the lateness in [s]."""
        k = self.k + 1
        now = time.monotonic()
        behind = math.floor((now - self.t0_s) / self.period_s)
        if behind > k:  # the deadline of tick k went by more than a period ago
            self.overruns += behind - k
            k = behind
        deadline = self.t0_s + k * self.period_s
        if deadline > now:
            time.sleep(deadline - now)
        self.k = k
        return k, time.monotonic() - deadline


class BoardLink:
    """The PC's side of one board: its port, its parser, its counters, its angles.

    Args:
        name: The board, for messages.
        transport: Its port.
        count_rad: Joint angle of one count of each of its motors in [rad], shape (3,).
    """

    def __init__(self, name: str, transport: Transport, count_rad: Array) -> None:
        self.name = name
        self.transport = transport
        self.count_rad = np.asarray(count_rad, dtype=float)
        self.parser = up_parser()
        self.newest: UpFrame | None = None
        self.fresh = False
        self.last_frame_s = -math.inf
        self.offset_rad = np.zeros(3)
        self.commanded = False
        self.alive = True
        self.counts = {"dropped": 0, "resets": 0, "no_command": 0, "link_error": 0, "watchdog": 0}

    def angles(self) -> Array:
        """Joint angles of the newest frame in [rad], shape (3,)."""
        counts = np.zeros(3) if self.newest is None else np.array(self.newest.counts, float)
        result: Array = self.offset_rad + counts * self.count_rad
        return result

    def home(self, q_rad: Array) -> None:
        """Take the newest counts as the angles ``q_rad`` (standstill at the start pose).

        Args:
            q_rad: The angles in [rad], shape (3,).
        """
        counts = np.zeros(3) if self.newest is None else np.array(self.newest.counts, float)
        self.offset_rad = np.asarray(q_rad, dtype=float) - counts * self.count_rad

    def poll(self, now_s: float, log: RunLog) -> None:
        """Read the port and take in every complete frame.

        Args:
            now_s: Time of the read in [s].
            log: Where events go.

        Raises:
            TransportError: The port has gone.
        """
        before = (self.parser.counters.bad_crc, self.parser.counters.sync_lost)
        frames = self.parser.feed(self.transport.read())
        if self.parser.counters.bad_crc > before[0]:
            log.event(f"bad_crc:{self.name}")
        if self.parser.counters.sync_lost > before[1]:
            log.event(f"sync_lost:{self.name}")
        for frame in frames:
            self._take(frame, log)
            self.last_frame_s = now_s
            self.fresh = True

    def _take(self, frame: UpFrame, log: RunLog) -> None:
        previous = self.newest
        if frame.status & STATUS_BOOTED and self.commanded and previous is not None:
            # The board restarted: its counters are zero at the pose it rebooted in.
            last = self.angles()
            self.newest = frame
            self.home(last)
            self.commanded = False
            self.counts["resets"] += 1
            log.event(f"reset:{self.name}")
            return
        if previous is not None:
            gap = (frame.seq - previous.seq - 1) % 16
            if gap:
                self.counts["dropped"] += gap
                log.event(f"dropped:{self.name}:{gap}")
        if not frame.status & STATUS_BOOTED:
            self.commanded = True
        for bit, key in (
            (STATUS_NO_COMMAND, "no_command"),
            (STATUS_LINK_ERROR, "link_error"),
            (STATUS_WATCHDOG, "watchdog"),
        ):
            if frame.status & bit and self.commanded:
                self.counts[key] += 1
        self.newest = frame

    def send(self, frame: DownFrame) -> None:
        """Write a frame (nothing once the port has gone).

        Args:
            frame: The frame.
        """
        if self.alive:
            self.transport.write(frame.encode())

    def stop(self, frames: int) -> None:
        """Send the stop frame ``frames`` times; ignore a port that has gone.

        Args:
            frames: Repetitions.
        """
        seq = 0 if self.newest is None else self.newest.seq
        for _ in range(frames):
            try:
                self.send(DownFrame.stop(seq))
            except TransportError:
                self.alive = False
                return
