"""The report folder of a 3D model-file robot's walk: summary, log, plots and the video.

Files: ``summary.json`` (the walk's summary with its verdict), ``summary.md`` (the same as a
table), ``log.csv`` (every logged sample), ``tracking.png`` (each leg joint against its
plan), ``zmp.png`` (the measured centre of pressure against the planned ZMP), ``margin.png``
(the ZMP margins, planned and measured), ``walk.mp4`` (or ``walk.gif``; the video,
:mod:`biped.report.video`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from biped.report.figures import figure_axes
from biped.report.files import write_csv, write_json
from biped.report.video import Footage, write_walk_video
from biped.report.walk_report import (
    joint_grid,
    markdown_table,
    save_figure,
    write_text,
)
from biped.robots.model_file.walk3d import FileWalkResult

__all__ = ["write_walk3d_report"]


def write_walk3d_report(
    result: FileWalkResult, summary: dict[str, Any], folder: Path, video: str | bool = "mp4"
) -> list[Path]:
    """Write the report of a 3D model-file walk; returns the files written.

    Args:
        result: The walk.
        summary: Its summary, with the verdict (``summary.json``).
        folder: Destination folder (created if missing).
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
    """
    folder.mkdir(parents=True, exist_ok=True)
    t = result.t
    joints = result.joints
    shown = write_walk_video(folder, _footage(result), video)
    if shown is not None:
        summary = {**summary, "video": shown.summary()}
    files = [write_json(folder / "summary.json", summary)]
    header = ["t_s", *(f"{j}_ref_rad" for j in joints), *(f"{j}_rad" for j in joints)]
    header += ["com_x_m", "com_y_m", "com_z_m", "com_plan_x_m", "com_plan_y_m"]
    header += ["zmp_x_m", "zmp_y_m", "zmp_plan_x_m", "zmp_plan_y_m", "margin_m", "margin_plan_m"]
    header += ["support_margin_m", *(f"{j}_torque_nm" for j in joints)]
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
            result.torque_nm,
        ]
    )
    files.append(write_csv(folder / "log.csv", header, table))
    title = f"{result.robot} joint tracking"
    files.append(
        save_figure(joint_grid(t, result.q_ref, result.q, joints, title), folder / "tracking.png")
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
    ax.plot(t, result.margin_m, color="tab:blue", linewidth=0.8, label="CoP in planned support")
    ax.plot(
        t, result.support_margin_m, color="tab:red", linewidth=0.8, label="CoP in contact polygon"
    )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("ZMP margin [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    files.append(save_figure(figure, folder / "margin.png"))
    rows = [(key, _cell(value)) for key, value in summary.items() if key not in _NESTED]
    verdict = summary.get("verdict", {})
    rows.insert(0, ("verdict", str(verdict.get("status", "")) if isinstance(verdict, dict) else ""))
    if shown is not None:
        rows.append(shown.row())
    files.append(
        write_text(folder / "summary.md", f"# {result.robot} walk\n\n" + markdown_table(rows))
    )
    if shown is not None:
        files.append(folder / shown.file)
    return files


def _footage(result: FileWalkResult) -> Footage:
    """What the video shows: the logged states, the planned ZMP and the measured COP; the
    fallback drawing joins each body to its parent."""
    chains: tuple[tuple[int, ...], ...] = ()
    if result.mjcf:
        import mujoco

        parents = mujoco.MjModel.from_xml_string(result.mjcf).body_parentid
        chains = tuple((int(parents[b]), b) for b in range(2, parents.shape[0]))
    swings = [p.start_s for p in result.plan.reference.phases if len(p.feet) == 1]
    return Footage(
        t=result.t,
        bodies_m=result.bodies_m,
        chains=chains,
        mjcf=result.mjcf,
        qpos=result.qpos,
        zmp_plan_m=result.zmp_plan_m,
        cop_m=result.zmp_m,
        step_starts_s=tuple(float(s) for s in swings),
        title=f"{result.robot}, {result.controller}",
    )


_NESTED = ("verdict", "saturated_pct", "video")


def _cell(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
