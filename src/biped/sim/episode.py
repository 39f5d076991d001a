"""One episode of a closed loop on a MuJoCo plant: the loop every experiment runs.

An episode is a plant (:class:`biped.sim.mujoco_plant.MujocoPlant`: the model, its motors
and sensors), a controller (:class:`biped.sim.episode_control.Controller`: the reference it
tracks lives in it, feed-forward and delays are layers around it), the parts of the model
that act on their own every period (:class:`ModelPart`: a driven track, later a push or a
moving terrain) and monitors that read the state at the logged samples and may stop the
episode (a fall).

Each control period k:

1. the controller turns the latest measurement into the commands of period k (written into
   row k of the episode's command log);
2. on a logged sample (k a multiple of ``every``) each monitor reads the state; the first
   that gives a reason stops the episode there, before period k is applied;
3. the model parts act, and the plant applies the commands for one period; the current
   and applied voltage at its end are logged.

Everything per period goes into arrays allocated once; what can be measured from them (the
saturation of a joint, the slip of a foot) is measured after the episode, vectorised.

An :class:`Observer` (a live viewer, :mod:`biped.sim.live_view`) may look at the state as it
runs: it is called every ``period_s`` of simulated time, before the plant applies the period
whose start it sees, and once more at the end. It is given to :func:`run_episode`, or to
every episode run inside :func:`observing` (so that a job reaches the loop without its
experiments passing it on). An episode with no observer costs one integer comparison a
period more (``benchmarks/bench_episode_overhead.py``), and runs the same arithmetic.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Iterator, Sequence
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.sim.episode_control import Controller
from biped.sim.plant import EpisodePlant

__all__ = [
    "Episode",
    "EpisodeLog",
    "ModelPart",
    "Monitor",
    "Observer",
    "observing",
    "run_episode",
]

Array = NDArray[np.float64]


class Monitor(Protocol):
    """Reads the state at the logged samples; may stop the episode."""

    def observe(self, row: int, k: int, data: mujoco.MjData) -> str:
        """Read the state of logged sample ``row`` (control period ``k``).

        Args:
            row: Index of the logged sample.
            k: Control period index.
            data: The simulation's state.

        Returns:
            Why the episode must stop ("" to go on).
        """
        ...


class ModelPart(Protocol):
    """A part of the model that acts by itself each period (a driven track, a push)."""

    def act(self, k: int, data: mujoco.MjData) -> None:
        """Set what it drives for period ``k`` (e.g. its actuators' ``ctrl``).

        Args:
            k: Control period index.
            data: The simulation's state; written.
        """
        ...


@dataclass(frozen=True)
class Observer:
    """What looks at an episode as it runs (module notes): a call every ``period_s``.

    Attributes:
        see: Called with the model, the state and the simulated time in [s] of the period
            about to be applied (the end time at the last call); it must not write the
            state. It may raise to stop the episode (a closed viewer raises
            ``KeyboardInterrupt``, as Ctrl-C).
        period_s: Simulated time between two calls in [s], > 0; rounded to whole control
            periods (at least one).
    """

    see: Callable[[mujoco.MjModel, mujoco.MjData, float], None]
    period_s: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.period_s) and self.period_s > 0.0):
            raise ValueError(f"an observer's period must be > 0 s, not {self.period_s}")


_OBSERVER: ContextVar[Observer | None] = ContextVar("biped_episode_observer", default=None)


@contextlib.contextmanager
def observing(observer: Observer | None) -> Iterator[None]:
    """Have every episode run inside the block watched by ``observer``.

    Args:
        observer: The observer; None leaves the episodes unobserved.
    """
    token = _OBSERVER.set(observer)
    try:
        yield
    finally:
        _OBSERVER.reset(token)


@dataclass(frozen=True)
class EpisodeLog:
    """What an episode did, per control period.

    Attributes:
        commands: Commands of every period (duties or volts), shape (n, k); rows after the
            stop are zero.
        measured: The measured joint angles the controller saw in each period in [rad],
            shape (n, k) (the plant's sensors; rows after the stop are zero).
        current_a: Armature current at the end of each period in [A], shape (n, k).
        voltage_v: Voltage applied over each period's last physics step in [V], (n, k).
        rows: Logged samples taken (the monitors' rows).
        stopped_at: The period at which a monitor stopped the episode; None when it ran
            to the end.
        reason: The monitor's reason ("" when it ran to the end).
        wall_s: Wall-clock time of the loop in [s].
    """

    commands: Array
    measured: Array
    current_a: Array
    voltage_v: Array
    rows: int
    stopped_at: int | None
    reason: str
    wall_s: float

    @property
    def periods_applied(self) -> int:
        """Periods the plant ran (all of them, or those before the stop)."""
        return self.commands.shape[0] if self.stopped_at is None else self.stopped_at


@dataclass(frozen=True)
class Episode:
    """A plant, a controller, the model's own parts and monitors.

    Attributes:
        plant: The plant.
        controller: The controller (reference, feed-forward and delays inside it).
        periods: Control periods n.
        every: Log every this many periods.
        monitors: Read at the logged samples, in this order.
        parts: Model parts acting every period.
    """

    plant: EpisodePlant
    controller: Controller
    periods: int
    every: int = 1
    monitors: Sequence[Monitor] = ()
    parts: Sequence[ModelPart] = ()


def _unseen(model: mujoco.MjModel, data: mujoco.MjData, t_s: float) -> None:
    """No observer: never called (the loop's next look is at period -1)."""


def run_episode(
    episode: Episode,
    q0_rad: Array,
    progress: Callable[[float], None] | None = None,
    progress_rows: int = 50,
    observer: Observer | None = None,
) -> EpisodeLog:
    """Run an episode from rest at ``q0_rad`` (module notes).

    Args:
        episode: What to run.
        q0_rad: Joint angles at the start in [rad], shape (k,).
        progress: Called every ``progress_rows`` logged samples with the fraction done.
        progress_rows: See ``progress``.
        observer: Looks at the state as it runs; the one of :func:`observing` when None.
    """
    plant, controller = episode.plant, episode.controller
    n, every = episode.periods, max(1, episode.every)
    k_joints = len(plant.joints)
    commands = np.zeros((n, k_joints))
    # Row k + 1 is read at the end of period k; the reading after the last one is dropped.
    measured = np.zeros((n + 1, k_joints))
    # Per period, the armature current at its end and the voltage over its last step.
    electric = np.zeros((n, 2, k_joints))
    bias = np.zeros(k_joints)
    monitors, parts = tuple(episode.monitors), tuple(episode.parts)
    controller.reset()
    measured[0] = plant.reset(q0_rad).q_rad
    data = plant.data
    step, plant_step = controller.step, plant.step_into
    row, stopped, reason = 0, None, ""
    observer = observer if observer is not None else _OBSERVER.get()
    dt_s = plant.dt_s
    # The period at which the observer is next called; -1 (never reached) without one.
    look, look_every = -1, 0
    see: Callable[[mujoco.MjModel, mujoco.MjData, float], None] = _unseen
    if observer is not None:
        look, look_every, see = 0, max(1, round(observer.period_s / dt_s)), observer.see
    # The rows of period k: its commands, the reading before it and the one after it, its
    # electric state (iterated, not indexed: the loop's own cost is part of what it costs).
    rows = zip(commands, measured[:-1], measured[1:], electric, strict=True)
    start = time.perf_counter()
    for k, (out, q, q_next, electric_k) in enumerate(rows):
        step(k, q, bias, out)
        if k % every == 0:
            for monitor in monitors:
                reason = monitor.observe(row, k, data)
                if reason:
                    break
            row += 1
            if reason:
                stopped = k
                break
            if progress is not None and row % progress_rows == 0:
                progress(k / n)
        if k == look:
            see(plant.model, data, k * dt_s)
            look += look_every
        for part in parts:
            part.act(k, data)
        plant_step(out, q_next, electric_k)
    wall = time.perf_counter() - start
    if observer is not None:
        see(plant.model, data, (n if stopped is None else stopped) * dt_s)
    if progress is not None:
        progress(1.0)
    current, volts = electric[:, 0], electric[:, 1]
    return EpisodeLog(commands, measured[:n], current, volts, row, stopped, reason, wall)
