"""Emulated microcontrollers on pseudo-terminals, over a plant, in real time.

``biped emulate ROBOT`` opens one pty per microcontroller that talks to the PC and prints
the paths; ``biped run ROBOT --port PATH …`` then drives them as it would drive real boards.
Each robot's hardware stack builds its emulator on the loop of this module
(:meth:`biped.robots.robot.Robot.hardware`): planar6's two leg boards on one plant
(:class:`BoardsEmulator`, :mod:`biped.robots.planar6.emulator`), spatial10's master and its
slaves behind one link (:mod:`biped.robots.spatial10.emulator`), which runs its 1 ms
samples in bursts of ten every 10 ms of wall time, since a Python thread cannot be woken
every millisecond reliably on a loaded machine; the link sees the timing of the bursts.

The loop runs on absolute deadlines; between samples it waits in ``select`` for bytes from
the PC, stamps them on arrival and lets the firmware see them only once their wire time has
passed; frames to the PC are written when their last byte would have arrived. A sample that
is late by more than a period is still run (the plant must not fall behind real time) and
counted in ``late_samples``.

The boards' plant runs from the emulator's start, before any PC program: braked legs sag
under gravity meanwhile (planar6's knees from 51.7 deg to about 1 deg in 2 s).
:meth:`BoardsEmulator.record_plant` logs the plant's own angles (``biped emulate --log``),
so that what a PC program believed can be set against what the joints did.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import select
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.hw.datalog import RunLog
from biped.hw.transport import Transport, TransportError, open_pty
from biped.hw.truth import plant_columns
from biped.sim.plant import Measurement, Plant

__all__ = ["PLANTS", "Board", "BoardsEmulator", "Emulator"]

Array = NDArray[np.float64]

PLANTS: tuple[str, ...] = ("joint", "mujoco")
"""Plant back ends: the joint-level plant, or MuJoCo's where it exists."""

LOGGER = logging.getLogger("biped.hw.emulator")

# Longest wait in select [s], so that a stop request is seen promptly.
_POLL_S = 0.05


