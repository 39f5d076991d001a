"""``biped robot init MODEL`` writes a robot file from a URDF or MJCF alone; ``biped robot
check FILE`` prints what its walk would need of each joint and where the robot is short."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import IO

import typer

from biped.cli.options import GROUP_SETTINGS
from biped.errors import BipedError, ValidationError

__all__ = ["check_command", "init_command", "robot_app"]

robot_app = typer.Typer(
    rich_markup_mode=None,
    help="Write a robot file from a model file, and check one.",
    context_settings=GROUP_SETTINGS,
    no_args_is_help=True,
)


@robot_app.command("init")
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

    if name is not None:
        import re

        if not re.fullmatch(r"[a-z][a-z0-9_]{0,39}", name):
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


@robot_app.command("check")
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
