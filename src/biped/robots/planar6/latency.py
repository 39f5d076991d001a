"""The latency study: how much of planar6's tracking error the serial link causes (§6.3).

Seed 000 §6.3 names the delay of its two serial links as one cause of its PID's tracking
error. Here the same gait and controller run

1. over the emulated boards (:mod:`biped.robots.planar6.emulator`), at 9600 bit/s (the
   thesis) and at 115200 bit/s, through the real PC program: on the virtual-time bench
   (:mod:`biped.hw.virtual`: the wire times exact, the PC's computing free, the same on any
   machine) or, with ``real_time``, over ptys on the wall clock;
2. in process (:func:`biped.sim.closed_loop.simulate`) on the same joint-level plant with
   the commands delayed by the whole periods the link costs, and with no delay at all.

The delay over the link: a board sends its counts at its sample instant (9 bytes), the PC
ticks ``phase_guard_s`` after they arrive, computes (at most 1 ms, the benchmark's bound)
and sends the duties (7 bytes); the board latches them at its first sample after they
arrived. In periods, ``d = ceil((up + guard + compute + down) / T)``: 2 at 9600 bit/s
(9.4 + 1 + 1 + 7.3 = 18.7 ms), 1 at 115200 bit/s (0.8 + 1 + 1 + 0.6 = 3.4 ms). The boards
measure the age of every command they latch (the down frame names the up frame it answers),
so the run checks this count too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.actuation.pid import DutyPID, load_gain_set
from biped.gait.trajectory import JointTrajectory
from biped.hw.transport import wire_time_s
from biped.robots.planar6.joint_model import planar6_plant
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.protocol import DOWN_FRAME_BYTES, UP_FRAME_BYTES
from biped.sim.closed_loop import simulate
from biped.sim.joint_plant import JointPlant
from biped.sim.plant import CommandKind, Measurement

__all__ = [
    "DelayedPlant",
    "LatencyRow",
    "count_rad",
    "in_process_row",
    "latency_study",
    "link_delay_periods",
    "link_row",
]

Array = NDArray[np.float64]

COMPUTE_BUDGET_S = 1e-3
"""Time the PC may take between reading a frame and writing the answer [s]."""


class DelayedPlant:
    """A joint-level plant whose commands act ``delay`` periods after they are given.

    Until then the plant holds 50 % duty, the boards' state at power-up. Implements
    :class:`biped.sim.plant.Plant`; :attr:`state` is the inner plant's.

    Args:
        plant: The plant.
        delay: Whole periods, >= 0.
    """

    def __init__(self, plant: JointPlant, delay: int) -> None:
        self.plant = plant
        self.delay = int(delay)
        self._queue: list[Array] = []

    @property
    def joints(self) -> tuple[str, ...]:
        """The inner plant's joints."""
        return self.plant.joints

    @property
    def dt_s(self) -> float:
        """The inner plant's period in [s]."""
        return self.plant.dt_s

    @property
    def command_kind(self) -> CommandKind:
        """The inner plant's command kind."""
        return self.plant.command_kind

    @property
    def state(self) -> Array:
        """The inner plant's state."""
        return self.plant.state

    def reset(self, q0_rad: ArrayLike, dq0_rad_s: ArrayLike | None = None) -> Measurement:
        """Reset the inner plant and fill the delay line with 50 % duty.

        Args:
            q0_rad: Joint angles in [rad].
            dq0_rad_s: Joint speeds in [rad/s].
        """
        self._queue = [np.full(len(self.joints), 0.5) for _ in range(self.delay)]
        return self.plant.reset(q0_rad, dq0_rad_s)

    def step(self, commands: ArrayLike) -> Measurement:
        """Queue the commands and apply the ones given ``delay`` periods ago.

        Args:
            commands: Duties, shape (k,).
        """
        self._queue.append(np.asarray(commands, dtype=float).copy())
        return self.plant.step(self._queue.pop(0))


def link_delay_periods(
    baud: float, period_s: float = 0.01, guard_s: float = 1e-3, compute_s: float = COMPUTE_BUDGET_S
) -> int:
    """Whole periods between a board's sample and the duties computed from it acting.

    Args:
        baud: Line rate in [bit/s].
        period_s: Control period in [s].
        guard_s: The PC ticks this long after the frame arrived [s].
        compute_s: Time the PC takes to answer [s].
    """
    total = wire_time_s(UP_FRAME_BYTES, baud) + guard_s + compute_s
    total += wire_time_s(DOWN_FRAME_BYTES, baud)
    return max(1, math.ceil(total / period_s - 1e-9))


