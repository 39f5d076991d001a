"""A virtual-time bench: the PC program and the emulated leg boards on one clock, one thread.

:class:`VirtualBench` holds a robot's emulator built without ptys (planar6's leg boards,
:class:`biped.robots.planar6.emulator.Planar6Emulator`, a :class:`biped.hw.emulator.BoardsEmulator`)
and gives the PC program (:func:`biped.robots.planar6.program.run_planar6`) two
:class:`VirtualPort` transports and a :class:`VirtualClock`. When the program sleeps, the
bench advances: the boards sample at their deadlines, frames reach the PC when their last
byte has crossed the wire (:class:`biped.hw.transport.WireClock`, in the boards). Nothing
waits on the wall clock, so tick counts, command ages and latencies are exact and the same
on an idle or a loaded machine; the PC's computing takes no time.

A port stands for the PC's serial driver: what the PC writes is queued on the line and
leaves at the line rate, and :meth:`VirtualPort.discard_output` drops what has not left,
as ``tcflush`` does on a UART. (Over ptys, ``biped emulate`` takes the bytes off the pty
at once and queues them itself, so a flush on the PC's side cannot reach them there.)

Faults and attacks are scheduled at virtual times: bytes written toward a board by someone
else (:meth:`VirtualBench.inject_down`), bytes toward the PC (:meth:`VirtualBench.inject_up`),
a board reset, a paused PC (:meth:`VirtualBench.pause_pc`). Every sample's PWM state of
every board is recorded (:attr:`VirtualBench.trace`), so a test can tell what the motors did
after the PC's last command.
"""

from __future__ import annotations

import heapq
import itertools
import random
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

from biped.errors import ValidationError
from biped.hw.emulator import BoardsEmulator, Emulator
from biped.hw.transport import TransportError

__all__ = ["BoardSample", "VirtualBench", "VirtualClock", "VirtualPort"]


@dataclass(frozen=True)
class BoardSample:
    """One board's outputs after one sample.

    Attributes:
        t_s: Time of the sample in [s].
        board: 0 right leg, 1 left leg.
        levels: PWM compare values.
        brake: Brake bits.
        applied: Whether a fresh command was latched at this sample.
    """

    t_s: float
    board: int
    levels: tuple[int, int, int]
    brake: int
    applied: bool

    @property
    def driving(self) -> bool:
        """Whether any motor is driven (not braked) at a duty other than 50 %."""
        return any(not (self.brake >> j) & 1 and self.levels[j] != 128 for j in range(3))


class VirtualClock:
    """The bench's clock: reading it returns virtual time; sleeping advances the bench.

    Args:
        bench: The bench it belongs to.
    """

    def __init__(self, bench: VirtualBench) -> None:
        self._bench = bench

    def monotonic(self) -> float:
        """Virtual time [s] (a pause due now passes first, with the boards running)."""
        self._bench._pause_due()
        return self._bench.t

    def sleep(self, seconds: float) -> None:
        """Advance the bench.

        Args:
            seconds: How long in [s].
        """
        self._bench.advance_to(self._bench.t + max(0.0, seconds))


class VirtualPort:
    """The PC's end of one board's link on the bench.

    Args:
        bench: The bench.
        link: Index of the board.
    """

    def __init__(self, bench: VirtualBench, link: int) -> None:
        self._bench = bench
        self._link = link
        self.inbox: deque[tuple[float, bytes]] = deque()
        self.closed = False
        self.written = 0

    @property
    def name(self) -> str:
        """A name like a device path."""
        return f"/dev/virtual{self._link}"

    def fileno(self) -> int:
        """No descriptor: the bench is not waited on with ``select``."""
        return -1

    def read(self) -> bytes:
        """The bytes that have arrived by now."""
        if self.closed:
            raise TransportError(self.name, f"port {self.name} is closed")
        now = self._bench.t
        chunks = []
        while self.inbox and self.inbox[0][0] <= now:
            chunks.append(self.inbox.popleft()[1])
        return b"".join(chunks)

    def write(self, data: bytes) -> None:
        """Queue bytes on the line toward the board.

        Args:
            data: The bytes.
        """
        if self.closed:
            raise TransportError(self.name, f"port {self.name} is closed")
        self.written += len(data)
        self._bench.emulator._receive(self._link, self._bench._corrupt(data), self._bench.t)

    def discard_output(self) -> None:
        """Drop the bytes not yet on the wire."""
        if self.closed:
            raise TransportError(self.name, f"port {self.name} is closed")
        self._bench.emulator.discard_pending(self._link, self._bench.t)

    def close(self) -> None:
        """Close (idempotent)."""
        self.closed = True


