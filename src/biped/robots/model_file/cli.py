"""The commands of robots from model files (their cli module): ``biped gait file`` plans the
walk of a robot file, as ``biped walk --robot-file`` would plan it, without simulating it;
``biped robot init MODEL`` writes a robot file from a URDF or MJCF alone
(:mod:`biped.robots.model_file.init`); ``biped robot check FILE`` prints what its walk would
need of each joint and where the robot is short (:mod:`biped.robots.model_file.check`).

A robot file is loaded when the command runs, so its robot cannot have a ``biped gait
<name>`` of its own: the file is the command's argument.
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path
from typing import IO, TYPE_CHECKING

import typer

from biped.cli.budget import note_kept
from biped.cli.gait_common import check_plan_size, given_options, show_summary, write_plan_data
from biped.cli.tables import TextTable
from biped.errors import BipedError, ValidationError

if TYPE_CHECKING:
    from biped.robots.model_file.gait_plan import FileGaitPlan

__all__ = ["COMMANDS", "check_command", "gait_file_command", "init_command", "write_gait"]


def gait_file_command(
    robot_file: Path = typer.Argument(
        ..., help="A robot file (TOML naming a URDF/MJCF), as biped walk --robot-file takes."
    ),
    robot: str | None = typer.Option(
        None, "--robot", help="The robot's name, checked against the file's ([robot] name)."
    ),
    steps: int | None = typer.Option(None, "--steps", help="Number of steps, >= 2 (10)."),
    step_length: float | None = typer.Option(
        None, "--step-length", help="Step length [m] (the file's [walk])."
    ),
    step_period: float | None = typer.Option(
        None, "--step-period", help="Step period [s] (the file's [walk])."
    ),
    double_support: float | None = typer.Option(
        None, "--double-support", help="Double-support time [s] (the file's [walk])."
    ),
    params: Path | None = typer.Option(
        None,
        "--params",
        help="TOML file overriding entries of the robot's parameter file ([walk], "
        "[simulation], ...).",
    ),
    out: Path | None = typer.Option(
        None, "--out", help="Folder for the CSV files, summary and plots (new or empty)."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty --out whole."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    force: bool = typer.Option(
        False,
        "--force",
        help="Keep a plan whose feed-forward torque exceeds a joint's limit (refused without "
        "it, as biped walk refuses it).",
    ),
) -> None:
    """Plan the walk of a robot file (biped walk's plan, not simulated) and summarise it.

    3D robots by seed 001's method (ZMP preview COM, whole-body IK), planar ones by seed 000's
    (splines for feet and hip, hip chosen for ZMP margin). Each leg joint's peak feed-forward
    torque is set against its limit; a plan over a limit is refused (exit status 2) unless
    --force.
    """
    # Imported here, not above, so that ``biped --help`` does not load MuJoCo and the planners.
    from biped.report.files import run_folder
    from biped.robots import registry
    from biped.robots.model_file.file_robot import FileRobot
    from biped.robots.model_file.gait_plan import plan_file_gait
    from biped.robots.model_file.torque_budget import refuse_over_limit
    from biped.robots.steps import check_steps

    if steps is not None:
        check_steps(steps)
    loaded = registry.load_file(robot_file)
    if robot is not None and robot != loaded.name:
        raise ValidationError("--robot", robot, f"the robot of {robot_file.name}, {loaded.name}")
    if not isinstance(loaded, FileRobot):  # pragma: no cover - load_file makes one
        raise TypeError(type(loaded).__name__)
    parameters = loaded.parameters(params)
    if params is not None and not as_json:
        changed = ", ".join(parameters.overridden) or "nothing"
        print(f"biped: {params} overrides {changed}", file=sys.stderr, flush=True)
    given = given_options(
        steps=steps,
        step_length_m=step_length,
        step_period_s=step_period,
        double_support_s=double_support,
    )
    experiment = loaded.walk_experiments()["free"]
    size = experiment.size(experiment.options(given), parameters)  # checks the options
    check_plan_size(size.plan(size.steps), out is not None, True, False, 1, "fewer --steps")
    with run_folder(out, overwrite, note_kept) as run:
        planned = plan_file_gait(loaded, parameters, given)
        if not force:  # before anything is written: the refused plan leaves no folder
            refuse_over_limit(loaded.name, planned.torques, loaded.planar)
        written = run.final(write_gait(planned, run.path)) if run else []
    show_summary(planned.summary(), written, as_json, lambda: _describe(planned))


def write_gait(gait: FileGaitPlan, folder: Path) -> list[Path]:
    """Write joints.csv, com_zmp.csv, summary.json and the plots of a planned walk.

    ``com_zmp.csv``: ``t`` [s]; ``com_x``, ``com_y``, ``com_z``, the whole-body COM from the
    model's kinematics [m]; ``zmp_x``, ``zmp_y``, the plan's ZMP [m]; ``stability_margin``
    [m]; then, for a 3D robot, the ZMP reference, the COM pattern and the model's own ZMP
    (``zmp_ref_*``, ``com_pattern_*``, ``model_zmp_*`` [m]), for a planar one the hip and
    the support interval (``hip_x``, ``hip_z``, ``support_rear``, ``support_front`` [m]).

    Args:
        gait: The planned walk.
        folder: Destination folder.

    Returns:
        The paths written.
    """
    from biped.robots.model_file.gait_report import save_gait_plots
    from biped.robots.model_file.walk3d_plan import Walk3dPlan

    header = ["t", "com_x", "com_y", "com_z", "zmp_x", "zmp_y", "stability_margin"]
    columns = [gait.t, gait.com_m, gait.zmp_m, gait.margin_m]
    plan = gait.plan
    if isinstance(plan, Walk3dPlan):
        header += ["zmp_ref_x", "zmp_ref_y", "com_pattern_x", "com_pattern_y"]
        header += ["model_zmp_x", "model_zmp_y"]
        columns += [plan.com.zmp_reference, plan.com.com, plan.model_zmp_m]
    else:
        header += ["hip_x", "hip_z", "support_rear", "support_front"]
        columns += [plan.pattern.pose.hip_xz, plan.zmp.support_m]
    tables = [("com_zmp.csv", header, columns)]
    written = write_plan_data(folder, gait.joints, tables, gait.summary())
    written += save_gait_plots(gait, folder / "plots")
    return written


def _describe(gait: FileGaitPlan) -> tuple[TextTable, str]:
    summary = gait.summary()
    joints: dict[str, dict[str, float]] = summary["joints"]
    rows = tuple(
        (
            name,
            row["min_deg"],
            row["max_deg"],
            row["max_speed_deg_s"],
            row["peak_torque_nm"],
            row["torque_limit_nm"],
            100 * row["torque_ratio"],
        )
        for name, row in joints.items()
    )
    table = TextTable(
        f"{gait.robot} walk plan: {summary['samples']} samples, {summary['duration_s']:.2f} s",
        (
            "joint",
            "min [deg]",
            "max [deg]",
            "max speed [deg/s]",
            "peak torque [N*m]",
            "limit [N*m]",
            "peak/limit [%]",
        ),
        rows,
        ("", ".2f", ".2f", ".1f", ".1f", ".1f", ".0f"),
    )
    ik = (
        f", IK {summary['ik_ms_per_sample']:.2f} ms per sample"
        if "ik_ms_per_sample" in summary
        else ""
    )
    reach = max(summary["reach_ratio"])
    totals = (
        f"{summary['steps']} steps of {summary['step_length_m']:g} m planned in "
        f"{summary['plan_wall_s']:.1f} s{ik}; min ZMP margin "
        f"{1e3 * summary['min_planned_margin_m']:.1f} mm, reach {100 * reach:.1f} % of the "
        f"reference leg"
    )
    return table, totals


def init_command(
    model: Path = typer.Argument(..., help="The URDF (.urdf) or MJCF (.xml) of a biped."),
    out: Path | None = typer.Option(
        None, "--out", help="The robot file to write (default: NAME.toml here)."
    ),
    name: str | None = typer.Option(
        None, "--name", help="The robot's name (default: from the model file's name)."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing --out."),
) -> None:
    """Write a robot file for MODEL: trunk, legs and roles, soles, drives, gains and a walk,
    every value with its reason; biped walk --robot-file walks it."""
    from biped.report.files import atomic_write
    from biped.robots.model_file.init import draft_robot_file

    if name is not None and not re.fullmatch(r"[a-z][a-z0-9_]{0,39}", name):
        raise ValidationError("--name", name, "lower case letters, digits and _, up to 40")
    target = out
    if target is None:
        from biped.robots.model_file.init import robot_name

        target = Path(f"{name or robot_name(model)}.toml")
    if target.exists() and not overwrite:
        raise ValidationError(
            "--out", str(target), "a file that does not exist yet, or --overwrite"
        )
    if target.suffix.lower() != ".toml":
        raise ValidationError("--out", str(target), "a .toml file")
    draft = draft_robot_file(
        model, target, name, progress=lambda line: print(f"biped: tried {line}", file=sys.stderr)
    )

    def write(stream: IO[bytes]) -> None:
        stream.write(draft.text.encode())

    atomic_write(target, write)
    worst = draft.check.worst
    chosen = draft.check
    print(
        f"wrote {target}: {draft.name}, {len(draft.tried)} "
        f"walk{'s' if len(draft.tried) != 1 else ''} planned, the chosen one "
        f"{1e3 * chosen.min_margin_m:.1f} mm of ZMP margin"
        + (
            f", {worst.joint} at {100 * worst.torque_ratio:.0f} % of its torque limit"
            if worst
            else ""
        )
    )
    print(f"walk it: biped walk --robot-file {target} --robot {draft.name}")


def check_command(
    robot_file: Path = typer.Argument(..., help="A robot file (TOML naming a URDF/MJCF)."),
    steps: int | None = typer.Option(None, "--steps", help="Number of steps, >= 2 (10)."),
    as_json: bool = typer.Option(False, "--json", help="Print the check as JSON."),
) -> None:
    """Plan the robot file's walk (not simulated) and print what each joint needs against its
    torque limit and range; exit status 2 where the robot is short."""
    from biped.robots.model_file.check import TORQUE_SHARE, check_robot_file
    from biped.robots.steps import check_steps

    if steps is not None:
        check_steps(steps)
    result = check_robot_file(robot_file, {"steps": steps} if steps is not None else None)
    if as_json:
        print(json.dumps(result.summary(), indent=2))
    else:
        print(f"{result.robot}: {'planar' if result.planar else '3D'}, {result.mass_kg:.1f} kg")
        for note in result.notes:
            print(f"  {note}")
        if result.joints:
            print(
                f"  {'joint':28s} {'peak [N*m]':>10s} {'limit':>8s} {'share':>6s} "
                f"{'planned [deg]':>16s} {'range [deg]':>16s}"
            )
        for need in result.joints:
            planned = f"{math.degrees(need.q_min_rad):.1f}..{math.degrees(need.q_max_rad):.1f}"
            limits = f"{math.degrees(need.range_rad[0]):.1f}..{math.degrees(need.range_rad[1]):.1f}"
            print(
                f"  {need.joint:28s} {need.peak_torque_nm:10.1f} {need.limit_nm:8.1f} "
                f"{100 * need.torque_ratio:5.0f}% {planned:>16s} {limits:>16s}"
            )
        if not result.error:
            print(
                f"  plan: smallest ZMP margin {1e3 * result.min_margin_m:.1f} mm, reach "
                f"{100 * max(result.reach_ratio):.1f} % of the reference leg; a joint may take "
                f"{100 * TORQUE_SHARE:.0f} % of its limit"
            )
    short = result.shortfalls
    if short:
        for line in short:
            print(f"biped: short: {line}", file=sys.stderr)
        raise BipedError(f"{result.robot} is short of {len(short)} thing(s) its walk needs")
    if not as_json:
        print("nothing short: biped walk --robot-file", robot_file, "--robot", result.robot)


COMMANDS = {
    ("gait", "file"): gait_file_command,
    ("robot", "init"): init_command,
    ("robot", "check"): check_command,
}
"""The commands of robots from model files by their path under ``biped``: ``biped gait
file``, ``biped robot init`` and ``biped robot check``."""
