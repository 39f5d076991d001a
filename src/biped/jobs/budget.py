"""What a command will take, from its arguments alone, before any work starts.

Each part of a run costs a line, a fixed part plus a part per unit (a sample of the walk, a
value written to CSV, a frame of an animation), measured and written down in
``robots/data/budget.toml`` (``benchmarks/bench_memory.py`` measures the lines again). A
run's peak memory is its plan's plus the largest of its outputs' — the CSV files, the plots
and the animation are made one after the other, each freeing what it took — times the
margin of that file; its time is the sum of its parts.

The estimates of a walk grow linearly with its number of samples. A robot's gait says how
many samples its plan has, how many values a row of its CSV files holds, how many frames its
animation has and which parts of ``budget.toml`` are its own
(:meth:`biped.robots.plan_size.PlannedGait.plan_size`), so nothing here names a robot. The
CLI checks the estimates with :func:`biped.resources.check_size` before any work starts.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

from biped.actuation.study import StudyConfig
from biped.errors import ValidationError
from biped.params import load_data_file
from biped.resources import Estimate, check_size, memory_limit_bytes
from biped.robots.plan_size import PlannedGait

__all__ = [
    "Cost",
    "check_preview",
    "costs",
    "gait_estimate",
    "motor_study_estimate",
    "walk_estimate",
    "walk_plan_estimate",
    "walk_video_estimate",
    "zmp_study_estimate",
]


@dataclass(frozen=True)
class Cost:
    """One part of a run: memory and time, each a fixed part plus a part per unit.

    Attributes:
        fixed_bytes: Memory of the part whatever its size in [B].
        bytes_per_unit: Memory per unit in [B].
        fixed_s: Time of the part whatever its size in [s].
        s_per_unit: Time per unit in [s].
    """

    fixed_bytes: float
    bytes_per_unit: float
    fixed_s: float
    s_per_unit: float

    def memory_bytes(self, units: float) -> float:
        """Peak memory of ``units`` units in [B] (no margin).

        Args:
            units: Size of the part (samples, values, frames).
        """
        return self.fixed_bytes + self.bytes_per_unit * units

    def time_s(self, units: float) -> float:
        """Time of ``units`` units in [s].

        Args:
            units: Size of the part (samples, values, frames).
        """
        return self.fixed_s + self.s_per_unit * units


@functools.cache
def costs() -> dict[str, Cost]:
    """The parts measured in ``budget.toml``, by section name."""
    sections = load_data_file("budget.toml")
    return {
        name: Cost(
            section["fixed"].value,
            section["per_unit"].value,
            section["time_fixed"].value,
            section["time_per_unit"].value,
        )
        for name, section in sections.items()
        if name != "margin"
    }


@functools.cache
def _margin() -> float:
    return load_data_file("budget.toml")["margin"]["memory"].value


def _run(plan: tuple[str, float], *outputs: tuple[str, float], preview: int = 0) -> Estimate:
    """The plan's peak (with its preview servo's ``preview`` samples) plus the largest
    output's, times the margin; the times added."""
    table = costs()
    for name in (plan[0], *(name for name, _ in outputs)):
        if name not in table:
            raise ValidationError("budget part", name, f"a section of budget.toml: {list(table)}")
    part, units = plan
    memory = table[part].memory_bytes(units)
    time = table[part].time_s(units)
    if preview > 0:
        memory += table["preview"].memory_bytes(preview)
        time += table["preview"].time_s(preview)
    memory += max((table[name].memory_bytes(size) for name, size in outputs), default=0.0)
    time += sum(table[name].time_s(size) for name, size in outputs)
    return Estimate(_margin() * memory, time)