class VirtualBench:
    """Emulated boards and their plant, stepped on a virtual clock.

    Args:
        emulator: An emulator made with ``open_ptys=False``: boards on one plant
            (:class:`~biped.hw.emulator.BoardsEmulator`, planar6's two leg boards, whose
            outputs :attr:`trace` records and whose frames ``drop_up`` drops) or
            spatial10's master (:class:`~biped.robots.spatial10.emulator.
            Spatial10Emulator`).
        corrupt_down: Chance that a byte the PC writes has one bit flipped, in [0, 1].
        drop_up: Chance that a board's frame never reaches the PC, in [0, 1].
        seed: Seed of the random faults (runs are repeatable).
    """

    def __init__(
        self,
        emulator: Emulator,
        corrupt_down: float = 0.0,
        drop_up: float = 0.0,
        seed: int = 0,
    ) -> None:
        if emulator.transports:
            raise ValidationError("emulator", emulator.ports, "one made with open_ptys=False")
        for name, value in (("corrupt_down", corrupt_down), ("drop_up", drop_up)):
            if not 0.0 <= value <= 1.0:
                raise ValidationError(name, value, "a probability in [0, 1]")
        self.emulator = emulator
        self.corrupt_down = corrupt_down
        self.drop_up = drop_up
        self.dropped_up = 0
        self._random = random.Random(seed)
        self.t = 0.0
        self._k = 0
        self.ports = [VirtualPort(self, i) for i in range(len(emulator.names))]
        self.clock = VirtualClock(self)
        self._events: list[tuple[float, int, Callable[[], None]]] = []
        self._order = itertools.count()
        self._pauses: list[tuple[float, float]] = []
        self.trace: list[BoardSample] = []
        emulator._start(0.0)

    def at(self, t_s: float, action: Callable[[], None]) -> None:
        """Run ``action`` at virtual time ``t_s`` (before a sample due then).

        Args:
            t_s: When, in [s].
            action: Called once.
        """
        heapq.heappush(self._events, (t_s, next(self._order), action))

    def inject_down(self, link: int, data: bytes, t_s: float) -> None:
        """Someone else writes ``data`` toward board ``link`` at ``t_s`` (it queues on the line).

        Args:
            link: The board.
            data: The bytes.
            t_s: When, in [s].
        """
        self.at(t_s, lambda: self.emulator._receive(link, data, self.t))

    def inject_up(self, link: int, data: bytes, t_s: float) -> None:
        """Bytes toward the PC on link ``link`` that arrive at ``t_s``.

        Args:
            link: The link.
            data: The bytes.
            t_s: When, in [s].
        """
        self.at(t_s, lambda: self.ports[link].inbox.append((self.t, data)))

    def reset_board(self, link: int, t_s: float) -> None:
        """Reset board ``link`` at ``t_s``.

        Args:
            link: The board.
            t_s: When, in [s].
        """
        emulator = self.emulator
        if not isinstance(emulator, BoardsEmulator):
            raise ValidationError(
                "emulator", type(emulator).__name__, "boards on one plant (planar6's leg boards)"
            )
        self.at(t_s, lambda: emulator.boards[link].reset(self.t))

    def pause_pc(self, at_s: float, duration_s: float) -> None:
        """The PC program stops for ``duration_s`` the first time it reads the clock after
        ``at_s`` (the boards go on meanwhile).

        Args:
            at_s: When, in [s].
            duration_s: How long, in [s].
        """
        self._pauses.append((at_s, duration_s))
        self._pauses.sort()

    def _corrupt(self, data: bytes) -> bytes:
        if self.corrupt_down <= 0.0:
            return data
        out = bytearray(data)
        for i in range(len(out)):
            if self._random.random() < self.corrupt_down:
                out[i] ^= 1 << self._random.randrange(8)
        return bytes(out)

    def _pause_due(self) -> None:
        while self._pauses and self._pauses[0][0] <= self.t:
            _, duration = self._pauses.pop(0)
            self.advance_to(self.t + duration)

    def advance_to(self, t_s: float) -> None:
        """Run the boards up to ``t_s``: events and samples in time order.

        Args:
            t_s: The time to reach, in [s].
        """
        period = self.emulator.period_s
        while True:
            sample_s = self._k * period
            event_s = self._events[0][0] if self._events else float("inf")
            if min(sample_s, event_s) > t_s:
                break
            if event_s <= sample_s:
                self.t = max(self.t, event_s)
                heapq.heappop(self._events)[2]()
                continue
            self.t = max(self.t, sample_s)
            self._sample()
        self.t = max(self.t, t_s)

    def _sample(self) -> None:
        emulator = self.emulator
        if not isinstance(emulator, BoardsEmulator):
            for link, frame, when in emulator._sample(self.t):
                self.ports[link].inbox.append((when, frame))
            self._k += 1
            return
        before = [sum(b.counters.delay_periods.values()) for b in emulator.boards]
        for link, frame, when in emulator._sample(self.t):
            if self.drop_up > 0.0 and self._random.random() < self.drop_up:
                self.dropped_up += 1
                continue
            self.ports[link].inbox.append((when, frame))
        for i, board in enumerate(emulator.boards):
            applied = sum(board.counters.delay_periods.values()) > before[i]
            levels = tuple(board.pwm.levels)
            self.trace.append(
                BoardSample(self.t, i, (levels[0], levels[1], levels[2]), board.pwm.brake, applied)
            )
        self._k += 1
