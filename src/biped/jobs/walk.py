"""The main job: plan a walk, run it on the MuJoCo plant, summarise it, write the report.

:func:`run_walk` picks the experiment from :class:`WalkOptions`:

- ``spatial10`` (default): free on flat ground (:mod:`biped.robots.spatial10.free_walk`), on Table
  4.1's walk of seed 001 (``gait="table_4_1"``, 10 s steps: 10 steps simulate 109 s) or the
  brisk walk of ``physics.toml`` (``gait="brisk"``, 1 s steps);
- ``planar6`` with ``hung``: the experiment of seed 000 chapter 6
  (:mod:`biped.robots.planar6.hung`); ``controller="all"`` runs every controller on the same
  gait for the Tables 6.1-6.2 comparison;
- ``planar6`` without ``hung``: free in the sagittal plane (:mod:`biped.robots.planar6.free_walk`),
  on Table 4.1's walk with the hip's x_sd, x_ed chosen for ZMP margin
  (:func:`biped.robots.planar6.hip_choice.choose_hip_ratios`, ``hip="zmp"``) or the thesis' 0.45 /
  0.45 (``hip="thesis"``).

How fast each walk runs against real time is measured by ``benchmarks/bench_mujoco_walk.py``
(``make bench``), not stated here.

A fall, or a walk the joints cannot follow, is written to the report and then raised as a
:class:`WalkFailedError` whose message says when, why and which joint saturated most.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from biped.errors import BipedError, ValidationError
from biped.jobs.budget import walk_estimate
from biped.resources import Estimate, check_size
from biped.robots.planar6 import JOINTS as PLANAR6_JOINTS
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6 import free_walk as planar6_free
from biped.robots.planar6 import hung as hung_planar6
from biped.robots.planar6.free_walk import Planar6FreeResult
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.hip_choice import THESIS_RATIOS, choose_hip_ratios
from biped.robots.planar6.hung import HungResult
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10 import free_walk as spatial10_free
from biped.robots.spatial10.free_walk import FreeWalkResult
from biped.robots.spatial10.gait import Spatial10GaitParams
from biped.sim.mjcf_parts import PhysicsParams
from biped.sim.walk_verdict import VerdictLimits, WalkVerdict, free_walk_verdict, hung_verdict

__all__ = [
    "GAITS",
    "HIPS",
    "ROBOTS",
    "WalkFailedError",
    "WalkOptions",
    "WalkOutcome",
    "WalkVerdictError",
    "check_walk_resources",
    "raise_failure",
    "run_walk",
    "verdict_limits",
]

ROBOTS: tuple[str, ...] = ("spatial10", "planar6")
GAITS: tuple[str, ...] = ("table_4_1", "brisk")
HIPS: tuple[str, ...] = ("zmp", "thesis")
"""Free planar6 hip choices: x_sd, x_ed for ZMP margin, or the thesis' 0.45 / 0.45."""

# A hung planar6 whose steady error passes this has lost its gait [deg].
_LOST_TRACK_DEG = 45.0


class WalkFailedError(BipedError):
    """The robot fell, or could not follow its gait (exit status 4).

    Attributes:
        robot: Robot name.
        time_s: When it happened in [s].
        reason: What was seen.
        steps_completed: Steps finished before it.
        steps_planned: Steps in the plan.
        joint: The joint most often saturated.
        saturated_pct: Its share of time at the limit in [%].
    """

    exit_status = 4

    def __init__(
        self,
        robot: str,
        time_s: float,
        reason: str,
        steps_completed: int,
        steps_planned: int,
        joint: str,
        saturated_pct: float,
    ) -> None:
        self.robot = robot
        self.time_s = time_s
        self.reason = reason
        self.steps_completed = steps_completed
        self.steps_planned = steps_planned
        self.joint = joint
        self.saturated_pct = saturated_pct
        super().__init__(
            f"{robot} fell at t = {time_s:.2f} s ({reason}) after {steps_completed} of "
            f"{steps_planned} steps; most saturated joint: {joint} ({saturated_pct:.1f} % of "
            "the time at its limit); try a slower or shorter step, or another --controller"
        )


