"""planar6's walk experiments: free in the sagittal plane, and hung from its track (chapter 6).

- ``free``: Table 4.1's walk of seed 000 with the hip's x_sd, x_ed chosen for ZMP margin
  (:func:`biped.robots.planar6.hip_choice.choose_hip_ratios`, ``hip="zmp"``) or the thesis'
  0.45 / 0.45 (``hip="thesis"``), on the geared drive or the thesis' (``drive``);
- ``hung``: the trunk rides a track (Fig. 6.1); ``controller="all"`` runs every controller on
  the same gait for the Tables 6.1-6.2 comparison.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from biped.errors import ValidationError
from biped.params import ParameterSet
from biped.report.walk_words import speed_words
from biped.robots.experiment import (
    WalkExperiment,
    WalkFailedError,
    WalkOutcome,
    WalkSize,
    free_walk_outcome,
)
from biped.robots.planar6 import free_walk, hung
from biped.robots.planar6.free_walk import Planar6FreeResult
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.hip_choice import THESIS_RATIOS, HipChoice, choose_hip_ratios
from biped.robots.planar6.hung import HungResult
from biped.robots.planar6.params import JOINTS, Planar6Params
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.steps import FEWEST_STEPS, FEWEST_STEPS_MEASURED, check_steps
from biped.sim.walk_result import schema_summary
from biped.sim.walk_verdict import VerdictLimits, hung_verdict

if TYPE_CHECKING:
    from biped.report.free_walk_report import WalkView

__all__ = [
    "HIPS",
    "Planar6FreeOptions",
    "Planar6FreeWalk",
    "Planar6HungOptions",
    "Planar6HungWalk",
]

HIPS: tuple[str, ...] = ("zmp", "thesis")
"""Free planar6 hip choices: x_sd, x_ed for ZMP margin, or the thesis' 0.45 / 0.45."""

# A hung planar6 whose steady error passes this has lost its gait [deg].
_LOST_TRACK_DEG = 45.0


@dataclass(frozen=True)
class Planar6FreeOptions:
    """What free planar6 takes.

    Attributes:
        controller: :data:`biped.robots.planar6.free_walk.CONTROLLER`, the only one.
        steps: Number of steps.
        step_period_s: Override of the step period in [s].
        step_length_m: Override of the step length in [m].
        double_support_s: Override of the double-support time in [s].
        hip: One of :data:`HIPS`.
        drive: One of :data:`biped.robots.planar6.free_walk.DRIVES`.
        force: Simulate a plan whose own ZMP leaves its support (refused without it).
    """

    controller: str = free_walk.CONTROLLER
    steps: int = 10
    step_period_s: float | None = None
    step_length_m: float | None = None
    double_support_s: float | None = None
    hip: str = HIPS[0]
    drive: str = free_walk.DRIVES[0]
    force: bool = False

    def __post_init__(self) -> None:
        if self.hip not in HIPS:
            raise ValidationError("--hip", self.hip, f"one of {list(HIPS)}")
        if self.drive not in free_walk.DRIVES:
            raise ValidationError("--drive", self.drive, f"one of {list(free_walk.DRIVES)}")
        for option, value in (
            ("--step-period", self.step_period_s),
            ("--step-length", self.step_length_m),
            ("--double-support", self.double_support_s),
        ):
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ValidationError(option, value, "a finite number > 0")
        if self.controller != free_walk.CONTROLLER:
            raise ValidationError(
                "--controller",
                self.controller,
                f"one of {[free_walk.CONTROLLER]} (the others run with --hung)",
            )
        check_steps(self.steps)

    def gait_params(self, params: ParameterSet) -> Planar6GaitParams:
        """Table 4.1's planar6 walk with the step options applied.

        Args:
            params: planar6's parameters (its ``[gait]``).
        """
        gait = Planar6GaitParams.from_parameters(params, steps=self.steps)
        changes: dict[str, float] = {}
        if self.step_length_m is not None:
            changes["step_length_m"] = self.step_length_m
        if self.step_period_s is not None:
            changes["period_s"] = self.step_period_s
        if self.double_support_s is not None:
            changes["double_support_ratio"] = self.double_support_s / (
                self.step_period_s or gait.period_s
            )
        return gait.with_options(**changes) if changes else gait


