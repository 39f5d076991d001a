"""The walk experiment of a 3D model-file robot: free on flat ground (``biped walk``).

The walk is the robot file's ``[walk]`` (its parameter set's, with any overrides), the step
options change it; :mod:`biped.robots.model_file.walk3d` plans and simulates it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from biped.errors import ValidationError
from biped.params import ParameterSet
from biped.report.walk_words import speed_words
from biped.robots.experiment import (
    WalkExperiment,
    WalkOutcome,
    WalkSize,
    check_gait_overrides,
    free_walk_outcome,
)
from biped.robots.model_file.walk3d import CONTROLLERS, FileWalkResult, run_walk3d
from biped.robots.model_file.walk3d_plan import Walk3dGait
from biped.robots.model_file.walk_model import WalkingFile, WalkModel, build_walk_model

__all__ = ["FileWalk", "FileWalkOptions"]


@dataclass(frozen=True)
class FileWalkOptions:
    """What a 3D model-file robot's free walk takes.

    Attributes:
        controller: One of :data:`biped.robots.model_file.walk3d.CONTROLLERS`.
        steps: Number of steps (10 when None).
        step_period_s: Override of the step period in [s].
        step_length_m: Override of the step length in [m].
        double_support_s: Override of the double-support time in [s].
        zmp_passes: Second-stage preview passes against the model's own ZMP (0: none).
        force: Simulate a plan whose own ZMP leaves its support, or whose feed-forward
            torque exceeds a joint's limit (refused without it).
    """

    controller: str = CONTROLLERS[0]
    steps: int | None = None
    step_period_s: float | None = None
    step_length_m: float | None = None
    double_support_s: float | None = None
    zmp_passes: int = 1
    force: bool = False

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ValidationError("--controller", self.controller, f"one of {list(CONTROLLERS)}")
        if self.steps is not None and (
            isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 2
        ):
            raise ValidationError("--steps", self.steps, "an integer >= 2")
        passes = self.zmp_passes
        if isinstance(passes, bool) or not isinstance(passes, int) or not 0 <= passes <= 3:
            raise ValidationError("--zmp-passes", passes, "an integer from 0 to 3")
        check_gait_overrides(self.step_period_s, self.step_length_m, self.double_support_s)

    def gait(self, params: ParameterSet) -> Walk3dGait:
        """The gait these options walk.

        Args:
            params: The robot's parameters (``[walk]``, ``[simulation]``).
        """
        walk = params.section("walk")

        def pick(override: float | None, key: str) -> float:
            return float(walk[key].value) if override is None else override

        return Walk3dGait(
            steps=10 if self.steps is None else self.steps,
            step_length_m=pick(self.step_length_m, "step_length"),
            step_period_s=pick(self.step_period_s, "step_period"),
            double_support_s=pick(self.double_support_s, "double_support"),
            foot_lift_m=float(walk["foot_lift"].value),
            com_height_m=float(walk["com_height"].value),
            zmp_inset_m=float(walk["zmp_inset"].value) if "zmp_inset" in walk else 0.0,
            dt_s=params.timestep_s,
            zmp_passes=self.zmp_passes,
        )


def _headline(r: FileWalkResult) -> str:
    return (
        f"{r.robot} ({r.controller}): walked {r.steps_completed} of {r.steps_planned} steps "
        f"in {r.sim_time_s:.1f} s ({speed_words(r.real_time_factor, 'x')}, planned in "
        f"{r.plan.plan_wall_s:.1f} s); joints within {r.max_tracking_error_deg:.2f} deg, ZMP "
        f"RMS {1000 * r.zmp_rms_error_m:.1f} mm, foot slip {1000 * r.slip_m:.1f} mm, CoP at "
        f"least {1000 * r.min_support_margin_m:.1f} mm inside the contact polygon"
    )


class FileWalk(WalkExperiment):
    """A 3D model-file robot free on flat ground (:mod:`biped.robots.model_file.walk3d`).

    Args:
        robot: The robot.
    """

    variant = "free"
    takes = ("step_period_s", "step_length_m", "double_support_s", "zmp_passes")
    controllers = CONTROLLERS

    def __init__(self, robot: WalkingFile) -> None:
        self.file_robot = robot
        self.robot = robot.name  # type: ignore[misc]
        self.label = robot.name  # type: ignore[misc]

    def options(self, given: Mapping[str, object]) -> FileWalkOptions:
        return FileWalkOptions(**given)  # type: ignore[arg-type]

    def size(self, options: FileWalkOptions, params: ParameterSet) -> WalkSize:
        gait = options.gait(params)
        return WalkSize(
            steps=gait.steps,
            min_steps=2,
            plan=lambda steps: gait.with_options(steps=steps),
            zmp_passes=options.zmp_passes,
            physics_steps=lambda plan: int(plan.samples),
        )

    def walk_model(self, params: ParameterSet) -> WalkModel:
        """The walk model of the robot with these parameters (friction, timestep).

        Args:
            params: The robot's parameters.
        """
        robot = self.file_robot
        model = robot.model(params=params)
        return build_walk_model(model.xml, model.names, robot.description)

    def run(
        self,
        options: FileWalkOptions,
        params: ParameterSet,
        out: Path | None,
        video: str | bool,
        progress: Callable[[float], None] | None,
    ) -> WalkOutcome:
        from biped.robots.model_file.walk3d_report import walk3d_view

        result = run_walk3d(
            self.file_robot.description,
            self.walk_model(params),
            options.gait(params),
            params,
            options.controller,
            progress,
            min_planned_margin_m=None if options.force else 0.0,
            refuse_torque=not options.force,
        )
        extra = {"added": list(self.file_robot.built(params.timestep_s).added)}
        return free_walk_outcome(
            options, result, params, _headline(result), walk3d_view, out, video, extra
        )
