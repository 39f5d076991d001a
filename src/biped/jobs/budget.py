"""What a command will take, from its arguments alone, before any work starts.

Each part of a run costs a line, a fixed part plus a part per unit (a sample of the walk, a
value written to CSV, a frame of an animation), measured and written down in
``robots/data/budget.toml`` (``benchmarks/bench_memory.py`` measures the lines again). A
run's peak memory is its plan's plus the largest of its outputs' — the CSV files, the plots
and the animation are made one after the other, each freeing what it took — times the
margin of that file; its time is the sum of its parts.

The estimates of a walk grow linearly with its number of samples: duration × rate for
planar6 (100 Hz by default), duration / dt for spatial10 (1 kHz by default). The CLI checks
them with :func:`biped.resources.check_size` before any work starts.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from biped.actuation.study import StudyConfig
from biped.errors import ValidationError
from biped.params import load_data_file
from biped.resources import Estimate
from biped.robots import planar6, spatial10
from biped.robots.planar6 import animation as planar6_animation
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10 import animation as spatial10_animation
from biped.robots.spatial10.gait import Spatial10GaitParams

__all__ = [
    "Cost",
    "costs",
    "motor_study_estimate",
    "planar6_gait_estimate",
    "spatial10_gait_estimate",
    "walk_estimate",
    "walk_plan_estimate",
    "zmp_study_estimate",
]

# Values per row of the CSV files of ``biped gait``: joints.csv (t, q, dq) and the robot's
# own tables (planar6: task_space.csv, t + 8 coordinates and their rates; spatial10:
# com_zmp.csv, 14 columns, and feet.csv, t + three points in 3D).
_PLANAR6_CSV_VALUES = 1 + 2 * len(planar6.JOINTS) + 17
_SPATIAL10_CSV_VALUES = 1 + 2 * len(spatial10.JOINTS) + 14 + 10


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


def _run(plan: tuple[str, float], *outputs: tuple[str, float]) -> Estimate:
    """The plan's peak plus the largest output's, times the margin; the times added."""
    table = costs()
    part, units = plan
    memory = table[part].memory_bytes(units)
    memory += max((table[name].memory_bytes(size) for name, size in outputs), default=0.0)
    time = table[part].time_s(units) + sum(table[name].time_s(size) for name, size in outputs)
    return Estimate(_margin() * memory, time)


def _csv_rows(samples: int, decimate: int) -> int:
    if isinstance(decimate, bool) or not isinstance(decimate, int) or decimate < 1:
        raise ValidationError("--decimate", decimate, "an integer >= 1")
    return -(-samples // decimate)


def planar6_gait_estimate(
    gait: Planar6GaitParams,
    out: bool = False,
    plots: bool = True,
    gif: bool = True,
    decimate: int = 1,
) -> Estimate:
    """What ``biped gait planar6`` takes: the plan and, with ``--out``, its files.

    Args:
        gait: The gait to plan (its samples: duration × rate).
        out: Files are written (``--out``).
        plots: The PNG plots are written (with ``out``).
        gif: The animation is written (with ``out``).
        decimate: Every ``decimate``-th sample goes to the CSV files.
    """
    n = gait.samples
    outputs = []
    if out:
        outputs.append(("csv", _PLANAR6_CSV_VALUES * _csv_rows(n, decimate)))
        if plots:
            outputs.append(("planar6_plots", n))
        if gif:
            outputs.append(("planar6_gif", planar6_animation.frame_count(n, 1.0 / gait.rate_hz)))
    return _run(("planar6_plan", n), *outputs)


def spatial10_gait_estimate(
    gait: Spatial10GaitParams,
    out: bool = False,
    plots: bool = True,
    gif: bool = True,
    decimate: int = 1,
) -> Estimate:
    """What ``biped gait spatial10`` takes: the plan and, with ``--out``, its files.

    Args:
        gait: The gait to plan (its samples: duration / dt).
        out: Files are written (``--out``).
        plots: The PNG plots are written (with ``out``).
        gif: The animation is written (with ``out``).
        decimate: Every ``decimate``-th sample goes to the CSV files.
    """
    n = gait.samples
    outputs = []
    if out:
        outputs.append(("csv", _SPATIAL10_CSV_VALUES * _csv_rows(n, decimate)))
        if plots:
            outputs.append(("spatial10_plots", n))
        if gif:
            outputs.append(("spatial10_gif", min(n, spatial10_animation.FRAMES)))
    return _run(("spatial10_plan", n), *outputs)


def walk_plan_estimate(
    gait: Planar6GaitParams | Spatial10GaitParams, zmp_passes: int = 0
) -> Estimate:
    """What planning a ``biped walk`` takes (not its simulation nor its report).

    ``biped walk`` plans spatial10 with :func:`biped.robots.spatial10.gait.plan_walk`, against
    the full mass model when ``zmp_passes`` >= 1, and planar6 at the rate it simulates (the
    physics timestep free, the control period hung). Call it with the gait the walk plans,
    before it plans, as :func:`biped.jobs.walk.check_walk_resources` does with the gait of
    the walk experiment's :class:`biped.robots.experiment.WalkSize` (docs/resources.md).

    Args:
        gait: The gait as the walk plans it (planar6: at the rate it samples it).
        zmp_passes: spatial10's second-stage passes against the full mass model (0: none).
    """
    if isinstance(gait, Planar6GaitParams):
        return _run(("planar6_plan", gait.samples))
    part = "spatial10_model_plan" if zmp_passes >= 1 else "spatial10_plan"
    return _run((part, gait.samples))


def walk_estimate(
    gait: Planar6GaitParams | Spatial10GaitParams, zmp_passes: int, physics_steps: int
) -> Estimate:
    """What a whole ``biped walk`` takes: its plan, then the closed loop and report on top.

    Args:
        gait: The gait as the walk plans it (see :func:`walk_plan_estimate`).
        zmp_passes: spatial10's second-stage passes (0: none).
        physics_steps: Physics steps the walk simulates.
    """
    plan = walk_plan_estimate(gait, zmp_passes)
    simulation = costs()["walk_simulation"]
    return Estimate(
        plan.memory_bytes + _margin() * simulation.memory_bytes(physics_steps),
        plan.time_s + simulation.time_s(physics_steps),
    )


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