class WalkVerdictError(BipedError):
    """The robot walked without falling, but was not stable (exit 5) or left its plan (6).

    Attributes:
        outcome: The finished walk, its report written.
        verdict: Its verdict.
    """

    def __init__(self, outcome: WalkOutcome, verdict: WalkVerdict) -> None:
        self.outcome = outcome
        self.verdict = verdict
        self.exit_status = 5 if verdict.status == "unstable" else 6
        what = "walked but was not stable" if self.exit_status == 5 else "left its plan"
        failed = "; ".join(c.describe() for c in verdict.failed())
        super().__init__(f"{outcome.options.robot} {what}: {failed}")


# The options that only some experiments take, with the option names the CLI gives them.
_OPTION_NAMES: dict[str, str] = {
    "gait": "--gait",
    "step_period_s": "--step-period",
    "step_length_m": "--step-length",
    "double_support_s": "--double-support",
    "n_preview": "--preview",
    "zmp_passes": "--zmp-passes",
    "hip": "--hip",
    "drive": "--drive",
}
_TAKES: dict[str, tuple[str, ...]] = {
    "spatial10": (
        "gait",
        "step_period_s",
        "step_length_m",
        "double_support_s",
        "n_preview",
        "zmp_passes",
    ),
    "planar6 free": ("step_period_s", "step_length_m", "double_support_s", "hip", "drive"),
    "planar6 hung": (),
}


