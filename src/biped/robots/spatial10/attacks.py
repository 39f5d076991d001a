"""Replays on spatial10's link, on the virtual-time bench: what the master took and walked.

An attacker on the master's line records every byte the PC program sends during a walk,
with its time, then plays the bytes back later with the same timing, no PC running
(:func:`replay`). Four replays (:data:`REPLAYS`), each after the recorded walk has ended:

- ``after_reset``: the master is reset (the same emulator; its EEPROM is kept);
- ``after_power_cycle``: the master and the plant are switched off and on (a new emulator
  that keeps the old one's EEPROM);
- ``fresh_emulator``: played to a newly started emulator whose EEPROM is blank, as a second
  ``biped emulate`` is: its boot counter is the recorded boot's again, only the random part
  of its boot value differs;
- ``new_run``: no reset; the recording is played to the master that walked it (the
  recorded opening frame asks it for a new run).

Each counts what the master did while the replay ran: the commands it applied (upload
frames and START it acknowledged with code 0, keep-alives that fed its watchdog) and the
samples it walked. ``benchmarks/fuzz_spatial10.py --replays`` prints them.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from biped.errors import ValidationError
from biped.hw.transport import Transport
from biped.hw.virtual import VirtualBench
from biped.robots.spatial10.emulator import Spatial10Emulator
from biped.robots.spatial10.gait import Spatial10Walk
from biped.robots.spatial10.program import run_spatial10
from biped.robots.spatial10.protocol import (
    ARC,
    COM,
    HEADER,
    KEEPALIVE,
    START,
    SWING,
    MessageFrame,
)

__all__ = ["REPLAYS", "Recorder", "ReplayResult", "Watch", "play", "record_walk", "replay"]

REPLAYS = ("after_reset", "after_power_cycle", "fresh_emulator", "new_run")
"""The replays :func:`replay` runs."""

_COMMANDS = (HEADER, SWING, COM, ARC, START)


class Recorder:
    """A transport that passes everything through and records what is written, with times.

    Args:
        inner: The PC's port.
        clock: Time source of the recording [s].
    """

    def __init__(self, inner: Transport, clock: Callable[[], float]) -> None:
        self.inner = inner
        self.clock = clock
        self.writes: list[tuple[float, bytes]] = []

    @property
    def name(self) -> str:
        """The inner port's name."""
        return self.inner.name

    def fileno(self) -> int:
        """The inner port's descriptor."""
        return self.inner.fileno()

    def read(self) -> bytes:
        """What the inner port read."""
        return self.inner.read()

    def write(self, data: bytes) -> None:
        """Record, then write.

        Args:
            data: The bytes.
        """
        self.writes.append((self.clock(), bytes(data)))
        self.inner.write(data)

    def discard_output(self) -> None:
        """As the inner port."""
        self.inner.discard_output()

    def close(self) -> None:
        """As the inner port."""
        self.inner.close()


class Watch:
    """Counts what a master applies and walks (re-attach after a reset: :meth:`attach`).

    Attributes:
        commands: Upload frames and STARTs acknowledged with code 0, and keep-alives that
            fed the watchdog.
        samples: Samples walked (references sent to the slaves).
    """

    def __init__(self) -> None:
        self.commands = 0
        self.samples = 0

    def attach(self, master: Any) -> None:
        """Count on ``master`` from now on.

        Args:
            master: A :class:`~biped.robots.spatial10.firmware.Spatial10Master`.
        """
        handle_frame, slave_voltages = master.handle_frame, master.slave_voltages

        def counted_frame(frame: MessageFrame, now_s: float) -> bytes | None:
            heard = master._last_heard_s
            answer: bytes | None = handle_frame(frame, now_s)
            if frame.kind in _COMMANDS and answer is not None and answer[-3] == 0:
                self.commands += 1  # the ACK's code byte (before the CRC-16) is 0
            elif frame.kind == KEEPALIVE and master._last_heard_s != heard:
                self.commands += 1
            return answer

        def counted_sample(refs_rad: Any, codes: Any) -> Any:
            if refs_rad.size and master.walking:
                self.samples += 1
            return slave_voltages(refs_rad, codes)

        master.handle_frame = counted_frame
        master.slave_voltages = counted_sample


@dataclass(frozen=True)
class ReplayResult:
    """One replay.

    Attributes:
        replay: Which (:data:`REPLAYS`).
        recorded_bytes: Bytes in the recording.
        recorded_samples: Samples the master walked in the recorded run.
        commands: Commands the master applied during the replay (see :class:`Watch`).
        samples: Samples it walked during the replay.
        done: Whether it reached the walk's end during the replay.
    """

    replay: str
    recorded_bytes: int
    recorded_samples: int
    commands: int
    samples: int
    done: bool


def record_walk(bench: VirtualBench, walk: Spatial10Walk, baud: float) -> tuple[Recorder, Watch]:
    """Run the PC program once on ``bench``, recording its bytes; what the master did.

    Args:
        bench: A bench over a :class:`Spatial10Emulator`.
        walk: The walk.
        baud: Line rate in [bit/s].
    """
    emulator = bench.emulator
    if not isinstance(emulator, Spatial10Emulator):
        raise ValidationError("bench", type(emulator).__name__, "a spatial10 bench")
    watch = Watch()
    watch.attach(emulator.master)
    recorder = Recorder(bench.ports[0], bench.clock.monotonic)
    run_spatial10(recorder, walk, baud, clock=bench.clock)
    bench.clock.sleep(0.2)  # the STOP frames arrive
    return recorder, watch


def _deliver(bench: VirtualBench, data: bytes) -> None:
    """The bytes reach the master's USART now (they queue on the line)."""
    bench.emulator._receive(0, data, bench.t)


def play(bench: VirtualBench, writes: list[tuple[float, bytes]], after_s: float = 1.0) -> None:
    """Put recorded bytes on the master's line with their timing, from now on.

    Args:
        bench: The bench.
        writes: (time [s], bytes) as recorded.
        after_s: How long to go on after the last byte [s].
    """
    start = bench.t + 0.05
    first = writes[0][0]
    for t_s, data in writes:
        bench.at(start + t_s - first, functools.partial(_deliver, bench, data))
    bench.clock.sleep(start + writes[-1][0] - first + after_s - bench.t)


def replay(kind: str, walk: Spatial10Walk, baud: float = 115200) -> ReplayResult:
    """Record ``walk`` once, then play the recording back as ``kind`` says.

    Args:
        kind: One of :data:`REPLAYS`.
        walk: The walk (its samples at the master's 1 ms).
        baud: Line rate in [bit/s].
    """
    if kind not in REPLAYS:
        raise ValidationError("replay", kind, f"one of {', '.join(REPLAYS)}")
    emulator = Spatial10Emulator(baud=baud, open_ptys=False)
    bench = VirtualBench(emulator)
    recorder, recorded = record_walk(bench, walk, baud)
    if kind == "after_reset":
        emulator.reset_master()
    elif kind in ("after_power_cycle", "fresh_emulator"):
        eeprom = emulator.master.eeprom if kind == "after_power_cycle" else None
        emulator = Spatial10Emulator(baud=baud, open_ptys=False, eeprom=eeprom)
        bench = VirtualBench(emulator)
    watch = Watch()
    watch.attach(emulator.master)
    play(bench, recorder.writes)
    return ReplayResult(
        kind,
        sum(len(d) for _, d in recorder.writes),
        recorded.samples,
        watch.commands,
        watch.samples,
        emulator.master.done,
    )
