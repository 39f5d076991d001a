"""Attacks on planar6's links, replayed on the virtual-time bench: what the boards did.

Replays of recorded down frames (:func:`replay`), and the ways commands stop with the plant
measured after them (:func:`stop_excursion`).

An attacker on a leg's line records what the PC sends during a walk, then plays it back
later, each frame sent when the board's frame number matches the one the frame answered
(the attacker learns the number from the board's info frame, which any key-0 request
fetches). Three replays, each on the virtual-time bench (:mod:`biped.hw.virtual`) with the
default 3-step walk at 9600 bit/s (``benchmarks/attacks_planar6.py`` prints them):

- ``after_reset``: the board is reset after the walk, then the recording is played back;
- ``after_wrap``: the bench runs on until the board's frame numbers have come round to the
  recorded ones' low 16 bits again (655.36 s at 100 Hz), then the recording is played;
- ``new_run``: the boards are power-cycled after the walk and a new run of the PC program
  starts, with the attacker in the middle replacing each of its commands to the right
  board by the recorded one that answered the same low 16 bits.

Each returns how many of the recorded commands the board applied (the bench's trace:
samples that latched a fresh command while the replay ran). The right board is the target.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.actuation.pid import DutyPID, load_gain_set
from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory
from biped.hw.clock import Clock
from biped.hw.emulator import BoardsEmulator
from biped.hw.transport import Transport
from biped.hw.virtual import VirtualBench
from biped.robots.planar6.board_link import BoardLink
from biped.robots.planar6.emulator import Planar6Emulator
from biped.robots.planar6.latency import count_rad
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.program import RunResult, run_planar6
from biped.robots.planar6.protocol import DownFrame

__all__ = [
    "REPLAYS",
    "STOP_CAUSES",
    "Recording",
    "ReplayResult",
    "StopExcursion",
    "frame_number",
    "record",
    "replay",
    "stop_excursion",
]

REPLAYS = ("after_reset", "after_wrap", "new_run")
"""The replays :func:`replay` runs."""

_LOW_BITS = 0xFFFF  # the bits the replay aligns on (version 2's whole frame number)


@dataclass(frozen=True)
class Recording:
    """What the PC sent to one board: each command's bytes, by the number it answered.

    Attributes:
        frames: Line bytes of each keyed command, by the low 16 bits of its answered number.
    """

    frames: dict[int, bytes]


@dataclass(frozen=True)
class ReplayResult:
    """One replay.

    Attributes:
        replay: Which (:data:`REPLAYS`).
        recorded: Commands in the recording.
        played: Recorded frames put on the line.
        applied: Samples at which the target board latched a command during the replay.
        driving: Samples at which the target board drove a motor during the replay.
    """

    replay: str
    recorded: int
    played: int
    applied: int
    driving: int


def frame_number(emulator: BoardsEmulator, board: int) -> int:
    """The full number of the next up frame of a board (Python or C program).

    Args:
        emulator: The boards.
        board: Which.
    """
    target = emulator.boards[board]
    number = getattr(target, "frame_number", None)
    if not callable(number):
        raise ValidationError("board", type(target).__name__, "a planar6 leg board")
    return int(number())


@contextlib.contextmanager
def _tap(transport: object, frames: dict[int, bytes]) -> Iterator[None]:
    """Record every keyed command the PC sends on ``transport`` into ``frames``."""
    original = BoardLink.send

    def send(self: BoardLink, frame: DownFrame) -> None:
        if self.transport is transport and frame.leg != 0:
            frames[frame.answers & _LOW_BITS] = frame.encode()
        original(self, frame)

    BoardLink.send = send  # type: ignore[method-assign]
    try:
        yield
    finally:
        BoardLink.send = original  # type: ignore[method-assign]


@contextlib.contextmanager
def _substitute(transport: object, frames: dict[int, bytes], played: list[int]) -> Iterator[None]:
    """Replace each keyed command sent on ``transport`` by the recorded one, same low bits."""
    original = BoardLink.send

    def send(self: BoardLink, frame: DownFrame) -> None:
        if self.transport is not transport or frame.leg == 0:
            original(self, frame)
            return
        recorded = frames.get(frame.answers & _LOW_BITS)
        if recorded is not None and self.alive:
            played.append(1)
            self.transport.write(recorded)

    BoardLink.send = send  # type: ignore[method-assign]
    try:
        yield
    finally:
        BoardLink.send = original  # type: ignore[method-assign]


def _run(ports: Sequence[Transport], clock: Clock, walk: JointTrajectory) -> RunResult:
    controller = DutyPID(load_gain_set("pid_II", shipped_parameters()))
    return run_planar6(ports, walk, controller, count_rad(), clock=clock)


def record(
    ports: Sequence[Transport], clock: Clock, walk: JointTrajectory, board: int = 0
) -> Recording:
    """Run the walk once with the PC program and record its commands to ``board``.

    Args:
        ports: The right leg's port, then the left leg's (a bench's, or ptys).
        clock: The program's clock.
        walk: The walk.
        board: The target board.
    """
    frames: dict[int, bytes] = {}
    with _tap(ports[board], frames):
        _run(ports, clock, walk)
    clock.sleep(0.2)  # the boards brake on the stop frames
    return Recording(frames)


def _play(bench: VirtualBench, recording: Recording, board: int, periods: int) -> int:
    """At each of the next samples, send the recorded frame answering the newest number."""
    emulator = bench.emulator
    assert isinstance(emulator, BoardsEmulator)
    period = emulator.period_s
    played = 0
    for _ in range(periods):
        # Just after a sample: the board has sent frame n - 1 and numbers the next n.
        k = int(bench.t / period + 1e-9) + 1
        bench.clock.sleep(k * period + 0.0005 - bench.t)
        wanted = (frame_number(emulator, board) - 1) & _LOW_BITS
        frame = recording.frames.get(wanted)
        if frame is not None:
            emulator._receive(board, frame, bench.t)
            played += 1
    bench.clock.sleep(0.05)
    return played


def replay(kind: str, firmware: str = "python", steps: int = 3, baud: int = 9600) -> ReplayResult:
    """Record a walk, then play it back to the right board as ``kind`` says.

    Args:
        kind: One of :data:`REPLAYS`.
        firmware: ``"python"`` or ``"c"``.
        steps: Steps of the walk.
        baud: Line rate in [bit/s].
    """
    from biped.robots.planar6 import Planar6Params
    from biped.robots.planar6.gait import plan_walk
    from biped.robots.planar6.pattern import Planar6GaitParams

    if kind not in REPLAYS:
        raise ValidationError("kind", kind, f"one of {', '.join(REPLAYS)}")
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=steps)).joints
    emulator = Planar6Emulator(baud, q0_rad=walk.q[0], firmware=firmware, open_ptys=False)
    bench = VirtualBench(emulator)
    recording = record(bench.ports, bench.clock, walk)
    board = 0
    if kind == "after_reset":
        emulator.boards[board].reset(bench.t)
        bench.clock.sleep(0.2)
    elif kind == "new_run":
        # A power cycle: both boards boot again (BOOTED, counts from the homing pose), so
        # the new run may start.
        for each in emulator.boards:
            each.reset(bench.t)
        bench.clock.sleep(0.2)
    elif kind == "after_wrap":
        # On to the sample before the recording's first number comes round again.
        first = min(recording.frames)
        now = frame_number(emulator, board)
        ahead = (first - now) % (_LOW_BITS + 1)
        bench.clock.sleep(max(0, ahead - 5) * emulator.period_s)
    start = bench.t
    if kind == "new_run":
        played_list: list[int] = []
        with _substitute(bench.ports[board], recording.frames, played_list):
            _run(bench.ports, bench.clock, walk)
        bench.clock.sleep(0.2)
        played = len(played_list)
    else:
        played = _play(bench, recording, board, len(recording.frames) + 10)
    samples = [s for s in bench.trace if s.board == board and s.t_s > start]
    return ReplayResult(
        kind,
        len(recording.frames),
        played,
        sum(s.applied for s in samples),
        sum(s.driving for s in samples),
    )


STOP_CAUSES = ("pc_killed", "pc_paused", "line_jammed", "garbage_before_stop")
"""The ways commands stop that :func:`stop_excursion` replays."""


@dataclass(frozen=True)
class StopExcursion:
    """What the plant did after the commands to a board stopped.

    Attributes:
        cause: Which (:data:`STOP_CAUSES`).
        outcome: The PC program's stop reason.
        quiet_after_ms: From the cause to the first sample at which every motor of the
            boards that lost their commands was braked or at 50 % [ms].
        excursion_deg: Largest move of any of those boards' joints from its angle at the
            cause, over the next 2 s (the plant's encoder angles; braked legs sag under
            gravity meanwhile) [deg].
        beyond_stop_deg: Largest difference, over the same 2 s, between those joints and
            the same walk with those boards braked at the very instant of the cause (what
            the duties held after it cost) [deg].
    """

    cause: str
    outcome: str
    quiet_after_ms: float
    excursion_deg: float
    beyond_stop_deg: float


_AFFECTED = {"pc_killed": (0, 1), "pc_paused": (0, 1), "line_jammed": (0,)}


def _stopped_walk(
    cause: str, firmware: str, at_s: float, walk: JointTrajectory, baud: int
) -> tuple[str, VirtualBench, list[tuple[float, NDArray[np.float64]]]]:
    """One walk whose commands stop at ``at_s``; the stop reason, bench and plant angles."""
    import random

    emulator = Planar6Emulator(baud, q0_rad=walk.q[0], firmware=firmware, open_ptys=False)
    bench = VirtualBench(emulator)
    angles: list[tuple[float, NDArray[np.float64]]] = []
    sample = emulator._sample

    def recorded(now_s: float) -> list[tuple[int, bytes, float]]:
        out = sample(now_s)
        measured = emulator._measurement
        if measured is not None:
            angles.append((now_s, np.array(measured.q_rad, dtype=float)))
        return out

    emulator._sample = recorded  # type: ignore[method-assign]
    boards = _AFFECTED.get(cause.removeprefix("ideal:"), (0,))
    if cause == "pc_killed" or cause.startswith("ideal:"):
        for i in boards:
            write = bench.ports[i].write

            def dead(data: bytes, write: Callable[[bytes], None] = write) -> None:
                if bench.t < at_s:
                    write(data)

            bench.ports[i].write = dead  # type: ignore[method-assign]
    if cause.startswith("ideal:"):
        # Braked at every sample from the cause on: the stop the boards cannot beat.
        for k in range(round(2.5 / emulator.period_s)):
            for i in boards:
                bench.at(at_s + k * emulator.period_s, emulator.boards[i].brake)
    elif cause == "pc_paused":
        bench.pause_pc(at_s, 2.0)
    elif cause == "line_jammed":
        noise = random.Random(4)
        for k in range(400):
            bench.inject_down(0, bytes((noise.randrange(256),)), at_s + 0.01 * k)
    elif cause == "garbage_before_stop":
        bench.inject_down(0, bytes(range(256)) * 40, at_s)
    result = _run(bench.ports, bench.clock, walk)
    bench.clock.sleep(max(0.0, at_s + 2.5 - bench.t))
    return result.stop_reason, bench, angles


def stop_excursion(
    cause: str, firmware: str = "python", at_s: float = 1.0, steps: int = 3, baud: int = 9600
) -> StopExcursion:
    """Walk, stop the commands at ``at_s`` as ``cause`` says, and measure the plant.

    ``pc_killed``: nothing the PC writes reaches the line from ``at_s`` on (no stop frames
    either). ``pc_paused``: the PC program stops for 2 s (it then stops on ``stalled``).
    ``line_jammed``: a random byte every 10 ms toward the right board, which loses every
    command. ``garbage_before_stop``: 10 kB of garbage toward the right board, which queues
    the PC's commands and stop frames behind it. The reference is the same walk with the
    affected boards braked at ``at_s`` exactly.

    Args:
        cause: One of :data:`STOP_CAUSES`.
        firmware: ``"python"`` or ``"c"``.
        at_s: When, in [s] of the run.
        steps: Steps of the walk.
        baud: Line rate in [bit/s].
    """
    import math

    from biped.robots.planar6 import Planar6Params
    from biped.robots.planar6.gait import plan_walk
    from biped.robots.planar6.pattern import Planar6GaitParams

    if cause not in STOP_CAUSES:
        raise ValidationError("cause", cause, f"one of {', '.join(STOP_CAUSES)}")
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=steps)).joints
    outcome, bench, angles = _stopped_walk(cause, firmware, at_s, walk, baud)
    _, _, ideal = _stopped_walk(f"ideal:{cause}", firmware, at_s, walk, baud)
    boards = _AFFECTED.get(cause, (0,))
    joints = [j for b in boards for j in range(3 * b, 3 * b + 3)]
    start = next(q for t, q in angles if t >= at_s - 1e-9)
    window = [(t, q) for t, q in angles if at_s <= t <= at_s + 2.0 + 1e-9]
    moved = max(float(np.max(np.abs(q[joints] - start[joints]))) for _, q in window)
    reference = dict(ideal)
    beyond = max(float(np.max(np.abs(q[joints] - reference[t][joints]))) for t, q in window)
    quiet = math.inf
    for t in sorted({s.t_s for s in bench.trace if s.t_s >= at_s}):
        if not any(s.driving for s in bench.trace if s.t_s == t and s.board in boards):
            quiet = t - at_s
            break
    return StopExcursion(cause, outcome, quiet * 1e3, math.degrees(moved), math.degrees(beyond))
