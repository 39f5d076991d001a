"""planar6's own commands (its cli module): ``biped gait planar6`` plans its walk and writes
its trajectories, plots and GIF; ``biped latency`` measures what its serial link costs."""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from biped.actuation.pid import GAIN_SETS
from biped.cli.budget import note_kept
from biped.cli.gait_common import (
    check_plan_size,
    given_options,
    load_overrides,
    show_summary,
    write_plan_data,
)
from biped.cli.options import choices
from biped.cli.tables import CSV_HELP, TextTable, check_csv_path, print_table, write_table_csv
from biped.errors import ValidationError

if TYPE_CHECKING:
    from biped.robots.planar6.gait import Planar6Walk

__all__ = ["COMMANDS", "FOOT_SPLINES", "latency_command", "planar6_command", "write_walk"]

FOOT_SPLINES = ("cubic", "quintic")
"""What ``--foot-spline`` takes (``biped.robots.planar6.pattern.FootSpline``, which this
module does not import before a command runs: it loads SciPy)."""


def planar6_command(
    steps: int = typer.Option(
        10,
        "--steps",
        help="Number of steps K (>= 2); a walk that would not fit in memory is refused.",
    ),
    step_length: float | None = typer.Option(
        None, "--step-length", help="Step size D_s [m] (Table 4.1: 0.4)."
    ),
    step_period: float | None = typer.Option(
        None, "--step-period", help="Step period T_c [s] (Table 4.1: 1.0)."
    ),
    period: float | None = typer.Option(
        None, "--period", hidden=True, help="The former name of --step-period (deprecated)."
    ),
    rate: float = typer.Option(100.0, "--rate", help="Sampling rate [Hz]."),
    double_support_ratio: float | None = typer.Option(None, help="T_d / T_c (Table 4.1: 0.2)."),
    apex_time_ratio: float | None = typer.Option(None, help="T_m / T_c (Table 4.1: 0.55)."),
    apex_forward_ratio: float | None = typer.Option(None, help="l_ao / D_s (Table 4.1: 0.95)."),
    apex_height: float | None = typer.Option(None, help="Swing apex ankle height H_ao [m] (0.14)."),
    hip_height: float | None = typer.Option(None, help="Hip height H_z [m] (0.64)."),
    x_sd_ratio: float | None = typer.Option(None, help="x_sd / D_s (0.45)."),
    x_ed_ratio: float | None = typer.Option(None, help="x_ed / D_s (0.45)."),
    toe_off_deg: float | None = typer.Option(None, help="Toe-off angle θ_b [deg] (assumed 15)."),
    heel_strike_deg: float | None = typer.Option(
        None, help="Heel-strike angle θ_f [deg] (assumed 15)."
    ),
    foot_spline: str = typer.Option(
        "cubic",
        metavar=choices(FOOT_SPLINES),
        help="cubic (the thesis) or quintic (C² at touchdown).",
    ),
    params: Path | None = typer.Option(
        None, "--params", help="TOML file overriding [geometry], [limits] or [gait] entries."
    ),
    out: Path | None = typer.Option(
        None, "--out", help="Folder for CSV, plots and GIF (new or empty)."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty --out whole."),
    decimate: int = typer.Option(
        1, "--decimate", help="Write every N-th sample to the CSV files (1: all)."
    ),
    gif: bool = typer.Option(
        True, "--gif/--no-gif", help="Write the stick-figure animation (at most 300 frames)."
    ),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="Write the PNG plots."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    csv: Path | None = typer.Option(None, "--csv", help=CSV_HELP),
) -> None:
    """Plan planar6's walk (its thesis' Table 4.1 by default) and summarise it."""
    # Imported here, not above, so that ``biped --help`` does not load the planner.
    from biped.report.files import run_folder
    from biped.robots.planar6 import Planar6Params
    from biped.robots.planar6.gait import plan_walk
    from biped.robots.planar6.pattern import Planar6GaitParams
    from biped.robots.steps import check_steps

    check_steps(steps)
    step_period = _step_period(step_period, period)
    overrides, origin = load_overrides(params)
    robot = Planar6Params.load(overrides, origin)
    gait = Planar6GaitParams.load(
        overrides,
        **given_options(
            steps=steps,
            step_length_m=step_length,
            period_s=step_period,
            rate_hz=rate,
            double_support_ratio=double_support_ratio,
            apex_time_ratio=apex_time_ratio,
            apex_forward_ratio=apex_forward_ratio,
            apex_height_m=apex_height,
            hip_height_m=hip_height,
            x_sd_ratio=x_sd_ratio,
            x_ed_ratio=x_ed_ratio,
            toe_off_angle_rad=None if toe_off_deg is None else math.radians(toe_off_deg),
            heel_strike_angle_rad=None
            if heel_strike_deg is None
            else math.radians(heel_strike_deg),
            foot_spline=foot_spline,
        ),
    )
    check_plan_size(gait, out is not None, plots, gif, decimate, "lower --rate")
    check_csv_path(csv)
    with run_folder(out, overwrite, note_kept) as run:
        walk = plan_walk(robot, gait)
        written = run.final(write_walk(walk, run.path, plots, gif, decimate)) if run else []
    show_summary(walk.summary.as_dict(), written, as_json, lambda: _describe(walk), csv)


def _step_period(step_period: float | None, period: float | None) -> float | None:
    """``--step-period``, or its former name ``--period`` (which old scripts still pass:
    accepted, with a note on stderr; both at once are refused)."""
    if period is None:
        return step_period
    if step_period is not None:
        raise ValidationError(
            "--period", period, "left out: it is the former name of --step-period, given too"
        )
    print("biped: --period is deprecated; use --step-period", file=sys.stderr)
    return period


def write_walk(
    walk: Planar6Walk, folder: Path, plots: bool = True, gif: bool = True, decimate: int = 1
) -> list[Path]:
    """Write joints.csv, task_space.csv, summary.json and, if asked, plots and a GIF.

    Args:
        walk: The planned walk.
        folder: Destination folder.
        plots: Write the PNG plots.
        gif: Write the animation.
        decimate: Write every ``decimate``-th sample to the CSV files.

    Returns:
        The paths written.
    """
    pose, vel = walk.pattern.pose, walk.pattern.velocity
    task_names = [
        "hip_x",
        "hip_z",
        "r_ankle_x",
        "r_ankle_z",
        "r_foot_pitch",
        "l_ankle_x",
        "l_ankle_z",
        "l_foot_pitch",
    ]

    def columns(p: Any) -> list[Any]:
        return [
            p.hip_xz,
            p.right_ankle_xz,
            p.right_foot_pitch,
            p.left_ankle_xz,
            p.left_foot_pitch,
        ]

    task = [walk.joints.t, *columns(pose), *columns(vel)]
    task_header = ["t"] + task_names + [f"d_{name}" for name in task_names]
    tables = [("task_space.csv", task_header, task)]
    written = write_plan_data(folder, walk.joints, tables, walk.summary.as_dict(), decimate)
    if plots:
        from biped.robots.planar6.plots import save_walk_plots

        written += save_walk_plots(walk, folder / "plots")
    if gif:
        from biped.robots.planar6.animation import save_walk_gif

        written.append(save_walk_gif(walk, folder / "walk.gif"))
    return written


def _describe(walk: Planar6Walk) -> tuple[TextTable, str]:
    from biped.robots.planar6 import JOINTS

    summary = walk.summary
    rows = tuple(
        (
            joint,
            summary.min_deg[joint],
            summary.max_deg[joint],
            summary.max_joint_speed_deg_s[joint],
            summary.range_use_pct[joint],
            summary.limit_margin_deg[joint],
        )
        for joint in JOINTS
    )
    table = TextTable(
        f"planar6 walk: {summary.samples} samples, {summary.duration_s:.2f} s",
        (
            "joint",
            "min [deg]",
            "max [deg]",
            "max speed [deg/s]",
            "range use [%]",
            "limit margin [deg]",
        ),
        rows,
        ("", ".2f", ".2f", ".1f", ".1f", ".2f"),
    )
    totals = (
        f"distance {summary.distance_m:.3f} m, reach margin {summary.reach_margin_mm:.1f} mm, "
        f"max ground penetration {summary.max_penetration_mm:.2f} mm"
    )
    return table, totals


def latency_command(
    steps: int = typer.Option(3, "--steps", help="Steps of the planar6 walk."),
    controller: str = typer.Option(
        "pid_II", "--controller", metavar=choices(GAIN_SETS), help="Chapter-6 gain set."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the table as JSON."),
    csv: Path | None = typer.Option(None, "--csv", help=CSV_HELP),
) -> None:
    """Tracking error of planar6 at 9600 and 115200 baud over the emulator, and in process."""
    from biped.robots.planar6 import Planar6Params
    from biped.robots.planar6.gait import plan_walk
    from biped.robots.planar6.latency import latency_study
    from biped.robots.planar6.pattern import Planar6GaitParams

    if controller not in GAIN_SETS:
        raise ValidationError("--controller", controller, f"one of {list(GAIN_SETS)}")
    check_csv_path(csv)
    start = time.monotonic()
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=steps))
    rows = latency_study(walk.joints, controller)
    joints = walk.joints.joints
    table = TextTable(
        f"planar6 tracking over its link ({controller}): max |error| per joint",
        ("run", "delay [periods]", *(f"{j} [deg]" for j in joints)),
        tuple((r.label, r.delay_periods, *r.max_error_deg) for r in rows),
        ("", "d", *(".2f",) * len(joints)),
    )
    if csv is not None:
        write_table_csv(table, csv)
    if as_json:
        figures = [
            {
                "label": r.label,
                "baud": r.baud,
                "delay_periods": r.delay_periods,
                "max_error_deg": list(r.max_error_deg),
            }
            for r in rows
        ]
        print(json.dumps(figures, indent=2))
        return
    print_table(table)
    print(f"({time.monotonic() - start:.1f} s)")
    if csv is not None:
        print(f"wrote {csv}")


COMMANDS = {("gait", "planar6"): planar6_command, ("latency",): latency_command}
"""planar6's commands by their path under ``biped``: ``biped gait planar6``, ``biped latency``."""
