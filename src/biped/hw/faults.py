"""Fault injection on a transport: what a noisy, flaky or unplugged serial link does.

:class:`FaultyTransport` wraps any :class:`biped.hw.transport.Transport` and, as its
:class:`FaultPlan` says,

- corrupts received bytes (each byte, with ``corrupt_probability``, gets one random bit
  flipped: line noise hits single bits);
- drops written frames (each ``write`` is one frame; with ``drop_probability`` it never
  reaches the line);
- stalls: for ``stall_s`` from ``stall_at_s`` nothing is read (bytes wait in the driver) and
  writes are held back, then everything goes through at once (a USB adapter that hangs);
- disappears at ``vanish_at_s``: every later read or write raises
  :class:`biped.hw.transport.TransportError` (the cable is pulled).

Times count from the wrapper's construction. Every injected fault is counted in
:class:`FaultCounters` and logged to the ``biped.hw.faults`` logger. A board reset is a
fault of the emulator, not of the line: :meth:`biped.hw.emulator.BoardsEmulator.reset_board`.
Wrapped around the emulator's side, drops hit the boards' frames (the PC counts them as
``frames_dropped``); around the PC's side, corruption hits what the PC reads (``frames_bad_crc``)
and drops hit the commands (the boards report them, ``commands_missed``).
"""

from __future__ import annotations

import logging
import math
import random
import time
from collections.abc import Callable
from dataclasses import dataclass

from biped.errors import ValidationError
from biped.hw.transport import Transport, TransportError

__all__ = ["FaultCounters", "FaultPlan", "FaultyTransport"]

LOGGER = logging.getLogger("biped.hw.faults")


@dataclass(frozen=True)
class FaultPlan:
    """Which faults to inject.

    Attributes:
        corrupt_probability: Chance that a received byte is corrupted, in [0, 1].
        drop_probability: Chance that a written frame is lost, in [0, 1].
        stall_at_s: Start of a stall in [s] after construction; None for no stall.
        stall_s: Length of the stall in [s].
        vanish_at_s: When the port disappears in [s]; None for never.
        seed: Seed of the random faults (runs are repeatable).
    """

    corrupt_probability: float = 0.0
    drop_probability: float = 0.0
    stall_at_s: float | None = None
    stall_s: float = 0.05
    vanish_at_s: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("corrupt_probability", "drop_probability"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ValidationError(name, value, "a probability in [0, 1]")
        if not (math.isfinite(self.stall_s) and self.stall_s >= 0.0):
            raise ValidationError("stall_s", self.stall_s, "a time >= 0 s")
        for name in ("stall_at_s", "vanish_at_s"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValidationError(name, value, "a time >= 0 s or None")


@dataclass
class FaultCounters:
    """Faults injected so far.

    Attributes:
        bytes_corrupted: Received bytes with a flipped bit.
        frames_dropped: Written frames thrown away.
        stalls: Stalls that began.
        vanished: Whether the port has disappeared.
    """

    bytes_corrupted: int = 0
    frames_dropped: int = 0
    stalls: int = 0
    vanished: bool = False


class FaultyTransport:
    """A transport that injects the faults of a :class:`FaultPlan`.

    Args:
        inner: The real transport.
        plan: The faults.
        clock: Time source in [s] (``time.monotonic``).
    """

    def __init__(
        self, inner: Transport, plan: FaultPlan, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.inner = inner
        self.plan = plan
        self.counters = FaultCounters()
        self._clock = clock
        self._t0 = clock()
        self._random = random.Random(plan.seed)
        self._held: list[bytes] = []
        self._stalling = False

    @property
    def name(self) -> str:
        """The inner transport's name."""
        return self.inner.name

    def fileno(self) -> int:
        """The inner transport's descriptor."""
        return self.inner.fileno()

    def _check(self) -> bool:
        """Raise once vanished; return whether a stall is on."""
        elapsed = self._clock() - self._t0
        plan = self.plan
        if plan.vanish_at_s is not None and elapsed >= plan.vanish_at_s:
            if not self.counters.vanished:
                self.counters.vanished = True
                LOGGER.warning("port %s disappeared", self.name)
            raise TransportError(self.name, f"port {self.name} disappeared: is it plugged in?")
        stalling = plan.stall_at_s is not None and (
            plan.stall_at_s <= elapsed < plan.stall_at_s + plan.stall_s
        )
        if stalling and not self._stalling:
            self.counters.stalls += 1
            LOGGER.warning("port %s stalls for %.0f ms", self.name, 1e3 * plan.stall_s)
        self._stalling = stalling
        return stalling

    def read(self) -> bytes:
        """The inner read, with corruption; nothing during a stall."""
        if self._check():
            return b""
        data = self.inner.read()
        p = self.plan.corrupt_probability
        if not data or p <= 0.0:
            return data
        out = bytearray(data)
        for i in range(len(out)):
            if self._random.random() < p:
                out[i] ^= 1 << self._random.randrange(8)
                self.counters.bytes_corrupted += 1
                LOGGER.info("corrupted a byte from %s", self.name)
        return bytes(out)

    def write(self, data: bytes) -> None:
        """The inner write, unless the frame is dropped or a stall holds it back.

        Args:
            data: One frame.
        """
        if self._check():
            self._held.append(data)
            return
        for frame in self._held:
            self.inner.write(frame)
        self._held.clear()
        if self._random.random() < self.plan.drop_probability:
            self.counters.frames_dropped += 1
            LOGGER.info("dropped a frame to %s", self.name)
            return
        self.inner.write(data)

    def discard_output(self) -> None:
        """Drop held-back frames and the inner transport's pending output."""
        self._held.clear()
        self._check()
        self.inner.discard_output()

    def close(self) -> None:
        """Close the inner transport."""
        self.inner.close()