class Emulator:
    """The real-time loop shared by both robots: ptys, wire timing, samples on deadlines.

    Subclasses provide :meth:`_receive` and :meth:`_sample`.

    Args:
        names: One name per serial link (e.g. ``"left-leg controller"``).
        period_s: Time between two samples of the loop in [s].
        open_ptys: Open one pty per link (False for a virtual-time bench,
            :mod:`biped.hw.virtual`, which calls the boards directly).
    """

    def __init__(self, names: tuple[str, ...], period_s: float, open_ptys: bool = True) -> None:
        if not (math.isfinite(period_s) and period_s > 0.0):
            raise ValidationError("period_s", period_s, "a period > 0 s")
        self.names = names
        self.period_s = float(period_s)
        self.transports: list[Transport] = []
        self.ports: list[str] = []
        self._slaves: list[int] = []
        for name in names if open_ptys else ():
            transport, path, slave = open_pty(name)
            self.transports.append(transport)
            self.ports.append(path)
            self._slaves.append(slave)
        self._dead = [False] * len(names)
        self._outbox: list[deque[tuple[float, bytes]]] = [deque() for _ in names]
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._events: list[tuple[float, Callable[[], None]]] = []
        self.samples = 0
        self.late_samples = 0
        self.error: BaseException | None = None

    def wrap(self, link: int, wrapper: Callable[[Transport], Transport]) -> None:
        """Put a wrapper (e.g. fault injection) around one link's transport.

        Args:
            link: Index of the link.
            wrapper: Takes the transport, returns the one to use.
        """
        self.transports[link] = wrapper(self.transports[link])

    def at(self, after_s: float, action: Callable[[], None]) -> None:
        """Run ``action`` in the loop ``after_s`` after it starts (fault injection).

        Args:
            after_s: Delay from the start of :meth:`run` in [s].
            action: Called once, between samples.
        """
        self._events.append((after_s, action))

    def _receive(self, link: int, data: bytes, now_s: float) -> None:
        raise NotImplementedError

    def _sample(self, now_s: float) -> list[tuple[int, bytes, float]]:
        """Run one sample; return (link, frame, delivery time [s]) of the frames to send."""
        raise NotImplementedError

    def _start(self, now_s: float) -> None:
        """Called once when the loop starts."""

    def discard_pending(self, link: int, now_s: float) -> None:
        """The PC's driver drops what it has not sent on ``link`` yet (virtual bench only).

        Args:
            link: Index of the link.
            now_s: Time of the flush in [s].
        """

    def run(self, duration_s: float | None = None) -> None:
        """Serve the links until :meth:`stop` or ``duration_s`` [s] (None: until stopped).

        Args:
            duration_s: How long to run in [s]; None to run until stopped.
        """
        t0 = time.monotonic()
        self._start(t0)
        events = sorted(
            ((t0 + after, action) for after, action in self._events), key=lambda e: e[0]
        )
        k = 0
        while not self._stop.is_set():
            now = time.monotonic()
            if duration_s is not None and now - t0 >= duration_s:
                break
            next_sample = t0 + k * self.period_s
            pending = [box[0][0] for box in self._outbox if box]
            due = min([next_sample, *pending])
            fds = [
                t.fileno() for t, dead in zip(self.transports, self._dead, strict=True) if not dead
            ]
            timeout = min(max(0.0, due - now), _POLL_S)
            readable: list[int] = []
            if fds:
                readable = select.select(fds, [], [], timeout)[0]
            else:
                time.sleep(timeout)
            now = time.monotonic()
            for i, transport in enumerate(self.transports):
                if self._dead[i] or (readable and transport.fileno() not in readable):
                    continue
                try:
                    data = transport.read()
                except TransportError:
                    self._dead[i] = True  # the board's watchdog takes over
                    continue
                if data:
                    self._receive(i, data, now)
            self._flush(now)
            while events and events[0][0] <= now:
                events.pop(0)[1]()
            if now >= next_sample:
                if now - next_sample > self.period_s:
                    self.late_samples += 1
                for link, frame, when in self._sample(next_sample):
                    self._outbox[link].append((when, frame))
                self.samples += 1
                k += 1
                self._flush(time.monotonic())

    def _flush(self, now_s: float) -> None:
        for i, box in enumerate(self._outbox):
            while box and box[0][0] <= now_s:
                frame = box.popleft()[1]
                if self._dead[i]:
                    continue
                try:
                    self.transports[i].write(frame)
                except TransportError:
                    self._dead[i] = True

    def start(self, duration_s: float | None = None) -> threading.Thread:
        """Run :meth:`run` in a daemon thread; errors are kept in :attr:`error`.

        Args:
            duration_s: As for :meth:`run`.
        """

        def target() -> None:
            try:
                self.run(duration_s)
            except BaseException as error:  # kept for the caller; a thread cannot raise
                self.error = error

        self._thread = threading.Thread(target=target, name="emulator", daemon=True)
        self._thread.start()
        return self._thread

    def stop(self) -> None:
        """Ask the loop to end and wait for its thread (if started with :meth:`start`)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)

    def close(self) -> None:
        """Stop and close every pty."""
        self.stop()
        for transport in self.transports:
            transport.close()
        for fd in self._slaves:
            with contextlib.suppress(OSError):
                os.close(fd)
        self._slaves = []


class Board(Protocol):
    """A board of a :class:`BoardsEmulator`: it reads its joints' encoders and sets their PWM."""

    @property
    def pwm(self) -> Any:
        """Its PWM unit: ``duties()`` (one per motor, in [0, 1]), ``levels`` (compare values)
        and ``brake`` (brake bits)."""

    @property
    def counters(self) -> Any:
        """Its event counters (``delay_periods``: commands latched, by age)."""

    def power_up(self, pulses: NDArray[np.int64], now_s: float) -> None:
        """Start, its encoders reading ``pulses``.

        Args:
            pulses: Its joints' encoder counts.
            now_s: Time in [s].
        """

    def receive(self, data: bytes, now_s: float) -> None:
        """Bytes from the PC.

        Args:
            data: The bytes.
            now_s: When they arrived, in [s].
        """

    def sample(self, pulses: NDArray[np.int64], now_s: float) -> tuple[bytes, float] | None:
        """One control period: the frame to the PC and when it arrives in [s], or None.

        Args:
            pulses: Its joints' encoder counts.
            now_s: Time of the sample in [s].
        """

    def reset(self, now_s: float) -> None:
        """Reset the board at ``now_s`` [s]."""

    def brake(self) -> None:
        """Brake every motor."""

    def discard_pending(self, now_s: float) -> None:
        """Drop the bytes from the PC not yet on the wire at ``now_s`` [s]."""


