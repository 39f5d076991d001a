"""spatial10's own commands (its cli module): ``biped gait spatial10`` plans the ZMP-preview
walk of seed 001 and writes its results."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from biped.cli.budget import note_kept
from biped.cli.gait_common import (
    check_plan_size,
    given_options,
    load_overrides,
    show_summary,
    write_plan_data,
)
from biped.cli.options import choices
from biped.cli.tables import CSV_HELP, TextTable, check_csv_path
from biped.gait.swing import SwingProfile

if TYPE_CHECKING:
    from biped.robots.spatial10.gait import Spatial10Walk

__all__ = ["COMMANDS", "spatial10_command", "write_walk"]


def spatial10_command(
    steps: int = typer.Option(
        10,
        "--steps",
        help="Number of steps (swings), >= 2; a walk that would not fit in memory is refused.",
    ),
    step_length: float | None = typer.Option(
        None, "--step-length", help="Distance between successive footprints [m] (0.2)."
    ),
    step_period: float | None = typer.Option(
        None, "--step-period", help="Step period, double + single support [s] (10)."
    ),
    double_support: float | None = typer.Option(
        None, "--double-support", help="Double-support time [s] (5)."
    ),
    preview: int | None = typer.Option(None, "--preview", help="Preview samples N (1200)."),
    dt: float | None = typer.Option(None, "--dt", help="Sample period T [s] (0.001)."),
    swing_height: float | None = typer.Option(None, help="Swing apex height [m] (0.1)."),
    swing_profile: str | None = typer.Option(
        None,
        metavar=choices(SwingProfile),
        help="arc (the thesis), arc_quintic or quintic (smooth lift-off/touchdown).",
    ),
    params: Path | None = typer.Option(
        None, "--params", help="TOML file overriding spatial10.toml entries."
    ),
    out: Path | None = typer.Option(
        None, "--out", help="Folder for CSV, plots and GIF (new or empty)."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty --out whole."),
    decimate: int = typer.Option(
        1,
        "--decimate",
        help="Write every N-th sample to the CSV files (1: all; 10 writes 100 Hz of the 1 kHz "
        "plan, a tenth of the size).",
    ),
    gif: bool = typer.Option(True, "--gif/--no-gif", help="Write the 3D animation."),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="Write the PNG plots."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    csv: Path | None = typer.Option(None, "--csv", help=CSV_HELP),
) -> None:
    """Plan spatial10's ZMP-preview walk (its thesis' section 4.3 by default) and summarise it."""
    # Imported here, not above, so that ``biped --help`` does not load the planner.
    from biped.report.files import run_folder
    from biped.robots.spatial10 import Spatial10Params
    from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk
    from biped.robots.steps import check_steps

    check_steps(steps)
    overrides, origin = load_overrides(params)
    robot = Spatial10Params.load(overrides, origin)
    gait = Spatial10GaitParams.load(
        overrides,
        **given_options(
            steps=steps,
            step_length_m=step_length,
            step_period_s=step_period,
            double_support_s=double_support,
            n_preview=preview,
            dt_s=dt,
            swing_height_m=swing_height,
            swing_profile=swing_profile,
        ),
    )
    check_plan_size(
        gait,
        out is not None,
        plots,
        gif,
        decimate,
        _shrink_hint(overrides),
        "--preview" if preview is not None else "",
    )
    check_csv_path(csv)
    with run_folder(out, overwrite, note_kept) as run:
        walk = plan_walk(robot, gait)
        written = run.final(write_walk(walk, run.path, plots, gif, decimate)) if run else []
    show_summary(walk.summary.as_dict(), written, as_json, lambda: _describe(walk), csv)


def _shrink_hint(overrides: dict[str, Any] | None) -> str:
    """What shrinks a plan too long for memory: --dt, and where the ``--params`` file sets
    the [gait] entries that lengthen the walk, those entries as written (so that the refusal
    names the entry that made the walk long)."""
    section = (overrides or {}).get("gait", {})
    set_here = [
        f"gait.{key} = {_as_written(section[key])}"
        for key in ("dt", "hold", "step_period", "double_support")
        if isinstance(section, dict) and key in section
    ]
    if not set_here:
        return "raise --dt"
    return f"raise --dt or shorten the walk (--params sets {', '.join(set_here)})"


def _as_written(entry: object) -> str:
    if isinstance(entry, dict):
        unit = entry.get("unit")
        return f"{entry.get('value')}" + (f" {unit}" if unit else "")
    return str(entry)


def write_walk(
    walk: Spatial10Walk, folder: Path, plots: bool = True, gif: bool = True, decimate: int = 1
) -> list[Path]:
    """Write joints.csv, com_zmp.csv, feet.csv, summary.json and, if asked, plots and a GIF.

    Args:
        walk: The planned walk.
        folder: Destination folder.
        plots: Write the PNG plots.
        gif: Write the animation.
        decimate: Write every ``decimate``-th sample to the CSV files.

    Returns:
        The paths written.
    """
    joints = walk.joints
    com = walk.com
    com_header = ["t", "zmp_ref_x", "zmp_ref_y", "zmp_x", "zmp_y", "com_x", "com_y"]
    com_header += ["com_vx", "com_vy", "com_ax", "com_ay", "u_x", "u_y", "stability_margin"]
    table = [
        com.t,
        com.zmp_reference,
        com.zmp,
        com.com,
        com.com_velocity,
        com.com_acceleration,
        com.jerk,
        walk.stability_margin_m,
    ]
    feet_header = ["t"] + [f"{side}_ankle_{c}" for side in ("r", "l") for c in "xyz"]
    feet_header += [f"pelvis_{c}" for c in "xyz"]
    feet = [joints.t, walk.r_ankle_m, walk.l_ankle_m, walk.pelvis_m]
    tables = [("com_zmp.csv", com_header, table), ("feet.csv", feet_header, feet)]
    written = write_plan_data(folder, joints, tables, walk.summary.as_dict(), decimate)
    if plots:
        from biped.robots.spatial10.plots import save_walk_plots

        written += save_walk_plots(walk, folder / "plots")
    if gif:
        from biped.robots.spatial10.animation import save_walk_gif

        written.append(save_walk_gif(walk, folder / "walk.gif"))
    return written


def _describe(walk: Spatial10Walk) -> tuple[TextTable, str]:
    from biped.robots.spatial10 import JOINTS

    summary = walk.summary
    rows = tuple(
        (
            f"θ{index + 1} {joint}",
            summary.min_deg[joint],
            summary.max_deg[joint],
            summary.max_joint_speed_deg_s[joint],
        )
        for index, joint in enumerate(JOINTS)
    )
    table = TextTable(
        f"spatial10 walk: {summary.samples} samples, {summary.duration_s:.2f} s",
        ("joint", "min [deg]", "max [deg]", "max speed [deg/s]"),
        rows,
        ("", ".2f", ".2f", ".1f"),
    )
    totals = (
        f"distance {summary.distance_m:.3f} m, "
        f"max ZMP error {1e3 * summary.max_zmp_error_m:.3f} mm, "
        f"min stability margin {1e3 * summary.min_stability_margin_m:.1f} mm"
    )
    return table, totals


COMMANDS = {("gait", "spatial10"): spatial10_command}
"""spatial10's commands by their path under ``biped``: ``biped gait spatial10``."""
