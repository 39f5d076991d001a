"""Where a PC program reads the time and waits, and the deadline loop it runs on.

:class:`Clock` is the system's (:data:`SYSTEM_CLOCK`) or a virtual one
(:class:`biped.hw.virtual.VirtualClock`); :class:`DeadlineClock` ticks a control loop at
``t0 + k T`` on either. Shared by every robot's PC program.
"""

from __future__ import annotations

import math
import time
from typing import Protocol

__all__ = ["SYSTEM_CLOCK", "Clock", "DeadlineClock"]


class Clock(Protocol):
    """Where the PC program reads the time and waits: the system's, or a virtual one."""

    def monotonic(self) -> float:
        """Seconds on a clock that never goes back [s]."""
        ...

    def sleep(self, seconds: float) -> None:
        """Wait.

        Args:
            seconds: How long in [s].
        """
        ...


class _SystemClock:
    """``time.monotonic`` and ``time.sleep``."""

    def monotonic(self) -> float:
        """``time.monotonic()`` [s]."""
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        """``time.sleep``.

        Args:
            seconds: How long in [s].
        """
        time.sleep(seconds)


SYSTEM_CLOCK: Clock = _SystemClock()
"""The operating system's monotonic clock."""


class DeadlineClock:
    """Ticks at ``t0 + k T`` on a monotonic clock, skipping deadlines already past.

    Args:
        period_s: The period T in [s].
        t0_s: Time of tick 0 on ``clock`` in [s].
        clock: The time source (the system's by default).
    """

    def __init__(self, period_s: float, t0_s: float, clock: Clock = SYSTEM_CLOCK) -> None:
        self.period_s = period_s
        self.t0_s = t0_s
        self.clock = clock
        self.k = -1
        self.overruns = 0
        self.skipped = 0

    def wait(self) -> tuple[int, float]:
        """Sleep until the next deadline; return its index and the lateness in [s].

        :attr:`skipped` tells how many deadlines this call passed over (0 when on time).
        """
        k = self.k + 1
        now = self.clock.monotonic()
        behind = math.floor((now - self.t0_s) / self.period_s)
        self.skipped = 0
        if behind > k:  # the deadline of tick k went by more than a period ago
            self.skipped = behind - k
            self.overruns += behind - k
            k = behind
        deadline = self.t0_s + k * self.period_s
        if deadline > now:
            self.clock.sleep(deadline - now)
        self.k = k
        return k, self.clock.monotonic() - deadline