@dataclass(frozen=True)
class Planar6HungOptions:
    """What hung planar6 takes.

    Attributes:
        controller: One of :data:`biped.robots.planar6.hung.CONTROLLERS`, or ``"all"``.
        steps: Number of steps.
        force: Accepted for every walk; a hung robot has no support to leave.
    """

    controller: str = "computed_torque"
    steps: int = 10
    force: bool = False

    def __post_init__(self) -> None:
        valid = (*hung.CONTROLLERS, "all")
        if self.controller not in valid:
            raise ValidationError("--controller", self.controller, f"one of {list(valid)}")
        check_steps(self.steps, FEWEST_STEPS_MEASURED, "with --hung")


def _check_hung_timing(params: ParameterSet, step_period_s: float, steps: int) -> None:
    """Refuse, before any work, an ``[experiment]`` timing the hung walk cannot run with.

    The control period samples the walk: each step must be a whole number of them, so that
    a sample falls on every step's start and end, where the steady window of Tables 6.1-6.2
    begins and ends (with none on them the window can be empty). The serial delay is held in
    a buffer of delay / period samples: at most a step (a command a step late drives another
    step; beyond the walk the buffer alone outgrows memory, 4.5 GiB for 1e6 s). The
    transient steps must end before the closing half step starts.

    Args:
        params: planar6's parameters (its ``[experiment]``).
        step_period_s: The gait's step period T_c in [s].
        steps: Steps of the walk.

    Raises:
        ValidationError: Naming the entry, its value as written and what is valid.
    """
    experiment = params.section("experiment")

    def refuse(key: str, valid: str) -> ValidationError:
        entry = experiment[key]
        return ValidationError(f"experiment.{key}", entry.value_as_written, valid, entry.unit)

    period_s = experiment["control_period"].value
    per_step = step_period_s / period_s
    if not (1.0 <= per_step <= 1e6 and abs(per_step - round(per_step)) <= 1e-6 * per_step):
        raise refuse(
            "control_period",
            f"a whole fraction of the step period T_c = {step_period_s:g} s (1 to 1e6 "
            "periods a step, so that a sample falls on each step's start and end)",
        )
    if not experiment["serial_delay"].value <= step_period_s:
        raise refuse("serial_delay", f"at most the step period T_c = {step_period_s:g} s")
    if not experiment["transient_steps"].value <= steps - 1:
        raise refuse(
            "transient_steps",
            f"at most --steps - 1 = {steps - 1} (the steady window runs from the end of the "
            "transient steps to the start of the closing half step)",
        )


def _step_length_error(
    robot: Planar6Params, gait: Planar6GaitParams, step_length_m: float
) -> ValidationError:
    """The error for a --step-length no hip placement reaches, with the longest that fits."""
    try:
        plan_walk(robot, gait)  # with the thesis' hip: says the longest step that fits
    except ValidationError as reach:
        return ValidationError(
            "--step-length",
            step_length_m,
            f"a step these legs reach (with the thesis' x_sd, x_ed: {reach.valid})",
        )
    return ValidationError(
        "--step-length",
        step_length_m,
        "a step these legs reach with some x_sd, x_ed (none searched does; --hip thesis "
        "reaches it)",
    )


def _free_headline(p: Planar6FreeResult) -> str:
    gait = p.plan.walk.pattern.gait
    return (
        f"planar6 free (x_sd/D_s {gait.x_sd_ratio:.2f}, x_ed/D_s "
        f"{gait.x_ed_ratio:.2f}): walked {p.steps_completed} of {p.steps_planned} "
        f"steps, {p.distance_m:.2f} m, in {p.sim_time_s:.1f} s "
        f"({speed_words(p.real_time_factor, 'x')}); joints within "
        f"{p.max_tracking_error_deg:.2f} deg, ZMP RMS {1000 * p.zmp_rms_error_m:.1f} mm, "
        f"CoP at least {1000 * p.min_support_margin_m:.1f} mm inside the "
        "contact polygon"
    )


