"""``biped robots`` lists the robots the registry knows; ``biped model`` writes one's MJCF."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import IO, TYPE_CHECKING

import typer

from biped.cli.tables import fill_line
from biped.errors import BipedError, ValidationError
from biped.robots import registry

if TYPE_CHECKING:
    from biped.cli.tables import TextTable

__all__ = ["model_command", "robots_command", "robots_table"]


_ROBOT_FILE_HELP = (
    "A robot file (TOML naming a URDF or MJCF and its parts; README, 'Walk your own biped'): "
    "its robot joins the others for this command."
)


def robots_command(
    as_json: bool = typer.Option(False, "--json", help="Print the list as JSON."),
    robot_file: list[Path] | None = typer.Option(None, "--robot-file", help=_ROBOT_FILE_HELP),
    csv: Path | None = typer.Option(
        None, "--csv", help="Also write the list to this CSV file, one row a robot."
    ),
) -> None:
    """List every robot: joints, degrees of freedom, where it comes from, what it can do.

    Robots are built in (packages under biped.robots), registered by other installed
    packages through the entry-point group "biped.robots", or read from robot files.
    """
    from biped.cli.tables import check_csv_path

    check_csv_path(csv)
    for path in robot_file or ():
        registry.load_file(path)
    found = registry.registered()
    for failure in registry.failures():
        print(f"biped: warning: {failure}", file=sys.stderr)
    table = robots_table(found)
    if csv is not None:
        from biped.cli.tables import write_table_csv

        write_table_csv(table, csv)
    if as_json:
        rows = [entry.robot.describe() | {"origin": entry.origin} for entry in found.values()]
        print(json.dumps(rows, indent=2))
        return
    # One record a robot, each line wrapped to the terminal (a table of such long texts
    # would be a column of fragments).
    # (Piped, each line is printed whole.)
    label_width = max(len(label) for _, label in _FIELDS) + 1
    indent = " " * (4 + label_width)
    for row in table.rows:
        name, dof, kind, title = (str(v) for v in row[:4])
        head = f"{name}  ({dof} joints, {kind})  {title}"
        print(fill_line(head, subsequent_indent="    "))
        for (_, label), value in zip(_FIELDS, row[4:], strict=True):
            first = f"    {label:{label_width}s}"
            print(fill_line(str(value), first, indent))
    if csv is not None:
        print(f"wrote {csv}")


_FIELDS = (
    ("joint names", "joints:"),
    ("source", "source:"),
    ("parameters", "parameters:"),
    ("experiments", "experiments:"),
    ("models", "models:"),
    ("found", "found:"),
)
"""The fields of a robot's record after its first line: (CSV header, printed label)."""


def robots_table(found: dict[str, registry.Registered]) -> TextTable:
    """Every robot as one row: name, joints, kind, title, then :data:`_FIELDS`.

    Args:
        found: The registered robots (:func:`biped.robots.registry.registered`).
    """
    from biped.cli.tables import TextTable

    rows = []
    for entry in found.values():
        robot = entry.robot
        rows.append(
            (
                robot.name,
                robot.dof,
                "planar" if robot.planar else "3D",
                robot.title,
                " ".join(robot.joints),
                robot.source,
                robot.parameter_file,
                ", ".join(robot.experiments),
                f"{', '.join(robot.model_variants)} (biped model {robot.name})",
                entry.origin,
            )
        )
    headers = ("robot", "dof [joints]", "kind", "title", *(f for f, _ in _FIELDS))
    formats = ("", "d", *("",) * (len(headers) - 2))
    return TextTable("robots", headers, tuple(rows), formats)


def model_command(
    robot: str = typer.Argument(
        ...,
        help=f"The robot: {' or '.join(registry.names())} (biped robots describes them), or "
        "the one of --robot-file.",
    ),
    hung: bool = typer.Option(False, "--hung", help="The model hung from its track."),
    stand: bool = typer.Option(False, "--stand", help="The model held on a stand."),
    params: Path | None = typer.Option(
        None, "--params", help="TOML file overriding entries of the robot's parameter file."
    ),
    robot_file: Path | None = typer.Option(None, "--robot-file", help=_ROBOT_FILE_HELP),
    out: Path | None = typer.Option(
        None, "--out", help="Write the MJCF to this file (default: print it)."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing --out."),
) -> None:
    """Write the MuJoCo model (MJCF) a run of ROBOT uses; free-standing by default.

    Look at it with: biped view ROBOT (or python -m mujoco.viewer --mjcf model.xml).
    """
    if robot_file is not None:
        registry.load_file(robot_file)
    chosen = registry.get(robot)
    if hung and stand:
        raise ValidationError("--hung/--stand", "both", "at most one of them")
    variant = "hung" if hung else "stand" if stand else None
    if variant is not None and variant not in chosen.model_variants:
        models = ", ".join(chosen.model_variants)
        raise BipedError(f"--{variant}: {robot} has no {variant} model (its models: {models})")
    if out is not None and out.exists() and not overwrite:
        raise ValidationError("--out", str(out), "a file that does not exist yet, or --overwrite")
    if out is not None and out.is_dir():
        raise ValidationError("--out", str(out), "a file name, not a folder")
    values = chosen.parameters(params) if params is not None else None
    text = chosen.model(variant, values).xml
    if out is None:
        sys.stdout.write(text)
        return
    from biped.report.files import atomic_write

    def write(stream: IO[bytes]) -> None:
        stream.write(text.encode("utf-8"))

    atomic_write(out, write)
    print(f"wrote {out} ({chosen.name}, {variant or chosen.model_variants[0]} model)")
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        print(f"look at it with: biped view {chosen.name}{' --' + variant if variant else ''}")