def count_rad() -> Array:
    """Joint angle of one encoder count at each planar6 joint in [rad], shape (6,)."""
    encoders = planar6_plant().encoders or ()
    return np.array([e.count_rad for e in encoders])


@dataclass(frozen=True)
class LatencyRow:
    """One line of the study's table.

    Attributes:
        label: ``"in-process, no delay"``, ``"in-process, 2 periods"``, ``"link 9600"`` …
        baud: Line rate in [bit/s]; None in process.
        delay_periods: Command delay in periods (the boards' most frequent, over the link).
        max_error_deg: Largest |error| of each joint in [deg].
        on_time_share: Share of ticks that were neither held (no fresh frame in time) nor
            acted on after other than ``delay_periods`` (1 in process; below 1 over the link
            when the machine's load made frames late).
    """

    label: str
    baud: float | None
    delay_periods: int
    max_error_deg: tuple[float, ...]
    on_time_share: float = 1.0


def in_process_row(trajectory: JointTrajectory, gain_set: str, delay: int) -> LatencyRow:
    """The in-process run with a command delay.

    Args:
        trajectory: planar6 joint trajectory at 100 Hz.
        gain_set: Chapter-6 gain set.
        delay: Command delay in periods.
    """
    plant = DelayedPlant(planar6_plant(dt_s=trajectory.dt_s), delay)
    result = simulate(
        plant, DutyPID(load_gain_set(gain_set, shipped_parameters()), trajectory.dt_s), trajectory
    )
    label = "in-process, no delay" if delay == 0 else f"in-process, {delay} period(s)"
    errors = tuple(float(e) for e in np.degrees(result.max_abs_error_rad))
    return LatencyRow(label, None, delay, errors)


def link_row(
    trajectory: JointTrajectory, gain_set: str, baud: int, real_time: bool = False
) -> LatencyRow:
    """The run over emulated boards: on the virtual-time bench, or over ptys in real time.

    Args:
        trajectory: planar6 joint trajectory at 100 Hz; the boards start at its first pose.
        gain_set: Chapter-6 gain set.
        baud: Line rate in [bit/s].
        real_time: Run over ptys on the wall clock (as long as the walk, and subject to the
            machine's load) instead of the virtual bench.
    """
    from biped.hw.transport import open_serial
    from biped.hw.virtual import VirtualBench
    from biped.robots.planar6.emulator import Planar6Emulator
    from biped.robots.planar6.program import run_planar6

    controller = DutyPID(load_gain_set(gain_set, shipped_parameters()), trajectory.dt_s)
    emulator = Planar6Emulator(baud=baud, q0_rad=trajectory.q[0], open_ptys=real_time)
    try:
        if real_time:
            emulator.start()
            ports = [open_serial(path, baud) for path in emulator.ports]
            try:
                result = run_planar6(ports, trajectory, controller, count_rad())
            finally:
                for port in ports:
                    port.close()
        else:
            bench = VirtualBench(emulator)
            result = run_planar6(
                bench.ports, trajectory, controller, count_rad(), clock=bench.clock
            )
        ages: dict[int, int] = {}
        for board in emulator.boards:
            for age, count in board.counters.delay_periods.items():
                ages[age] = ages.get(age, 0) + count
    finally:
        emulator.close()
    delay = max(ages, key=lambda a: ages[a]) if ages else -1
    on_time = ages[delay] / sum(ages.values()) if ages else 0.0
    on_time *= 1.0 - result.counters["held_ticks"] / max(result.ticks, 1)
    walked = slice(result.home_ticks, None)  # the walk's ticks, after any homing step
    error_rad = np.abs(result.q_ref[walked] - result.q[walked])
    errors = tuple(float(e) for e in np.degrees(np.nanmax(error_rad, axis=0)))
    label = f"link {baud}" + (" (ptys)" if real_time else "")
    return LatencyRow(label, float(baud), delay, errors, on_time)


def latency_study(
    trajectory: JointTrajectory,
    gain_set: str = "pid_II",
    bauds: tuple[int, ...] = (9600, 115200),
    real_time: bool = False,
) -> list[LatencyRow]:
    """The table: no delay, then per baud rate the in-process run and the link run.

    Args:
        trajectory: planar6 joint trajectory at 100 Hz.
        gain_set: Chapter-6 gain set.
        bauds: Line rates in [bit/s].
        real_time: Also run each link over ptys in real time (a row more per rate).
    """
    rows = [in_process_row(trajectory, gain_set, 0)]
    for baud in bauds:
        rows.append(in_process_row(trajectory, gain_set, link_delay_periods(baud)))
        rows.append(link_row(trajectory, gain_set, baud))
        if real_time:
            rows.append(link_row(trajectory, gain_set, baud, real_time=True))
    return rows
