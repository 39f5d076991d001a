"""A walk experiment: what a robot's package gives ``biped walk`` for one of its models.

Each robot lists its experiments (:meth:`biped.robots.robot.Robot.walk_experiments`), keyed by
model variant (``"free"``, ``"hung"``). An experiment turns the options a user gave into its
own frozen options record (refusing an option it does not take, by its CLI name), says how
big a walk is before anything is planned, and runs it: plan, episode, verdict, report.
:mod:`biped.jobs.walk` asks the registry for the experiment and never names a robot.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from biped.errors import BipedError, ValidationError
from biped.params import ParameterSet
from biped.sim.walk_result import WalkResult
from biped.sim.walk_verdict import VerdictLimits, WalkVerdict, free_walk_verdict

if TYPE_CHECKING:
    from biped.report.free_walk_report import WalkView
    from biped.report.walk_page import ReportPage

__all__ = [
    "OPTION_NAMES",
    "WalkExperiment",
    "WalkFailedError",
    "WalkOutcome",
    "WalkSize",
    "WalkVerdictError",
    "check_gait_overrides",
    "fall_error",
    "free_walk_outcome",
]


def check_gait_overrides(
    step_period_s: float | None, step_length_m: float | None, double_support_s: float | None
) -> None:
    """Refuse a gait override that is not a finite number > 0, by its option's name.

    Args:
        step_period_s: ``--step-period`` in [s], or None (not given).
        step_length_m: ``--step-length`` in [m], or None.
        double_support_s: ``--double-support`` in [s], or None.

    Raises:
        ValidationError: The first override that is not a finite number > 0.
    """
    given = (
        ("--step-period", step_period_s),
        ("--step-length", step_length_m),
        ("--double-support", double_support_s),
    )
    for option, value in given:
        if value is not None and not (math.isfinite(value) and value > 0.0):
            raise ValidationError(option, value, "a finite number > 0")


OPTION_NAMES: dict[str, str] = {
    "controller": "--controller",
    "steps": "--steps",
    "gait": "--gait",
    "step_period_s": "--step-period",
    "step_length_m": "--step-length",
    "double_support_s": "--double-support",
    "n_preview": "--preview",
    "zmp_passes": "--zmp-passes",
    "hip": "--hip",
    "drive": "--drive",
    "force": "--force",
}
"""The walk options an experiment may take, with the names the CLI gives them."""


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
        outcome: The walk up to the fall, its report written (None when not given):
            :func:`biped.jobs.walk.run_walk` writes its page and summary from it.
        step: The step under way at the fall (1-based; None when the walk does not say).
        foot: The foot that step moves (``"right"``, ``"left"``; None when not said).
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
        outcome: WalkOutcome | None = None,
        step: int | None = None,
        foot: str | None = None,
    ) -> None:
        self.robot = robot
        self.step = step
        self.foot = foot
        self.outcome = outcome
        self.time_s = time_s
        self.reason = reason
        self.steps_completed = steps_completed
        self.steps_planned = steps_planned
        self.joint = joint
        self.saturated_pct = saturated_pct
        saturation = (
            f"most saturated joint: {joint} ({saturated_pct:.1f} % of the time at its limit)"
            if saturated_pct > 0.0
            else "no joint saturated"
        )
        during = f" (in step {step}, which moves the {foot} foot)" if step and foot else ""
        super().__init__(
            f"{robot} fell at t = {time_s:.2f} s ({reason}) after {steps_completed} of "
            f"{steps_planned} steps{during}; {saturation}; try a slower or shorter step, or "
            "another --controller"
        )


@dataclass(frozen=True)
class WalkOutcome:
    """A finished walk.

    Attributes:
        robot: The robot's name.
        options: The experiment's own options record.
        summary: JSON-ready figures of merit (the ``--json`` output).
        result: The experiment's result (its own type).
        headline: One line saying what happened, for the terminal.
        report: Files written.
        verdict: Fell, stable, tracked, with the figures behind them (None where the run has
            no single verdict, e.g. a comparison of controllers).
        page: What the report's page says (None when no report was written).
    """

    robot: str
    options: Any
    summary: dict[str, object]
    result: Any
    headline: str
    report: list[Path] = field(default_factory=list)
    verdict: WalkVerdict | None = None
    page: ReportPage | None = None

    def raise_unless_ok(self) -> None:
        """Raise :class:`WalkVerdictError` unless the walk was stable and tracked its plan.

        (A fall was raised already, as :class:`WalkFailedError`.)
        """
        if self.verdict is not None and self.verdict.status != "ok":
            raise WalkVerdictError(self, self.verdict)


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
        super().__init__(f"{outcome.robot} {what}: {failed}")


@dataclass(frozen=True)
class WalkSize:
    """How big a walk is, for the memory check before anything is planned.

    Attributes:
        steps: Steps asked for.
        min_steps: Fewest steps the experiment walks.
        plan: The gait the walk plans for a number of steps (its ``samples`` are counted).
        zmp_passes: Second-stage preview passes of the plan (0: none).
        physics_steps: Physics steps simulated for a gait.
        runs: Walks run one after the other, each as big (a comparison of controllers).
    """

    steps: int
    min_steps: int
    plan: Callable[[int], Any]
    zmp_passes: int
    physics_steps: Callable[[Any], int]
    runs: int = 1

    @classmethod
    def of_gait(cls, gait: Any, min_steps: int, zmp_passes: int = 0) -> WalkSize:
        """A free walk that plans ``gait`` (its ``steps`` changed by the check) and simulates
        one physics step a sample of the plan.

        Args:
            gait: The gait (its ``steps``, ``with_options(steps=...)`` and ``samples``).
            min_steps: Fewest steps the experiment walks.
            zmp_passes: Second-stage preview passes of the plan (0: none).
        """
        return cls(
            steps=gait.steps,
            min_steps=min_steps,
            plan=lambda steps: gait.with_options(steps=steps),
            zmp_passes=zmp_passes,
            physics_steps=lambda plan: int(plan.samples),
        )


def fall_error(
    robot: str, result: WalkResult[Any], outcome: WalkOutcome | None = None
) -> WalkFailedError:
    """The :class:`WalkFailedError` of a free walk that fell.

    Args:
        robot: The robot's name.
        result: The walk, with the metrics every free walk keeps.
        outcome: The walk up to the fall, its report written.
    """
    return WalkFailedError(
        robot,
        float(result.fall_time_s or result.sim_time_s),
        result.fall_reason,
        result.steps_completed,
        result.steps_planned,
        result.most_saturated_joint,
        result.most_saturated_pct,
        outcome,
        *(result.step_at_fall() or (None, None)),
    )


def free_walk_outcome(
    options: Any,
    result: WalkResult[Any],
    params: ParameterSet,
    headline: str,
    view: Callable[[WalkResult[Any]], WalkView],
    out: Path | None,
    video: str | bool,
    extra: Mapping[str, object] | None = None,
) -> WalkOutcome:
    """Judge a free walk, write its report and say what happened: the same for every robot.

    The verdict is :func:`biped.sim.walk_verdict.free_walk_verdict` against the robot's
    ``[verdict]``; the summary the result's one schema, then ``extra``, then the verdict; the
    report :func:`biped.report.free_walk_report.write_free_walk_report`.

    Args:
        options: The experiment's options record.
        result: The walk.
        params: The robot's parameters (its ``[verdict]``).
        headline: One line saying what happened.
        view: What the walk's method adds to its report, from the result.
        out: Report folder; nothing is written when None.
        video: The report's video (``mp4``, ``gif``, ``none``).
        extra: The experiment's own summary entries.

    Raises:
        WalkFailedError: The robot fell (after the report is written).
    """
    from biped.report.free_walk_report import write_free_walk_report

    verdict = free_walk_verdict(result, VerdictLimits.from_section(params.section("verdict")))
    summary = {**result.summary(), **(extra or {}), "verdict": verdict.summary()}
    page = (
        write_free_walk_report(result, out, view(result), verdict, video)
        if out is not None
        else None
    )
    files = list(page.files) if page is not None else []
    outcome = WalkOutcome(result.robot, options, summary, result, headline, files, verdict, page)
    if result.fell:
        raise fall_error(result.robot, result, outcome)
    return outcome


class WalkExperiment(ABC):
    """One walk experiment of one robot.

    Attributes:
        robot: The robot's name.
        variant: The model it walks (``"free"``, ``"hung"``).
        label: How messages name it (``"spatial10"``, ``"planar6 hung"``).
        takes: The options of :data:`OPTION_NAMES` it takes besides ``controller``,
            ``steps`` and ``force``, which every experiment takes.
        controllers: The controllers it runs, the default first.
    """

    robot: ClassVar[str]
    variant: ClassVar[str]
    label: ClassVar[str]
    takes: ClassVar[tuple[str, ...]]
    controllers: ClassVar[tuple[str, ...]]

    @property
    def accepted(self) -> tuple[str, ...]:
        """Every option it takes."""
        return ("controller", "steps", "force", *self.takes)

    def check_taken(self, given: Mapping[str, object], takers: Callable[[str], list[str]]) -> None:
        """Refuse an option this experiment does not take, naming those that do.

        Args:
            given: The options given (name → value), None values left out.
            takers: The labels of the experiments that take an option.
        """
        for name, value in given.items():
            if name not in OPTION_NAMES:
                raise ValidationError("option", name, f"one of {', '.join(OPTION_NAMES)}")
            if name not in self.accepted:
                who = takers(name)
                verb = "takes" if len(who) == 1 else "take"
                raise ValidationError(
                    OPTION_NAMES[name],
                    value,
                    f"left out for {self.label}: only {' and '.join(who)} {verb} it",
                )

    @abstractmethod
    def options(self, given: Mapping[str, object]) -> Any:
        """The experiment's own options record from the options given.

        Args:
            given: Option name (of :data:`OPTION_NAMES`) → value; those not given left out.

        Raises:
            ValidationError: A value out of range, named by its CLI option.
        """

    @abstractmethod
    def size(self, options: Any, params: ParameterSet) -> WalkSize:
        """How big the walk is (for the memory check).

        Args:
            options: The experiment's options record.
            params: The robot's parameters.
        """

    @abstractmethod
    def run(
        self,
        options: Any,
        params: ParameterSet,
        out: Path | None,
        video: str | bool,
        progress: Callable[[float], None] | None,
    ) -> WalkOutcome:
        """Plan, simulate, judge and (with ``out``) write the report of one walk.

        Args:
            options: The experiment's options record.
            params: The robot's parameters, every number the walk uses (the verdict's
                thresholds are its ``[verdict]``).
            out: Report folder; nothing is written when None.
            video: The report's video: ``mp4``, ``gif`` or ``none`` (True is mp4, False
                none; :mod:`biped.report.video`).
            progress: Called now and then with the fraction simulated, in [0, 1].

        Raises:
            InfeasiblePlanError: The plan's own ZMP leaves its support (unless forced).
            WalkFailedError: The robot fell or lost its gait (after the report is written).
        """
