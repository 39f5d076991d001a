"""The main job: plan a walk, run it on the MuJoCo plant, summarise it, write the report.

:func:`run_walk` asks the registry for the robot of :class:`WalkOptions` and for its walk
experiment (:meth:`biped.robots.robot.Robot.walk_experiments`: ``hung`` picks the hung
model, the free one otherwise), which turns the options into its own record, plans,
simulates, judges and writes the report. Every number the walk uses comes from one
:class:`~biped.params.ParameterSet`, the robot's file with any overrides
(``WalkOptions.params``; ``biped walk --params FILE``), read once here and passed down.
Nothing here names a robot; each experiment's module says what it walks (e.g.
:mod:`biped.robots.spatial10.experiments`).

How fast each walk runs against real time is measured by ``benchmarks/bench_mujoco_walk.py``
(``make bench``), not stated here.

A fall, or a walk the joints cannot follow, is written to the report and then raised as a
:class:`WalkFailedError` whose message says when, why and which joint saturated most.

The report folder is finished here, the same way for every robot: the experiment writes its
log, plots and video and says what its page holds (:class:`~biped.report.walk_page.ReportPage`);
:func:`run_walk` adds where the report comes from (the command, the versions, the parameters
changed from the robot's defaults) and writes ``summary.md``, ``index.html``,
``summary.json`` and ``parameters.json``. ``summary.json`` is :attr:`WalkOutcome.summary`,
byte for byte what ``biped walk --json`` prints (:func:`summary_text`); docs/walk-report.md
lists its keys.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import IO, Any

from biped.errors import ValidationError
from biped.jobs.budget import check_preview, walk_estimate, walk_video_estimate
from biped.params import ParameterSet
from biped.report.files import atomic_write, write_json
from biped.report.provenance import Provenance
from biped.report.video import frame_count, video_format
from biped.resources import Estimate, check_size
from biped.robots import registry
from biped.robots.experiment import (
    OPTION_NAMES,
    WalkExperiment,
    WalkFailedError,
    WalkOutcome,
    WalkVerdictError,
)
from biped.sim.walk_verdict import VerdictLimits

__all__ = [
    "MODEL_FILE",
    "PARAMETERS_FILE",
    "SUMMARY_FILE",
    "WalkFailedError",
    "WalkOptions",
    "WalkOutcome",
    "WalkVerdictError",
    "check_walk_resources",
    "json_ready",
    "run_walk",
    "summary_text",
    "verdict_limits",
]


PARAMETERS_FILE = "parameters.json"
"""The file of a walk's report that records its parameters (:meth:`ParameterSet.as_dict`)."""

SUMMARY_FILE = "summary.json"
"""The file of a walk's report that holds its summary (:attr:`WalkOutcome.summary`)."""

MODEL_FILE = "model.xml"
"""The file of a walk's report that holds the MJCF the walk ran on, to open again
(``python -m mujoco.viewer --mjcf model.xml``)."""


@dataclass(frozen=True)
class WalkOptions:
    """What to walk: the robot, its model, and the options a user gave.

    The robot and its experiment come from the registry; the experiment builds its own
    options record from the options given here (``experiment_options``), so an option the
    chosen robot and experiment do not take is refused, never ignored, and each is checked
    against the experiment's own range.

    Attributes:
        robot: A registered robot's name (``biped robots``).
        controller: Controller name; the experiment's default when None.
        hung: Walk the robot's hung model (planar6: seed 000's experiment); free without it.
        steps: Number of steps; the experiment's default when None.
        gait: spatial10's gait (``"table_4_1"``, ``"brisk"``).
        step_period_s: Override of the step period in [s].
        step_length_m: Override of the step length in [m].
        double_support_s: Override of the double-support time in [s].
        n_preview: Override of the preview length N (0: no preview).
        hip: Free planar6's x_sd, x_ed (``"zmp"``, ``"thesis"``).
        drive: Free planar6's drive (``"geared"``, ``"thesis"``).
        zmp_passes: Second-stage preview passes that correct the COM pattern for the model's
            leg masses (0: the thesis' plan, legs massless).
        force: Simulate a plan whose own ZMP leaves its support, or a robot file's plan whose
            feed-forward torque exceeds a joint's limit (refused without it).
        params: Every number of the robot (its file with overrides:
            :meth:`biped.robots.robot.Robot.parameters`, or
            :meth:`~biped.params.ParameterSet.with_overrides`); its shipped file when None.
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
    params: ParameterSet | None = None

    def __post_init__(self) -> None:
        experiment = self.experiment()
        experiment.check_taken(self.given(), _takers)
        object.__setattr__(self, "_options", experiment.options(self.given()))
        robot = registry.get(self.robot)
        if self.params is not None:
            robot.check_parameters(self.params)
        object.__setattr__(self, "_params", self.params or robot.parameters())

    def given(self) -> dict[str, object]:
        """The options given (not None, and ``force`` only when set), by field name."""
        given = {f.name: getattr(self, f.name) for f in fields(self) if f.name in OPTION_NAMES}
        return {k: v for k, v in given.items() if v is not None and not (k == "force" and not v)}

    def experiment(self) -> WalkExperiment:
        """The robot's walk experiment these options pick.

        Raises:
            ValidationError: No such robot, or it has no such model.
        """
        robot = registry.get(self.robot) if self.robot in registry.names() else None
        if robot is None:
            raise ValidationError("--robot", self.robot, f"one of {list(_walkers())}")
        variant = "hung" if self.hung else "free"
        experiments = robot.walk_experiments()
        if variant not in experiments:
            hung = [n for n in _walkers() if "hung" in registry.get(n).walk_experiments()]
            raise ValidationError("--hung", True, f"used with --robot {' or '.join(hung)} only")
        return experiments[variant]

    @property
    def experiment_options(self) -> Any:
        """The experiment's own options record."""
        return self.__dict__["_options"]

    @property
    def parameters(self) -> ParameterSet:
        """The parameter set the walk uses: :attr:`params`, or the robot's shipped one."""
        params: ParameterSet = self.__dict__["_params"]
        return params