class Planar6FreeWalk(WalkExperiment):
    """Free planar6 in the sagittal plane (:mod:`biped.robots.planar6.free_walk`)."""

    robot = "planar6"
    variant = "free"
    label = "planar6 free"
    takes = ("step_period_s", "step_length_m", "double_support_s", "hip", "drive")
    controllers = (free_walk.CONTROLLER,)

    def options(self, given: Mapping[str, object]) -> Planar6FreeOptions:
        return Planar6FreeOptions(**given)  # type: ignore[arg-type]

    def size(self, options: Planar6FreeOptions, params: ParameterSet) -> WalkSize:
        dt_s = params.timestep_s
        free = options.gait_params(params).with_options(rate_hz=1.0 / dt_s)
        return WalkSize.of_gait(free, FEWEST_STEPS)

    def run(
        self,
        options: Planar6FreeOptions,
        params: ParameterSet,
        out: Path | None,
        video: str | bool,
        progress: Callable[[float], None] | None,
    ) -> WalkOutcome:
        from biped.robots.planar6.free_report import free_walk_view

        gait = options.gait_params(params)
        extra: dict[str, object] = {"hip": options.hip, "thesis_x_sd_x_ed_ratio": THESIS_RATIOS}
        choice: HipChoice | None = None
        if options.hip == "zmp":
            robot = Planar6Params.from_parameters(params)
            try:
                choice = choose_hip_ratios(params, gait)
            except ValidationError:
                if options.step_length_m is None:
                    raise
                raise _step_length_error(robot, gait, options.step_length_m) from None
            gait = choice.gait(gait)
            extra |= {
                "planned_min_margin_m_chosen": choice.min_margin_m,
                "planned_min_margin_m_thesis": choice.thesis_min_margin_m,
            }
        else:
            gait = gait.with_options(x_sd_ratio=THESIS_RATIOS[0], x_ed_ratio=THESIS_RATIOS[1])
        result = free_walk.run_planar6_free(
            gait,
            options.drive,
            progress=progress,
            min_planned_margin_m=None if options.force else 0.0,
            params=params,
            hip=choice,
        )
        width_m = params.value("body", "foot_width")

        def view(walked: Planar6FreeResult) -> WalkView:
            return free_walk_view(walked, width_m)

        headline = _free_headline(result)
        return free_walk_outcome(options, result, params, headline, view, out, video, extra)


def _hung_summary(results: tuple[HungResult, ...], steps: int) -> dict[str, object]:
    best = min(results, key=lambda r: float(r.max_steady_error_deg.max()))
    busiest = int(np.argmax(best.saturated_pct))
    # The one schema: what a hung walk measures (no ZMP, support, COM or slip: the track
    # holds the trunk up), the best controller's when several ran.
    measured: dict[str, object] = {
        "robot": "planar6",
        "controller": best.controller if len(results) == 1 else "all",
        "fell": False,
        "fall_reason": "",
        "steps_planned": steps,
        "steps_completed": steps,
        "distance_m": float(best.trunk_x_m[-1] - best.trunk_x_m[0]),
        "sim_time_s": float(best.t[-1] - best.t[0]),
        "wall_s": best.wall_s,
        "real_time_factor": best.real_time_factor,
        "max_tracking_error_deg": float(best.max_error_deg.max()),
        "most_saturated_joint": JOINTS[busiest],
        "saturated_pct": dict(zip(JOINTS, best.saturated_pct.tolist(), strict=True)),
    }
    return {
        **schema_summary(measured),
        "hung": True,
        "max_steady_state_error_deg": best.steady_errors_deg(),
        "steady_window_s": list(best.steady_window_s),
        "controllers": {
            r.controller: {
                "max_steady_state_error_deg": r.steady_errors_deg(),
                "max_tracking_error_deg": float(r.max_error_deg.max()),
                "real_time_factor": r.real_time_factor,
            }
            for r in results
        },
    }


