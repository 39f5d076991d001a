"""The report folder of a free spatial10 walk: log, plots, summaries and the animation.

Contents: ``summary.md``, ``summary.json``, ``log.csv`` (joints, COM, ZMP, margin over time),
``tracking.png`` (joints against their references), ``zmp.png`` (measured centre of pressure
against the planned ZMP, x and y), ``margin.png`` (stability margin of both over time),
``com_error.png`` and the video ``walk.mp4`` (or ``walk.gif``; :mod:`biped.report.video`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biped.report.figures import figure_axes
from biped.report.files import write_csv, write_json
from biped.report.video import Footage, write_walk_video
from biped.report.walk_report import (
    joint_grid,
    markdown_table,
    save_figure,
    verdict_rows,
    write_text,
)
from biped.robots.spatial10.free_walk import FreeWalkResult
from biped.robots.spatial10.params import JOINTS as SPATIAL10_JOINTS
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["walk_footage", "write_free_report"]

Array = NDArray[np.float64]


def write_free_report(
    result: FreeWalkResult,
    folder: Path,
    video: str | bool = "mp4",
    verdict: WalkVerdict | None = None,
) -> list[Path]:
    """Write the report of a free spatial10 walk; returns the files written.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
        verdict: The walk's verdict, written into the summaries.
    """

    summary: dict[str, Any] = result.summary()
    if verdict is not None:
        summary["verdict"] = verdict.summary()
    t = result.t
    shown = write_walk_video(folder, walk_footage(result), video)
    if shown is not None:
        summary["video"] = shown.summary()
    files = [write_json(folder / "summary.json", summary)]
    header = ["t_s"]
    header += [f"{j}_ref_rad" for j in SPATIAL10_JOINTS] + [f"{j}_rad" for j in SPATIAL10_JOINTS]
    header += ["com_x_m", "com_y_m", "com_z_m", "com_plan_x_m", "com_plan_y_m"]
    header += ["zmp_x_m", "zmp_y_m", "zmp_plan_x_m", "zmp_plan_y_m", "margin_m", "margin_plan_m"]
    header += ["support_margin_m"]
    table = np.column_stack(
        [
            t,
            result.q_ref,
            result.q,
            result.com_m,
            result.com_plan_m,
            result.zmp_m,
            result.zmp_plan_m,
            result.margin_m,
            result.margin_plan_m,
            result.support_margin_m,
        ]
    )
    files.append(write_csv(folder / "log.csv", header, table))
    files.append(
        save_figure(
            joint_grid(t, result.q_ref, result.q, SPATIAL10_JOINTS, "spatial10 joint tracking"),
            folder / "tracking.png",
        )
    )
    figure, axes = figure_axes(2, 1, figsize=(8.0, 5.0), sharex=True)
    for axis, ax in enumerate(axes):
        ax.plot(t, result.zmp_plan_m[:, axis], "k--", label="planned ZMP")
        ax.plot(t, result.zmp_m[:, axis], color="tab:blue", linewidth=0.8, label="measured (CoP)")
        ax.set_ylabel(f"{'xy'[axis]} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[1].set_xlabel("t [s]")
    files.append(save_figure(figure, folder / "zmp.png"))
    figure, ax = figure_axes(figsize=(8.0, 3.0))
    ax.plot(t, result.margin_plan_m, "k--", label="planned ZMP in planned support")
    ax.plot(
        t, result.margin_m, color="tab:blue", linewidth=0.8, label="measured in planned support"
    )
    ax.plot(
        t,
        result.support_margin_m,
        color="tab:red",
        linewidth=0.8,
        label="measured in actual contact polygon",
    )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("ZMP margin [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    files.append(save_figure(figure, folder / "margin.png"))
    figure, ax = figure_axes(figsize=(8.0, 3.0))
    ax.plot(t, 1000.0 * result.com_error_m, color="tab:green")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("COM error [mm]")
    ax.grid(alpha=0.3)
    files.append(save_figure(figure, folder / "com_error.png"))
    com_max_mm = 1000 * summary["com_max_error_m"]
    com_rms_mm = 1000 * summary["com_rms_error_m"]
    rows = [
        ("controller", result.controller),
        (
            "fell",
            f"{result.fell}"
            + (f" at {result.fall_time_s:.2f} s ({result.fall_reason})" if result.fell else ""),
        ),
        ("steps completed", f"{result.steps_completed} of {result.steps_planned}"),
        ("simulated time", f"{result.sim_time_s:.2f} s"),
        ("real-time factor", f"{result.real_time_factor:.1f}"),
        ("max joint tracking error", f"{result.max_tracking_error_deg:.3f} deg"),
        ("ZMP RMS error (CoP vs pattern)", f"{1000 * result.zmp_rms_error_m:.2f} mm"),
        ("ZMP max error", f"{1000 * float(summary['zmp_max_error_m']):.2f} mm"),
        (
            "min stability margin (CoP in the actual contact polygon)",
            f"{1000 * float(summary['min_support_margin_m']):.1f} mm",
        ),
        (
            "min margin of the CoP in the planned support",
            f"{1000 * float(summary['min_margin_in_planned_support_m']):.1f} mm",
        ),
        (
            "min stability margin, planned",
            f"{1000 * float(summary['min_planned_margin_m']):.1f} mm",
        ),
        (
            "COM max / RMS error",
            f"{com_max_mm:.1f} / {com_rms_mm:.1f} mm",
        ),
        ("foot slip", f"{1000 * result.slip_m:.2f} mm"),
        ("sinking", f"{1000 * result.sinking_m:.2f} mm"),
        (
            "most saturated joint",
            f"{result.most_saturated_joint} ({float(result.saturated_pct.max()):.1f} %)",
        ),
    ]
    if verdict is not None:
        rows = verdict_rows(verdict) + rows
    if shown is not None:
        rows.append(shown.row())
    text = "# spatial10 walk\n\n" + markdown_table(rows)
    files.append(write_text(folder / "summary.md", text))
    if shown is not None:
        files.append(folder / shown.file)
    return files


def walk_footage(result: FreeWalkResult) -> Footage:
    """What the video shows: the logged states, the planned ZMP and the measured COP.

    Args:
        result: The walk.
    """
    from biped.robots.spatial10.model import spatial10_mjcf

    swings = [p.start_s for p in result.walk.reference.phases if len(p.feet) == 1]
    return Footage(
        t=result.t,
        bodies_m=result.bodies_m,
        chains=((1, 2, 3, 4), (1, 5, 6, 7)),
        mjcf=result.mjcf or spatial10_mjcf(),
        qpos=result.qpos if result.qpos is not None else _free_qpos(result),
        zmp_plan_m=result.zmp_plan_m,
        cop_m=result.zmp_m,
        step_starts_s=tuple(float(s) for s in swings),
        title=f"spatial10, {result.controller}",
    )


def _free_qpos(result: FreeWalkResult) -> Array | None:
    """Approximate full qpos rows for rendering: pelvis position, upright, joint angles."""
    model = _model(result)
    rows = np.tile(model.qpos0, (result.t.shape[0], 1))
    rows[:, :3] = result.bodies_m[:, 1]
    for column, name in enumerate(SPATIAL10_JOINTS):
        rows[:, model.jnt_qposadr[model.joint(name).id]] = result.q[:, column]
    return rows


def _model(result: FreeWalkResult) -> Any:
    """The model the walk stepped; compiled from the shipped files when the result lacks it."""
    if result.model is not None:
        return result.model
    import mujoco

    from biped.robots.spatial10.model import spatial10_mjcf

    return mujoco.MjModel.from_xml_string(spatial10_mjcf())
