"""``biped walk``: the main job — plan, simulate in MuJoCo, report, give a verdict.

The default: spatial10, Table 4.1's walk of 10 steps, computed torque, report in a fresh
folder under ``out/walk``. Exit status 0 only for a walk that did not fall, was stable and
tracked its plan; 4 for a fall, 5 for a walk that was not stable, 6 for one that left its
plan, 2 for bad input (an infeasible plan included, unless ``--force``).
"""

from __future__ import annotations

import contextlib
import json
import os
import shlex
import sys
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

# Headless rendering by default (EGL); set before MuJoCo is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

import typer

from biped.cli.budget import note_kept, note_long
from biped.cli.options import choices
from biped.errors import ValidationError
from biped.robots import registry

if TYPE_CHECKING:
    from biped.jobs.walk import WalkOutcome
    from biped.sim.live_view import LiveViewer

__all__ = ["walk_command"]

# The robots that walk, as the registry lists them.
_WALKERS = [name for name in registry.names() if "walk" in registry.get(name).experiments]


def command_line(context: typer.Context) -> str:
    """The command as given: ``biped walk`` and each option the user set, in their order.

    Rebuilt from what the parser read (an option left at its default is left out), so it is
    the same in a shell and in a call of :func:`biped.cli.app.main`.

    Args:
        context: The command's context.
    """
    words = context.command_path.split()
    for parameter in context.command.params:
        name = parameter.name or ""
        source = context.get_parameter_source(name)
        if source is None or source.name != "COMMANDLINE" or not parameter.opts:
            continue
        value = context.params.get(name)
        secondary = getattr(parameter, "secondary_opts", [])
        if isinstance(value, bool):
            if value:
                words.append(parameter.opts[0])
            elif secondary:
                words.append(secondary[0])
        elif value is not None:
            words += [parameter.opts[0], str(value)]
    return shlex.join(words)