def _walkers() -> tuple[str, ...]:
    return tuple(n for n in registry.names() if registry.get(n).walk_experiments())


def _takers(option: str) -> list[str]:
    """The labels of every registered experiment that takes ``option``."""
    return [
        e.label
        for name in _walkers()
        for e in registry.get(name).walk_experiments().values()
        if option in e.accepted
    ]


def check_walk_resources(options: WalkOptions, video: str | bool = "none") -> Estimate:
    """Refuse, before any work, a walk whose plan and simulation would not fit in memory.

    Args:
        options: What to walk.
        video: The report's video (``mp4``, ``gif``, ``none``): its renderer's memory and
            time per frame are added (``walk_video`` in ``budget.toml``).

    Returns:
        The walk's estimate (peak memory, time on the machine the costs were measured on).

    Raises:
        ResourceError: It would need more memory than this machine can give one run; the
            message says how many steps fit.
    """
    size = options.experiment().size(options.experiment_options, options.parameters)

    def estimate_of(plan: Any) -> Estimate:
        one = walk_estimate(plan, size.zmp_passes, size.physics_steps(plan))
        span_s = size.physics_steps(plan) * options.parameters.timestep_s
        shown = walk_video_estimate(frame_count(video, span_s))
        return Estimate(
            one.memory_bytes * size.runs + shown.memory_bytes,
            one.time_s * size.runs + shown.time_s,
        )

    def estimate(steps: int) -> Estimate:
        return estimate_of(size.plan(steps))

    # A preview horizon too long on its own first: fewer steps would not make it fit.
    check_preview(
        size.plan(size.steps), estimate_of, "--preview" if options.n_preview is not None else ""
    )
    hint = "shorten the step"
    if options.params is not None and options.params.overridden:
        # The walk's length and rate may come from the file: name what it changed.
        hint += f" (--params overrides {', '.join(options.params.overridden)})"
    return check_size("--steps", size.steps, estimate, size.min_steps, "steps", hint)


def verdict_limits(options: WalkOptions) -> VerdictLimits:
    """The verdict's thresholds of a walk: the ``[verdict]`` of its parameters.

    Args:
        options: What to walk.
    """
    return VerdictLimits.from_section(options.parameters.section("verdict"))


def json_ready(value: object) -> object:
    """``value`` as strict JSON holds it: NaN and infinities become None, tuples lists.

    Args:
        value: A summary, or any part of one.
    """
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v) for v in value]
    return value


def summary_text(summary: dict[str, object]) -> str:
    """A walk's summary as the text of ``summary.json`` and of ``biped walk --json``.

    Args:
        summary: :attr:`WalkOutcome.summary`.
    """
    return json.dumps(json_ready(summary), indent=2) + "\n"


def _python_call(options: WalkOptions) -> str:
    """A library call's Python equivalent, for a report made from Python."""
    given = {"robot": options.robot, **({"hung": True} if options.hung else {}), **options.given()}
    args = ", ".join(f"{k}={v!r}" for k, v in given.items())
    if options.params is not None:
        changed = len(options.params.overridden)
        entries = "entry" if changed == 1 else "entries"
        args += f", params=<{options.params.file} with {changed} {entries} overridden>"
    return f"called from Python: run_walk(WalkOptions({args}))"