def _hung_headline(results: tuple[HungResult, ...], controller: object) -> str:
    errors = dict(results[0].steady_errors_deg()) if len(results) == 1 else {}
    if not errors:
        best = min(results, key=lambda h: float(h.max_steady_error_deg.max()))
        errors = best.steady_errors_deg()
    worst = max(errors.values())
    return f"planar6 hung ({controller}): max steady-state error {worst:.2f} deg " + ", ".join(
        f"{k} {v:.2f}" for k, v in errors.items()
    )


def _lost_track_error(h: HungResult, steps: int, outcome: WalkOutcome) -> WalkFailedError:
    column = int(np.argmax(h.max_steady_error_deg))
    first = int(np.argmax(np.degrees(np.abs(h.q_ref - h.q))[:, column] > _LOST_TRACK_DEG))
    busiest = int(np.argmax(h.saturated_pct))
    return WalkFailedError(
        "planar6",
        float(h.t[first]),
        f"{JOINTS[column]} lost its track by more than {_LOST_TRACK_DEG:g} deg",
        0,
        steps,
        JOINTS[busiest],
        float(h.saturated_pct[busiest]),
        outcome,
    )


class Planar6HungWalk(WalkExperiment):
    """planar6 hung from its track, seed 000's chapter 6 (:mod:`biped.robots.planar6.hung`)."""

    robot = "planar6"
    variant = "hung"
    label = "planar6 hung"
    takes = ()
    controllers = hung.CONTROLLERS

    def options(self, given: Mapping[str, object]) -> Planar6HungOptions:
        return Planar6HungOptions(**given)  # type: ignore[arg-type]

    def size(self, options: Planar6HungOptions, params: ParameterSet) -> WalkSize:
        dt_s = params.timestep_s
        period_s = params.value("experiment", "control_period")
        gait = Planar6GaitParams.from_parameters(
            params, steps=options.steps, rate_hz=1.0 / period_s
        )
        _check_hung_timing(params, gait.period_s, gait.steps)
        return WalkSize(
            steps=gait.steps,
            min_steps=FEWEST_STEPS_MEASURED,
            plan=lambda steps: gait.with_options(steps=steps),
            zmp_passes=0,
            physics_steps=lambda plan: round(plan.samples * period_s / dt_s),
            runs=len(hung.CONTROLLERS) if options.controller == "all" else 1,
        )

    def run(
        self,
        options: Planar6HungOptions,
        params: ParameterSet,
        out: Path | None,
        video: str | bool,
        progress: Callable[[float], None] | None,
    ) -> WalkOutcome:
        from biped.robots.planar6.hung_report import write_hung_report

        limits = VerdictLimits.from_section(params.section("verdict"))
        names = hung.CONTROLLERS if options.controller == "all" else (options.controller,)
        results: list[HungResult] = []
        for number, name in enumerate(names):

            def part(fraction: float, number: int = number) -> None:
                if progress is not None:
                    progress((number + fraction) / len(names))

            results.append(hung.run_hung(name, options.steps, part, params=params))
        summary = _hung_summary(tuple(results), options.steps)
        single = len(results) == 1
        verdict = (
            hung_verdict(float(results[0].max_steady_error_deg.max()), limits) if single else None
        )
        if verdict is not None:
            summary["verdict"] = verdict.summary()
        page = write_hung_report(tuple(results), out, video, verdict) if out is not None else None
        files = list(page.files) if page is not None else []
        headline = _hung_headline(tuple(results), summary["controller"])
        outcome = WalkOutcome(
            self.robot, options, summary, tuple(results), headline, files, verdict, page
        )
        worst = max(results, key=lambda r: float(r.max_steady_error_deg.max()))
        if single and float(worst.max_steady_error_deg.max()) > _LOST_TRACK_DEG:
            raise _lost_track_error(results[0], options.steps, outcome)
        return outcome
