"""The walk experiment of a planar model-file robot: free in its sagittal plane (``biped walk``).

The walk is the robot file's ``[walk]`` (its parameter set's, with any overrides) by seed
000's method; the step options change it, ``--hip`` says where the hip's x_sd, x_ed come
from (``zmp``: chosen for the largest smallest ZMP margin, as planar6's free walk does;
``thesis``: Table 4.1's 0.45 / 0.45). :mod:`biped.robots.model_file.planar_walk` plans and
simulates it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from biped.errors import ValidationError
from biped.gait.planar_hip import THESIS_RATIOS
from biped.params import ParameterSet
from biped.report.walk_words import speed_words
from biped.robots.experiment import (
    WalkExperiment,
    WalkOutcome,
    WalkSize,
    check_gait_overrides,
    free_walk_outcome,
)
from biped.robots.model_file.planar_legs import PlanarLegs, planar_legs
from biped.robots.model_file.planar_plan import PlanarFileGait, planar_gait
from biped.robots.model_file.planar_walk import CONTROLLERS, PlanarFileWalkResult, run_planar_walk
from biped.robots.model_file.walk_model import WalkingFile, WalkModel, build_walk_model

if TYPE_CHECKING:
    from biped.report.free_walk_report import WalkView
__all__ = ["HIPS", "PlanarFileWalk", "PlanarFileWalkOptions"]

HIPS: tuple[str, ...] = ("zmp", "thesis")
"""Where the hip's x_sd, x_ed come from; the first is the default."""


@dataclass(frozen=True)
class PlanarFileWalkOptions:
    """What a planar model-file robot's free walk takes.

    Attributes:
        controller: One of :data:`biped.robots.model_file.planar_walk.CONTROLLERS`.
        steps: Number of steps (10 when None).
        step_period_s: Override of the step period in [s].
        step_length_m: Override of the step length in [m].
        double_support_s: Override of the double-support time in [s].
        hip: One of :data:`HIPS`.
        force: Simulate a plan whose own ZMP leaves its support, or whose feed-forward
            torque exceeds a joint's limit (refused without it).
    """

    controller: str = CONTROLLERS[0]
    steps: int | None = None
    step_period_s: float | None = None
    step_length_m: float | None = None
    double_support_s: float | None = None
    hip: str = HIPS[0]
    force: bool = False

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ValidationError("--controller", self.controller, f"one of {list(CONTROLLERS)}")
        if self.steps is not None and (
            isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 2
        ):
            raise ValidationError("--steps", self.steps, "an integer >= 2")
        if self.hip not in HIPS:
            raise ValidationError("--hip", self.hip, f"one of {list(HIPS)}")
        check_gait_overrides(self.step_period_s, self.step_length_m, self.double_support_s)

    def gait(self, params: ParameterSet, legs: PlanarLegs) -> PlanarFileGait:
        """The gait these options walk (its x_sd, x_ed the thesis' until chosen).

        Args:
            params: The robot's parameters (``[walk]``, ``[planar_walk]``, ``[simulation]``).
            legs: The robot's legs (its ankle height).

        Raises:
            ValidationError: A gait value out of range.
        """
        period = self.step_period_s
        if self.double_support_s is not None and period is None:
            period = float(params.value("walk", "step_period"))
        if self.double_support_s is not None and not self.double_support_s < float(period or 0):
            raise ValidationError(
                "--double-support", self.double_support_s, f"shorter than the step, {period} s"
            )
        gait = planar_gait(
            params,
            legs.feet.l_an,
            10 if self.steps is None else self.steps,
            self.step_length_m,
            period,
            self.double_support_s,
        )
        thesis: PlanarFileGait = gait.with_options(
            x_sd_ratio=THESIS_RATIOS[0], x_ed_ratio=THESIS_RATIOS[1]
        )
        return thesis


def _headline(r: PlanarFileWalkResult) -> str:
    gait = r.plan.gait
    return (
        f"{r.robot} ({r.controller}, seed 000's method): walked {r.steps_completed} of "
        f"{r.steps_planned} steps in {r.sim_time_s:.1f} s ({speed_words(r.real_time_factor, 'x')}"
        f", planned in {r.plan.plan_wall_s:.1f} s, x_sd/D_s {gait.x_sd_ratio:g}, "
        f"x_ed/D_s {gait.x_ed_ratio:g}); joints within {r.max_tracking_error_deg:.2f} deg, "
        f"ZMP RMS {1000 * r.zmp_rms_error_m:.1f} mm, foot slip {1000 * r.slip_m:.1f} mm, CoP "
        f"at least {1000 * r.min_support_margin_m:.1f} mm inside the contact interval"
    )


class PlanarFileWalk(WalkExperiment):
    """A planar model-file robot free in its plane (:mod:`biped.robots.model_file.planar_walk`).

    Args:
        robot: The robot.
    """

    variant = "free"
    takes = ("step_period_s", "step_length_m", "double_support_s", "hip")
    controllers = CONTROLLERS

    def __init__(self, robot: WalkingFile) -> None:
        self.file_robot = robot
        self.robot = robot.name  # type: ignore[misc]
        self.label = robot.name  # type: ignore[misc]
        self._walk: dict[str, tuple[WalkModel, PlanarLegs]] = {}

    def options(self, given: Mapping[str, object]) -> PlanarFileWalkOptions:
        return PlanarFileWalkOptions(**given)  # type: ignore[arg-type]

    def walk_model(self, params: ParameterSet) -> tuple[WalkModel, PlanarLegs]:
        """The walk model of the robot with these parameters, and its legs.

        Args:
            params: The robot's parameters (friction, timestep).

        Raises:
            ValidationError: The model is not a planar biped of hip, knee and ankle hinges.
        """
        robot = self.file_robot
        model = robot.model(params=params)
        if model.xml not in self._walk:
            walk = build_walk_model(model.xml, model.names, robot.description)
            self._walk[model.xml] = (walk, planar_legs(walk.model, walk.names))
        return self._walk[model.xml]

    def size(self, options: PlanarFileWalkOptions, params: ParameterSet) -> WalkSize:
        _, legs = self.walk_model(params)
        return WalkSize.of_gait(options.gait(params, legs), 2)

    def run(
        self,
        options: PlanarFileWalkOptions,
        params: ParameterSet,
        out: Path | None,
        video: str | bool,
        progress: Callable[[float], None] | None,
    ) -> WalkOutcome:
        from biped.robots.model_file.planar_report import planar_view

        walk, legs = self.walk_model(params)
        result = run_planar_walk(
            self.file_robot.description,
            walk,
            legs,
            options.gait(params, legs),
            params,
            options.controller,
            progress,
            min_planned_margin_m=None if options.force else 0.0,
            refuse_torque=not options.force,
            choose_hip=options.hip == "zmp",
        )
        extra = {
            "hip": options.hip,
            "added": list(self.file_robot.built(params.timestep_s).added),
        }
        feet = self.file_robot.description.feet
        width_m = feet[0].size_m[1] if feet[0].size_m is not None else 0.0

        def view(walked: PlanarFileWalkResult) -> WalkView:
            return planar_view(walked, width_m)

        return free_walk_outcome(
            options, result, params, _headline(result), view, out, video, extra
        )