@dataclass(frozen=True)
class WalkOptions:
    """What to walk.

    Attributes:
        robot: ``"spatial10"`` or ``"planar6"``.
        controller: Controller name; the robot's best when None; ``"all"`` for every one
            (hung planar6 only).
        hung: Hang planar6 from its track (seed 000's experiment); free in the sagittal
            plane without it.
        steps: Number of steps; 10 (Table 4.1's walk), 20 (brisk) or 10 (planar6) when None.
        gait: spatial10's gait, one of :data:`GAITS` (``"table_4_1"`` when None).
        step_period_s: Override of the step period in [s] (spatial10, free planar6).
        step_length_m: Override of the step length in [m] (spatial10, free planar6).
        double_support_s: Override of the double-support time in [s] (spatial10, free
            planar6).
        n_preview: spatial10: override of the preview length N (0: no preview).
        hip: Free planar6's x_sd, x_ed, one of :data:`HIPS` (``"zmp"`` when None).
        drive: Free planar6's drive, one of :data:`biped.robots.planar6.free_walk.DRIVES`
            (``"geared"`` when None).
        zmp_passes: spatial10: second-stage preview passes that correct the COM pattern for
            the model's leg masses (0: the thesis' plan, legs massless; 1 when None).
        force: Simulate a plan whose own ZMP leaves its support (refused without it).

    An option that the chosen robot and experiment do not take is refused, never ignored.
    """

    robot: str = "spatial10"
    controller: str | None = None
    hung: bool = False
    steps: int | None = None
    gait: str | None = None
    step_period_s: float | None = None
    step_length_m: float | None = None
    double_support_s: float | None = None
    n_preview: int | None = None
    hip: str | None = None
    drive: str | None = None
    zmp_passes: int | None = None
    force: bool = False

    @property
    def experiment(self) -> str:
        """``"spatial10"``, ``"planar6 free"`` or ``"planar6 hung"``."""
        if self.robot == "planar6":
            return "planar6 hung" if self.hung else "planar6 free"
        return self.robot

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise ValidationError("--robot", self.robot, f"one of {list(ROBOTS)}")
        if self.robot == "spatial10" and self.hung:
            raise ValidationError("--hung", True, "used with --robot planar6 only")
        for name, option in _OPTION_NAMES.items():
            value = getattr(self, name)
            if value is not None and name not in _TAKES[self.experiment]:
                takers = [e for e, names in _TAKES.items() if name in names]
                raise ValidationError(
                    option,
                    value,
                    f"left out for {self.experiment}: only {' and '.join(takers)} take it",
                )
        if self.gait is not None and self.gait not in GAITS:
            raise ValidationError("--gait", self.gait, f"one of {list(GAITS)}")
        if self.hip is not None and self.hip not in HIPS:
            raise ValidationError("--hip", self.hip, f"one of {list(HIPS)}")
        passes = self.zmp_passes
        if passes is not None and (
            isinstance(passes, bool) or not isinstance(passes, int) or not 0 <= passes <= 5
        ):
            raise ValidationError("--zmp-passes", passes, "an integer from 0 to 5")
        if self.drive is not None and self.drive not in planar6_free.DRIVES:
            raise ValidationError("--drive", self.drive, f"one of {list(planar6_free.DRIVES)}")
        for name in ("step_period_s", "step_length_m", "double_support_s"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ValidationError(_OPTION_NAMES[name], value, "a finite number > 0")
        if self.robot == "planar6":
            valid = (*hung_planar6.CONTROLLERS, "all") if self.hung else (planar6_free.CONTROLLER,)
        else:
            valid = spatial10_free.CONTROLLERS
        if self.controller is not None and self.controller not in valid:
            hint = " (the others run with --hung)" if self.robot == "planar6" else ""
            raise ValidationError("--controller", self.controller, f"one of {list(valid)}{hint}")
        minimum = 3 if self.robot == "planar6" else 2
        if self.steps is not None and (isinstance(self.steps, bool) or self.steps < minimum):
            raise ValidationError("--steps", self.steps, f"an integer >= {minimum}")


@dataclass(frozen=True)
class WalkOutcome:
    """A finished walk.

    Attributes:
        options: What was asked.
        summary: JSON-ready figures of merit (the ``--json`` output).
        free: The spatial10 result, if that was the robot.
        hung: The planar6 results (one per controller), if it was hung.
        planar6: The free planar6 result, if that was the walk.
        report: Files written.
        verdict: Fell, stable, tracked, with the figures behind them (None for a comparison
            of every hung controller, which has no single verdict).
    """

    options: WalkOptions
    summary: dict[str, object]
    free: FreeWalkResult | None = None
    hung: tuple[HungResult, ...] = ()
    planar6: Planar6FreeResult | None = None
    report: list[Path] = field(default_factory=list)
    verdict: WalkVerdict | None = None

    def raise_unless_ok(self) -> None:
        """Raise :class:`WalkVerdictError` unless the walk was stable and tracked its plan.

        (A fall was raised already, as :class:`WalkFailedError`.)
        """
        if self.verdict is not None and self.verdict.status != "ok":
            raise WalkVerdictError(self, self.verdict)


def _spatial10_gait(options: WalkOptions) -> Spatial10GaitParams:
    brisk = options.gait == "brisk"
    steps = options.steps if options.steps is not None else (20 if brisk else 10)
    gait = spatial10_free.brisk_gait(steps) if brisk else spatial10_free.table_4_1_gait(steps)
    changes: dict[str, float | int] = {
        name: value
        for name, value in (
            ("step_period_s", options.step_period_s),
            ("step_length_m", options.step_length_m),
            ("double_support_s", options.double_support_s),
            ("n_preview", options.n_preview),
        )
        if value is not None
    }
    return gait.with_options(**changes) if changes else gait


def _hung_summary(results: tuple[HungResult, ...]) -> dict[str, object]:
    best = min(results, key=lambda r: float(r.max_steady_error_deg.max()))
    return {
        "robot": "planar6",
        "hung": True,
        "controller": best.controller if len(results) == 1 else "all",
        "fell": False,
        "real_time_factor": best.real_time_factor,
        "max_tracking_error_deg": float(best.max_error_deg.max()),
        "zmp_rms_error_m": None,
        "max_steady_state_error_deg": best.steady_errors_deg(),
        "steady_window_s": list(best.steady_window_s),
        "saturated_pct": dict(zip(PLANAR6_JOINTS, best.saturated_pct.tolist(), strict=True)),
        "controllers": {
            r.controller: {
                "max_steady_state_error_deg": r.steady_errors_deg(),
                "max_tracking_error_deg": float(r.max_error_deg.max()),
                "real_time_factor": r.real_time_factor,
            }
            for r in results
        },
    }


def check_walk_resources(options: WalkOptions) -> Estimate:
    """Refuse, before any work, a walk whose plan and simulation would not fit in memory.

    Args:
        options: What to walk.

    Returns:
        The walk's estimate (peak memory, time on the machine the costs were measured on).

    Raises:
        ResourceError: It would need more memory than this machine can give one run; the
            message says how many steps fit.
    """
    physics = PhysicsParams.load()
    dt_s = physics.timestep_s
    if options.robot == "spatial10":
        spatial = _spatial10_gait(options)
        passes = options.zmp_passes if options.zmp_passes is not None else 1

        def estimate(steps: int) -> Estimate:
            gait = spatial.with_options(steps=steps)
            return walk_estimate(gait, passes, gait.samples)

        return check_size("--steps", spatial.steps, estimate, 2, "steps", "shorten the step")
    if not options.hung:
        free = _planar6_gait(options).with_options(rate_hz=1.0 / dt_s)

        def estimate_free(steps: int) -> Estimate:
            gait = free.with_options(steps=steps)
            return walk_estimate(gait, 0, gait.samples)

        return check_size("--steps", free.steps, estimate_free, 3, "steps", "shorten the step")
    period_s = physics.value("planar6_experiment", "control_period")
    runs = len(hung_planar6.CONTROLLERS) if options.controller == "all" else 1
    hung = Planar6GaitParams.load(steps=options.steps if options.steps is not None else 10)
    hung = hung.with_options(rate_hz=1.0 / period_s)

    def estimate_hung(steps: int) -> Estimate:
        gait = hung.with_options(steps=steps)
        one = walk_estimate(gait, 0, round(gait.samples * period_s / dt_s))
        return Estimate(one.memory_bytes * runs, one.time_s * runs)

    return check_size("--steps", hung.steps, estimate_hung, 3, "steps", "shorten the step")


def verdict_limits() -> VerdictLimits:
    """The verdict's thresholds of the shipped ``physics.toml`` (section ``[verdict]``)."""
    return VerdictLimits.from_section(PhysicsParams.load().sections["verdict"])


def run_walk(
    options: WalkOptions,
    out: Path | None = None,
    video: bool = True,
    progress: Callable[[float], None] | None = None,
) -> WalkOutcome:
    """Plan, simulate, summarise and (with ``out``) write the report of one walk.

    Args:
        options: What to walk.
        out: Report folder; nothing is written when None.
        video: Write the animation into the report.
        progress: Called now and then with the fraction simulated, in [0, 1].

    Returns:
        The outcome, with its verdict (fell, stable, tracked). A walk that did not fall but
        was unstable or left its plan is returned; :meth:`WalkOutcome.raise_unless_ok`
        turns that into an error.

    Raises:
        ValidationError: Bad options.
        InfeasiblePlanError: The plan's own ZMP leaves its support (unless ``force``),
            before anything is simulated.
        WalkFailedError: The robot fell or lost its gait (after the report is written).
    """
    from biped.report.walk_report import write_free_report, write_hung_report

    check_walk_resources(options)
    limits = verdict_limits()
    check = None if options.force else 0.0
    if options.robot == "spatial10":
        gait = _spatial10_gait(options)
        passes = options.zmp_passes if options.zmp_passes is not None else 1
        result = spatial10_free.run_free_walk(
            gait,
            options.controller or spatial10_free.CONTROLLERS[0],
            progress,
            passes,
            min_planned_margin_m=check,
        )
        verdict = free_walk_verdict(result, limits)
        summary = {**result.summary(), "zmp_passes": passes, "verdict": verdict.summary()}
        files = write_free_report(result, out, video, verdict) if out is not None else []
        outcome = WalkOutcome(options, summary, free=result, report=files, verdict=verdict)
        if result.fell:
            raise_failure(outcome)
        return outcome
    if not options.hung:
        return _run_planar6_free(options, out, video, progress, limits)
    names = (
        hung_planar6.CONTROLLERS
        if options.controller == "all"
        else (options.controller or "computed_torque",)
    )
    steps = options.steps if options.steps is not None else 10
    results: list[HungResult] = []
    for number, name in enumerate(names):

        def part(fraction: float, number: int = number) -> None:
            if progress is not None:
                progress((number + fraction) / len(names))

        results.append(hung_planar6.run_hung(name, steps, part))
    summary = _hung_summary(tuple(results))
    summary["steps_completed"] = steps
    single = len(results) == 1
    hung_v = hung_verdict(float(results[0].max_steady_error_deg.max()), limits) if single else None
    if hung_v is not None:
        summary["verdict"] = hung_v.summary()
    files = write_hung_report(tuple(results), out, video, hung_v) if out is not None else []
    outcome = WalkOutcome(options, summary, hung=tuple(results), report=files, verdict=hung_v)
    worst = max(results, key=lambda r: float(r.max_steady_error_deg.max()))
    if single and float(worst.max_steady_error_deg.max()) > _LOST_TRACK_DEG:
        raise_failure(outcome)
    return outcome


def _planar6_gait(options: WalkOptions) -> Planar6GaitParams:
    """Table 4.1's planar6 walk with the step options applied."""
    gait = Planar6GaitParams.load(steps=options.steps if options.steps is not None else 10)
    changes: dict[str, float] = {}
    if options.step_length_m is not None:
        changes["step_length_m"] = options.step_length_m
    if options.step_period_s is not None:
        changes["period_s"] = options.step_period_s
    if options.double_support_s is not None:
        changes["double_support_ratio"] = options.double_support_s / (
            options.step_period_s or gait.period_s
        )
    return gait.with_options(**changes) if changes else gait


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


def _run_planar6_free(
    options: WalkOptions,
    out: Path | None,
    video: bool,
    progress: Callable[[float], None] | None,
    limits: VerdictLimits,
) -> WalkOutcome:
    """Free planar6: choose the hip (unless the thesis' is asked for), walk, report."""
    from biped.robots.planar6.free_report import write_planar6_free_report

    gait = _planar6_gait(options)
    hip = options.hip or "zmp"
    extra: dict[str, object] = {"hip": hip, "thesis_x_sd_x_ed_ratio": THESIS_RATIOS}
    if hip == "zmp":
        robot = Planar6Params.load()
        try:
            choice = choose_hip_ratios(robot, gait)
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
    result = planar6_free.run_planar6_free(
        gait,
        options.drive or "geared",
        progress=progress,
        min_planned_margin_m=None if options.force else 0.0,
    )
    verdict = free_walk_verdict(result, limits)
    extra["verdict"] = verdict.summary()
    summary = {**result.summary(), **extra}
    files = write_planar6_free_report(result, out, video, extra, verdict) if out is not None else []
    outcome = WalkOutcome(options, summary, planar6=result, report=files, verdict=verdict)
    if result.fell:
        raise_failure(outcome)
    return outcome


def raise_failure(outcome: WalkOutcome) -> None:
    """Raise the :class:`WalkFailedError` that an outcome's fall or lost gait calls for.

    Args:
        outcome: A finished walk that fell (spatial10) or lost its gait (planar6).
    """
    free = outcome.free if outcome.free is not None else outcome.planar6
    if free is not None:
        joint = free.most_saturated_joint
        raise WalkFailedError(
            "spatial10" if outcome.free is not None else "planar6",
            float(free.fall_time_s or free.sim_time_s),
            free.fall_reason,
            free.steps_completed,
            free.steps_planned,
            joint,
            float(free.saturated_pct[list(free.joint_names).index(joint)]),
        )
    h = outcome.hung[0]
    column = int(np.argmax(h.max_steady_error_deg))
    first = int(np.argmax(np.degrees(np.abs(h.q_ref - h.q))[:, column] > _LOST_TRACK_DEG))
    busiest = int(np.argmax(h.saturated_pct))
    raise WalkFailedError(
        "planar6",
        float(h.t[first]),
        f"{PLANAR6_JOINTS[column]} lost its track by more than {_LOST_TRACK_DEG:g} deg",
        0,
        planned if isinstance(planned := outcome.summary.get("steps_completed"), int) else 0,
        PLANAR6_JOINTS[busiest],
        float(h.saturated_pct[busiest]),
    )