def run_walk(
    options: WalkOptions,
    out: Path | None = None,
    video: str | bool = "mp4",
    progress: Callable[[float], None] | None = None,
    command: str | None = None,
    folder: Path | None = None,
) -> WalkOutcome:
    """Plan, simulate, summarise and (with ``out``) write the report of one walk.

    Args:
        options: What to walk.
        out: Report folder; nothing is written when None.
        video: The report's video: ``mp4`` (H.264), ``gif`` or ``none``; True is mp4, False
            none (:mod:`biped.report.video`).
        progress: Called now and then with the fraction simulated, in [0, 1].
        command: The command line that asked for the walk, recorded in the report; its
            Python equivalent when None.
        folder: Where the report folder will be once finished (the CLI writes into a
            temporary folder and renames it), for the summary's ``report``; ``out`` when None.

    Returns:
        The outcome, with its verdict (fell, stable, tracked) and its summary as written to
        ``summary.json``. A walk that did not fall but was unstable or left its plan is
        returned; :meth:`WalkOutcome.raise_unless_ok` turns that into an error.

    Raises:
        ValidationError: Bad options, or a ``video`` not among ``mp4``, ``gif``, ``none``.
        InfeasiblePlanError: The plan's own ZMP leaves its support (unless ``force``),
            before anything is simulated.
        TorqueLimitError: A robot file's plan needs more torque of a joint than its limit
            (unless ``force``), before anything is simulated.
        WalkFailedError: The robot fell or lost its gait (after the report is written; its
            ``outcome`` holds the summary written).

    The report folder also holds :data:`PARAMETERS_FILE`: every parameter of the walk, as
    written, with its unit and source, the overridden ones listed.
    """
    started = time.perf_counter()
    video = video_format(video)  # refused before any work
    check_walk_resources(options, video if out is not None else "none")
    experiment = options.experiment()
    about = Provenance.of_run(
        command or _python_call(options),
        registry.get(options.robot).parameters(),
        options.parameters,
    )
    place = folder if folder is not None else out
    try:
        outcome = experiment.run(
            options.experiment_options, options.parameters, out, video, progress
        )
    except WalkFailedError as failure:
        # A fall's report is complete too.
        if failure.outcome is not None:
            failure.outcome = _finish(
                failure.outcome, options, out, place, about, started, str(failure)
            )
        else:
            _record_parameters(options, out)
        raise
    return _finish(outcome, options, out, place, about, started)


def _finish(
    outcome: WalkOutcome,
    options: WalkOptions,
    out: Path | None,
    place: Path | None,
    about: Provenance,
    started: float,
    error: str | None = None,
) -> WalkOutcome:
    """The outcome with its whole summary; with ``out``, the page and summaries written."""
    from biped.report.walk_page import write_walk_page

    page = outcome.page
    summary: dict[str, object] = {**outcome.summary, **(page.summary_entries if page else {})}
    if error is not None:
        summary["error"] = error
    summary["report"] = str(place) if place is not None else None
    summary["command"] = about.command
    summary["versions"] = dict(about.versions)
    summary["created"] = about.created
    files = list(outcome.report)
    if out is not None:
        _record_parameters(options, out)
        files.append(out / PARAMETERS_FILE)
        # One run's result, or a comparison's runs (hung planar6), which share one model.
        ran = outcome.result[0] if isinstance(outcome.result, tuple) else outcome.result
        mjcf = str(getattr(ran, "mjcf", "") or "")
        if mjcf:
            files.append(_write_model(out, mjcf))
            if page is not None:
                opened = f"python -m mujoco.viewer --mjcf {MODEL_FILE}"
                about_model = f"the MuJoCo model the walk ran on (open it with {opened})"
                page = replace(page, data=(*page.data, (MODEL_FILE, about_model)))
        if page is not None:
            files += write_walk_page(out, page, about)
    summary["wall_total_s"] = time.perf_counter() - started
    text = summary_text(summary).encode("ascii")
    if out is not None:

        def write(stream: IO[bytes]) -> None:
            stream.write(text)

        files.append(atomic_write(out / SUMMARY_FILE, write))
    final: dict[str, object] = json.loads(text)
    return replace(outcome, summary=final, report=files)


def _write_model(out: Path, mjcf: str) -> Path:
    """Write the walk's MJCF as :data:`MODEL_FILE` in ``out``, atomically."""
    data = mjcf.encode("utf-8")

    def write(stream: IO[bytes]) -> None:
        stream.write(data)

    return atomic_write(out / MODEL_FILE, write)


def _record_parameters(options: WalkOptions, out: Path | None) -> None:
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / PARAMETERS_FILE, options.parameters.as_dict())