def _csv_rows(samples: int, decimate: int) -> int:
    if isinstance(decimate, bool) or not isinstance(decimate, int) or decimate < 1:
        raise ValidationError("--decimate", decimate, "an integer >= 1")
    return -(-samples // decimate)


def gait_estimate(
    gait: PlannedGait,
    out: bool = False,
    plots: bool = True,
    gif: bool = True,
    decimate: int = 1,
) -> Estimate:
    """What ``biped gait <robot>`` takes: the plan and, with ``--out``, its files.

    The gait says how big its plan and files are and which parts of ``budget.toml`` price
    them (:meth:`biped.robots.plan_size.PlannedGait.plan_size`).

    Args:
        gait: The robot's gait to plan.
        out: Files are written (``--out``).
        plots: The PNG plots are written (with ``out``).
        gif: The animation is written (with ``out``).
        decimate: Every ``decimate``-th sample goes to the CSV files.
    """
    size = gait.plan_size()
    n = size.samples
    outputs = []
    if out:
        outputs.append(("csv", size.csv_values * _csv_rows(n, decimate)))
        if plots:
            outputs.append((size.plots_part, n))
        if gif:
            outputs.append((size.gif_part, size.gif_frames))
    return _run((size.plan_part, n), *outputs, preview=size.preview_samples)


def check_preview(
    gait: PlannedGait, estimate_of: Callable[[PlannedGait], Estimate], entry: str
) -> None:
    """Refuse, before any work, a preview horizon N that alone would not fit in memory.

    The steps check (:func:`biped.resources.check_size` on ``--steps``) cannot say so: fewer
    steps do not shrink the preview servo's arrays. Nothing is refused here when even N = 0
    would not fit (the plan is too long whatever N is: the steps check names that).

    Args:
        gait: The gait as it will be planned.
        estimate_of: The run's estimate for a gait (:func:`gait_estimate` with the
            command's outputs, or a walk's).
        entry: How the user set N: the option (``--preview``) or, where none was given,
            the parameter-file entry the gait names (:attr:`PlanSize.preview_entry`); empty:
            that entry.

    Raises:
        ResourceError: N would not fit; the message names ``entry``, N, and the largest N
            that fits.
    """
    size = gait.plan_size()
    n = size.preview_samples
    if n == 0:
        return

    def with_preview(k: int) -> Estimate:
        return estimate_of(gait.with_options(n_preview=k))

    if with_preview(0).memory_bytes > memory_limit_bytes():
        return
    check_size(entry or size.preview_entry, n, with_preview, 0, "preview samples", "")


def walk_plan_estimate(gait: PlannedGait, zmp_passes: int = 0) -> Estimate:
    """What planning a ``biped walk`` takes (not its simulation nor its report).

    A plan with second-stage passes against the full mass model (``zmp_passes`` >= 1) is
    priced by the gait's model-plan part (:attr:`biped.robots.plan_size.PlanSize.model_plan_part`;
    the plain plan's where the robot's plan has no such stage). Call it with the gait the
    walk plans (at the rate it samples it), before it plans, as
    :func:`biped.jobs.walk.check_walk_resources` does with the gait of the walk experiment's
    :class:`biped.robots.experiment.WalkSize` (docs/resources.md).

    Args:
        gait: The gait as the walk plans it.
        zmp_passes: Second-stage preview passes against the full mass model (0: none).
    """
    size = gait.plan_size()
    return _run((size.plan_part_for(zmp_passes), size.samples), preview=size.preview_samples)


def walk_estimate(gait: PlannedGait, zmp_passes: int, physics_steps: int) -> Estimate:
    """What a whole ``biped walk`` takes: its plan, then the closed loop and report on top.

    Args:
        gait: The gait as the walk plans it (see :func:`walk_plan_estimate`).
        zmp_passes: Second-stage preview passes (0: none).
        physics_steps: Physics steps the walk simulates.
    """
    plan = walk_plan_estimate(gait, zmp_passes)
    simulation = costs()["walk_simulation"]
    return Estimate(
        plan.memory_bytes + _margin() * simulation.memory_bytes(physics_steps),
        plan.time_s + simulation.time_s(physics_steps),
    )


def walk_video_estimate(frames: int) -> Estimate:
    """What the video of a ``biped walk`` report takes (``walk_video`` in ``budget.toml``):
    a fixed part (the renderer) and a time per frame; its frames are streamed to the
    encoder, so its memory does not grow with them.

    Args:
        frames: Frames of the video (0: none, nothing taken).
    """
    if frames <= 0:
        return Estimate(0.0, 0.0)
    video = costs()["walk_video"]
    return Estimate(_margin() * video.memory_bytes(frames), video.time_s(frames))


def zmp_study_estimate(plots: bool = False) -> Estimate:
    """What ``biped zmp compare`` takes (the study of seed 001 §3.5 has a fixed size).

    Args:
        plots: The plots are written (``--out``).
    """
    return _run(("zmp_study", 0.0), *([("zmp_plots", 0.0)] if plots else []))


def motor_study_estimate(config: StudyConfig, plots: bool = False) -> Estimate:
    """What ``biped motor compare`` takes: three LQ runs of duration / T, four PID runs.

    Args:
        config: The study's settings (duration and the two sampling times).
        plots: The plots are written (``--out``).
    """
    lq = round(config.duration_s / config.sample_time_s)
    pid = round(config.duration_s / config.pid_sample_time_s)
    units = 3 * lq + 4 * pid
    return _run(("motor_study", units), *([("motor_plots", units)] if plots else []))