class BoardsEmulator(Emulator):
    """Boards that share one duty-driven plant, each driving some of its joints, a pty each.

    Every board samples on the plant's clock. A board whose program raises brakes and falls
    silent (:attr:`failures`); the others go on.

    Args:
        boards: Each board's name, the joints of the plant it drives and the board.
        plant: A duty-driven plant read through encoders.
        q0_rad: Start pose in [rad], one angle per joint of the plant.
        baud: Line rate in [bit/s].
        open_ptys: Open one pty per board (False for :mod:`biped.hw.virtual`).
    """

    def __init__(
        self,
        boards: Sequence[tuple[str, slice, Board]],
        plant: Plant,
        q0_rad: ArrayLike,
        baud: float,
        open_ptys: bool = True,
    ) -> None:
        self.plant = plant
        self.q0_rad = np.asarray(q0_rad, float)
        self.boards: list[Board] = [board for _, _, board in boards]
        self._joints = [joints for _, joints, _ in boards]
        super().__init__(tuple(name for name, _, _ in boards), plant.dt_s, open_ptys)
        self.failures: dict[int, str] = {}
        self.baud = float(baud)
        self._measurement: Measurement | None = None
        self.duties = np.full(len(plant.joints), 0.5)
        self._plant_log: RunLog | None = None
        self._t0_s = 0.0

    def record_plant(self, path: Path) -> None:
        """Log the plant's own angles and the duties it was driven with, every sample.

        One row a sample from the start on (:func:`biped.hw.truth.plant_columns`): the wall
        time, the emulator's time, each joint's angle as the plant has it (at its encoders'
        resolution: what the joints do, braked before the PC starts or driven, whatever the
        PC believes) and the duty each bridge saw. :func:`biped.hw.truth.true_tracking_error`
        sets a run's log against it.

        Args:
            path: The CSV file (written from a thread of its own, flushed every 0.25 s).

        Raises:
            ValidationError: The file cannot be written.
        """
        self._plant_log = RunLog(
            path,
            plant_columns(self.plant.joints),
            [f"biped emulate: the plant's own angles, period_s = {self.period_s}"],
            background=True,
        )

    def close(self) -> None:
        """Stop, close every pty and the plant's log."""
        super().close()
        if self._plant_log is not None:
            self._plant_log.close()

    def _record(self, now_s: float) -> None:
        if self._plant_log is not None and self._measurement is not None:
            self._plant_log.row(
                [time.time(), now_s - self._t0_s, *self._measurement.q_rad, *self.duties]
            )

    def reset_board(self, board: int, after_s: float) -> None:
        """Reset one board ``after_s`` into the run (fault injection).

        Args:
            board: Index of the board (planar6: 0 right leg, 1 left leg).
            after_s: Delay from the start in [s].
        """
        self.at(after_s, lambda: self.boards[board].reset(time.monotonic()))

    def _pulses(self) -> NDArray[np.int64]:
        raw = None if self._measurement is None else self._measurement.raw
        if raw is None:
            raise ValidationError("plant", "ideal sensors", "a plant read through encoders")
        return np.asarray(raw, dtype=np.int64)

    def _start(self, now_s: float) -> None:
        self._measurement = self.plant.reset(self.q0_rad)
        self._t0_s = now_s
        self._record(now_s)
        pulses = self._pulses()
        for board, joints in zip(self.boards, self._joints, strict=True):
            board.power_up(pulses[joints], now_s)

    def discard_pending(self, link: int, now_s: float) -> None:
        """The PC's driver drops what it has not sent to board ``link`` yet.

        Args:
            link: Index of the board.
            now_s: Time of the flush in [s].
        """
        self.boards[link].discard_pending(now_s)

    def _fail(self, board: int, error: Exception) -> None:
        """A board's program raised: it brakes and falls silent, the others go on."""
        if board in self.failures:
            return
        self.failures[board] = f"{type(error).__name__}: {error}"
        LOGGER.error("the %s failed and braked: %s", self.names[board], self.failures[board])
        with contextlib.suppress(Exception):
            self.boards[board].brake()

    def _receive(self, link: int, data: bytes, now_s: float) -> None:
        if link in self.failures:
            return
        try:
            self.boards[link].receive(data, now_s)
        except Exception as error:  # a firmware fault brakes its board, never the emulator
            self._fail(link, error)

    def _sample(self, now_s: float) -> list[tuple[int, bytes, float]]:
        pulses = self._pulses()
        out = []
        for i, (board, joints) in enumerate(zip(self.boards, self._joints, strict=True)):
            if i not in self.failures:
                try:
                    sent = board.sample(pulses[joints], now_s)
                except Exception as error:  # a firmware fault brakes its board
                    self._fail(i, error)
                    sent = None
                if sent is not None:
                    out.append((i, sent[0], sent[1]))
            self.duties[joints] = 0.5 if i in self.failures else board.pwm.duties()
        self._measurement = self.plant.step(self.duties)
        self._record(now_s + self.period_s)
        return out
