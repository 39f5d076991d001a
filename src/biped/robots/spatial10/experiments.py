"""spatial10's walk experiment: free on flat ground, Table 4.1's walk or the brisk one.

``gait="table_4_1"`` is seed 001's walk (10 s steps: 10 steps simulate 109 s), ``"brisk"`` the
1 s steps of ``spatial10.toml`` [brisk_walk]; the step options change either.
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
from biped.robots.spatial10 import free_walk
from biped.robots.spatial10.free_walk import FreeWalkResult
from biped.robots.spatial10.gait import Spatial10GaitParams
from biped.robots.steps import check_steps

__all__ = ["GAITS", "Spatial10Walk", "Spatial10WalkOptions"]

GAITS: tuple[str, ...] = ("table_4_1", "brisk")
"""spatial10's walks: seed 001's Table 4.1 walk, or the brisk one of [brisk_walk]."""


@dataclass(frozen=True)
class Spatial10WalkOptions:
    """What spatial10's free walk takes.

    Attributes:
        controller: One of :data:`biped.robots.spatial10.free_walk.CONTROLLERS`.
        steps: Number of steps; 10 for Table 4.1's walk, 20 for the brisk one when None.
        gait: One of :data:`GAITS`.
        step_period_s: Override of the step period in [s].
        step_length_m: Override of the step length in [m].
        double_support_s: Override of the double-support time in [s].
        n_preview: Override of the preview length N (0: no preview).
        zmp_passes: Second-stage preview passes that correct the COM pattern for the
            model's leg masses (0: the thesis' plan, legs massless).
        force: Simulate a plan whose own ZMP leaves its support (refused without it).
    """

    controller: str = free_walk.CONTROLLERS[0]
    steps: int | None = None
    gait: str = GAITS[0]
    step_period_s: float | None = None
    step_length_m: float | None = None
    double_support_s: float | None = None
    n_preview: int | None = None
    zmp_passes: int = 1
    force: bool = False

    def __post_init__(self) -> None:
        if self.gait not in GAITS:
            raise ValidationError("--gait", self.gait, f"one of {list(GAITS)}")
        passes = self.zmp_passes
        if isinstance(passes, bool) or not isinstance(passes, int) or not 0 <= passes <= 5:
            raise ValidationError("--zmp-passes", passes, "an integer from 0 to 5")
        check_gait_overrides(self.step_period_s, self.step_length_m, self.double_support_s)
        if self.controller not in free_walk.CONTROLLERS:
            raise ValidationError(
                "--controller", self.controller, f"one of {list(free_walk.CONTROLLERS)}"
            )
        if self.steps is not None:
            check_steps(self.steps)

    def gait_params(self, params: ParameterSet) -> Spatial10GaitParams:
        """The gait these options walk.

        Args:
            params: spatial10's parameters (``[gait]``, ``[brisk_walk]``).
        """
        brisk = self.gait == "brisk"
        steps = self.steps if self.steps is not None else (20 if brisk else 10)
        make = free_walk.brisk_gait if brisk else free_walk.table_4_1_gait
        gait = make(steps, params)
        changes: dict[str, float | int] = {
            name: value
            for name, value in (
                ("step_period_s", self.step_period_s),
                ("step_length_m", self.step_length_m),
                ("double_support_s", self.double_support_s),
                ("n_preview", self.n_preview),
            )
            if value is not None
        }
        return gait.with_options(**changes) if changes else gait


def _headline(r: FreeWalkResult) -> str:
    com = r.com_error_m
    com_mm = 1000 * float(com.max()) if com is not None else float("nan")
    return (
        f"spatial10 ({r.controller}): walked {r.steps_completed} of {r.steps_planned} steps "
        f"in {r.sim_time_s:.1f} s ({speed_words(r.real_time_factor, 'x')}); "
        f"joints within {r.max_tracking_error_deg:.2f} deg, ZMP RMS "
        f"{1000 * r.zmp_rms_error_m:.1f} mm, COM within "
        f"{com_mm:.1f} mm, foot slip {1000 * r.slip_m:.1f} mm, "
        f"CoP at least {1000 * r.min_support_margin_m:.1f} mm inside the "
        "contact polygon"
    )


class Spatial10Walk(WalkExperiment):
    """spatial10 free on flat ground (:mod:`biped.robots.spatial10.free_walk`)."""

    robot = "spatial10"
    variant = "free"
    label = "spatial10"
    takes = (
        "gait",
        "step_period_s",
        "step_length_m",
        "double_support_s",
        "n_preview",
        "zmp_passes",
    )
    controllers = free_walk.CONTROLLERS

    def options(self, given: Mapping[str, object]) -> Spatial10WalkOptions:
        return Spatial10WalkOptions(**given)  # type: ignore[arg-type]

    def size(self, options: Spatial10WalkOptions, params: ParameterSet) -> WalkSize:
        gait = options.gait_params(params)
        return WalkSize(
            steps=gait.steps,
            min_steps=2,
            plan=lambda steps: gait.with_options(steps=steps),
            zmp_passes=options.zmp_passes,
            physics_steps=lambda plan: int(plan.samples),
        )

    def run(
        self,
        options: Spatial10WalkOptions,
        params: ParameterSet,
        out: Path | None,
        video: str | bool,
        progress: Callable[[float], None] | None,
    ) -> WalkOutcome:
        from biped.robots.spatial10.report import free_walk_view

        result = free_walk.run_free_walk(
            options.gait_params(params),
            options.controller,
            progress,
            options.zmp_passes,
            min_planned_margin_m=None if options.force else 0.0,
            params=params,
        )
        extra = {"zmp_passes": options.zmp_passes}
        return free_walk_outcome(
            options, result, params, _headline(result), free_walk_view, out, video, extra
        )