def walk_command(
    context: typer.Context,
    robot: str = typer.Option(
        "spatial10",
        "--robot",
        metavar=choices(_WALKERS),
        help="The robot (biped robots describes them), or the one of --robot-file.",
    ),
    controller: str | None = typer.Option(
        None,
        "--controller",
        help="spatial10: computed_torque (default), pd_ff, pd. planar6 --hung: pd_I, pd_II, "
        "pid_I, pid_II, pid_ff, computed_torque (default), or all. planar6 free: "
        "computed_torque.",
    ),
    hung: bool = typer.Option(
        False, "--hung", help="Hang planar6 from its track (Fig. 6.1); free without it."
    ),
    hip: str | None = typer.Option(
        None,
        "--hip",
        help="Free planar6 and planar robot files: x_sd, x_ed for ZMP margin (zmp, default) or "
        "0.45/0.45 (thesis).",
    ),
    drive: str | None = typer.Option(
        None,
        "--drive",
        help="Free planar6: geared (default; 100:1, 24 V / 5 A, assumed) or thesis (the drive of "
        "planar6's thesis).",
    ),
    steps: int | None = typer.Option(
        None, "--steps", help="Number of steps (10; 20 for --gait brisk)."
    ),
    gait: str | None = typer.Option(
        None,
        "--gait",
        help="spatial10: table_4_1 (default, 10 s steps) or brisk (1 s steps).",
    ),
    step_period: float | None = typer.Option(
        None, "--step-period", help="Step period [s] (spatial10, free planar6)."
    ),
    step_length: float | None = typer.Option(
        None, "--step-length", help="Step length [m] (spatial10, free planar6)."
    ),
    double_support: float | None = typer.Option(
        None, "--double-support", help="Double-support time [s] (spatial10, free planar6)."
    ),
    preview: int | None = typer.Option(
        None, "--preview", help="spatial10: preview samples N of the COM pattern (0 = none)."
    ),
    zmp_passes: int | None = typer.Option(
        None,
        "--zmp-passes",
        help="spatial10: second-stage preview passes correcting the COM for the legs' masses "
        "(default 1; 0 = the thesis' plan, massless legs).",
    ),
    force: bool = typer.Option(
        False,
        "--force",
        help="Simulate a plan whose own ZMP leaves its support polygon, or (robot files) "
        "whose feed-forward torque exceeds a joint's limit.",
    ),
    out: Path | None = typer.Option(
        None,
        "--out",
        help="Report folder, new or empty (default: a fresh folder under out/walk).",
    ),
    overwrite: bool = typer.Option(
        False, "--overwrite", help="Replace a non-empty --out folder whole."
    ),
    video: str = typer.Option(
        "mp4",
        "--video",
        metavar=choices(("mp4", "gif", "none")),
        help="The report's video: mp4 (H.264, MuJoCo-rendered), gif (smaller, slower), or none.",
    ),
    no_video: bool = typer.Option(False, "--no-video", help="No video (as --video none)."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    robot_file: Path | None = typer.Option(
        None,
        "--robot-file",
        help="A robot file (TOML naming a URDF/MJCF) to load; --robot names it.",
    ),
    params: Path | None = typer.Option(
        None,
        "--params",
        help="TOML file overriding entries of the robot's parameter file (any section: "
        "geometry, motors, gains, contact, ...); each value in the unit of its entry's kind.",
    ),
    view: bool = typer.Option(
        False,
        "--view",
        help="Watch the walk in MuJoCo's viewer as it is simulated, in real time (needs a "
        "display; closing the window stops the walk as Ctrl-C does).",
    ),
    speed: float | None = typer.Option(
        None, "--speed", help="With --view: simulated seconds per second shown (default 1)."
    ),
) -> None:
    """Walk a robot in MuJoCo with motor-driven joints, write a report folder, give a verdict.

    Exit status: 0 walked (did not fall, stable, tracked its plan), 4 fell, 5 walked but
    not stable, 6 walked but left its plan, 2 bad input or a plan refused before simulating.
    """
    # Imported here, not above, so that ``biped --help`` does not load MuJoCo and the planners.
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from biped.jobs.walk import (
        WalkFailedError,
        WalkOptions,
        check_walk_resources,
        run_walk,
        summary_text,
    )
    from biped.report.files import RunFolder, fresh_run_folder
    from biped.report.video import video_format
    from biped.robots.steps import check_steps

    video = "none" if no_video else video_format(video)  # refused before any work
    if steps is not None:
        check_steps(steps)  # every walk's minimum, with its reason (hung planar6 asks for 3)
    viewing = _viewing(view, speed)  # before anything is planned: a refusal costs nothing
    if robot_file is not None:
        registry.load_file(robot_file)
    options = WalkOptions(
        robot=robot,
        controller=controller,
        hung=hung,
        steps=steps,
        gait=gait,
        step_period_s=step_period,
        step_length_m=step_length,
        double_support_s=double_support,
        n_preview=preview,
        hip=hip,
        drive=drive,
        zmp_passes=zmp_passes,
        force=force,
    )
    if params is not None:
        overridden = registry.get(options.robot).parameters(params)
        options = replace(options, params=overridden)
        if not as_json:
            changed = ", ".join(overridden.overridden) or "nothing"
            print(f"biped: {params} overrides {changed}", file=sys.stderr, flush=True)
    note_long(check_walk_resources(options, video))  # before anything is made or planned
    target = out if out is not None else fresh_run_folder(Path("out/walk"), robot)
    run = RunFolder(target, overwrite)
    folder = run.target
    console = Console(stderr=True)
    started = time.perf_counter()
    failure: WalkFailedError | None = None
    outcome: WalkOutcome | None = None
    with Progress(
        TextColumn("[bold]walk[/bold] {task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>3.0f} %"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
        disable=as_json,
    ) as bar:
        task = bar.add_task(robot, total=1.0)
        try:
            with viewing:
                outcome = run_walk(
                    options,
                    run.path,
                    video,
                    lambda f: bar.update(task, completed=min(f, 1.0)),
                    command=command_line(context),
                    folder=folder,
                )
        except WalkFailedError as error:
            failure = error  # a result: its report is complete
        except BaseException:
            kept = run.abandon()
            if kept is not None:
                note_kept(kept)
            raise
    run.commit()
    elapsed = time.perf_counter() - started
    if failure is not None:
        if as_json:
            if failure.outcome is not None:
                sys.stdout.write(summary_text(failure.outcome.summary))
            else:  # an experiment that gave no outcome with its fall
                report = {
                    "fell": True,
                    "error": str(failure),
                    "fall_time_s": failure.time_s,
                    "steps_completed": failure.steps_completed,
                    "report": str(folder),
                }
                print(json.dumps(report))
        raise failure
    if outcome is None:  # pragma: no cover - run_walk returns or raises
        return
    if as_json:
        # The same text as summary.json (docs/walk-report.md lists its keys).
        sys.stdout.write(summary_text(outcome.summary))
    else:
        _print_summary(folder, outcome, elapsed)
    outcome.raise_unless_ok()


def _viewing(view: bool, speed: float | None) -> contextlib.AbstractContextManager[None]:
    """What ``--view`` and ``--speed`` ask for: every episode of the walk watched live.

    Args:
        view: ``--view``.
        speed: ``--speed``; real time when None.

    Raises:
        ValidationError: ``--speed`` without ``--view``, or not > 0.
        NoDisplayError: ``--view`` where there is no display.
    """
    if not view:
        if speed is not None:
            raise ValidationError("--speed", speed, "used with --view only")
        return contextlib.nullcontext()
    from biped.sim.live_view import LiveViewer, Pacer, check_display

    pacer = Pacer(1.0 if speed is None else speed)  # checks --speed
    check_display("--view")
    return _watched(LiveViewer(pacer, "--view"))


@contextlib.contextmanager
def _watched(viewer: LiveViewer) -> Iterator[None]:
    from biped.sim.episode import observing

    with viewer, observing(viewer.observer()):
        yield


def _print_summary(folder: Path, outcome: WalkOutcome, elapsed: float) -> None:
    from rich.console import Console

    from biped.cli.tables import print_line

    console = Console()
    print_line(console, outcome.headline)
    print_line(console, f"report in {folder} ({len(outcome.report)} files, {elapsed:.1f} s)")
    if outcome.verdict is not None:
        v = outcome.verdict
        stable = "n/a (hung)" if v.stable is None else ("yes" if v.stable else "NO")
        print_line(
            console,
            f"verdict: {v.status} (fell: {'yes' if v.fell else 'no'}, stable: {stable}, "
            f"tracked the plan: {'yes' if v.tracked else 'NO'})",
        )
    print_line(console, f"open {folder / 'index.html'} in a browser to see the plots")
