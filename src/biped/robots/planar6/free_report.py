"""The report folder of a free planar6 walk (``biped walk --robot planar6``).

Contents: ``summary.json``, ``summary.md``, ``log.csv`` (joints, trunk, measured and planned
ZMP and margins over time), ``zmp.png`` (measured centre of pressure against the planned ZMP
inside the planned support interval, and the trunk's pitch), and the video ``walk.mp4`` (or
``walk.gif``; :mod:`biped.report.video`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import IO, Any

import numpy as np

from biped.report.figures import figure_axes
from biped.report.files import atomic_write, write_csv, write_json
from biped.report.video import Footage, write_walk_video
from biped.report.walk_report import verdict_rows
from biped.robots.planar6 import JOINTS
from biped.robots.planar6.free_walk import Planar6FreeResult
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["write_planar6_free_report"]


def _number(value: object) -> str:
    if isinstance(value, float):
        return "-" if not math.isfinite(value) else f"{value:.4g}"
    return str(value)


def write_planar6_free_report(
    result: Planar6FreeResult,
    folder: Path,
    video: str | bool = "mp4",
    extra: dict[str, Any] | None = None,
    verdict: WalkVerdict | None = None,
) -> list[Path]:
    """Write the report of a free planar6 walk; returns the files written.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
        extra: More JSON-ready figures for the summary (the hip choice).
        verdict: The walk's verdict, written into the summaries.
    """
    folder.mkdir(parents=True, exist_ok=True)
    summary: dict[str, Any] = {**result.summary(), **(extra or {})}
    if verdict is not None:
        summary["verdict"] = verdict.summary()
    shown = write_walk_video(folder, _footage(result), video)
    if shown is not None:
        summary["video"] = shown.summary()
    files = [write_json(folder / "summary.json", summary)]
    rows = (verdict_rows(verdict) if verdict is not None else []) + [
        (key, _number(value))
        for key, value in summary.items()
        if not isinstance(value, dict | list | tuple)
    ]
    if shown is not None:
        rows.append(shown.row())
    text = (
        "# planar6 walking free in the sagittal plane\n\n| quantity | value |\n|---|---|\n"
        + "".join(f"| {k} | {v} |\n" for k, v in rows)
    )

    def write_text(stream: IO[bytes]) -> None:
        stream.write(text.encode("utf-8"))

    files.append(atomic_write(folder / "summary.md", write_text))
    header = ["t_s", *(f"{j}_ref_rad" for j in JOINTS), *(f"{j}_rad" for j in JOINTS)]
    header += ["trunk_x_m", "hip_z_m", "trunk_pitch_rad", "zmp_x_m", "zmp_plan_x_m"]
    header += ["margin_m", "margin_plan_m", "support_margin_m"]
    table = np.column_stack(
        [
            result.t,
            result.q_ref,
            result.q,
            result.trunk,
            result.zmp_m,
            result.zmp_plan_m,
            result.margin_m,
            result.margin_plan_m,
            result.support_margin_m,
        ]
    )
    files.append(write_csv(folder / "log.csv", header, table))
    figure, axes = figure_axes(2, 1, figsize=(10.0, 5.5), sharex=True)
    idx = np.round(result.t / float(result.walk.joints.t[1])).astype(int)
    support = result.planned.support_m[idx]
    axes[0].fill_between(result.t, support[:, 0], support[:, 1], alpha=0.2, label="support")
    axes[0].plot(result.t, result.zmp_plan_m, "k--", label="planned ZMP")
    axes[0].plot(result.t, result.zmp_m, color="tab:blue", label="centre of pressure")
    axes[0].set_ylabel("x [m]")
    axes[0].legend(loc="upper left")
    axes[1].plot(result.t, np.degrees(result.trunk[:, 2]), color="tab:red")
    axes[1].set_ylabel("trunk pitch [deg]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    files.append(
        atomic_write(folder / "zmp.png", lambda s: figure.savefig(s, format="png", dpi=100))
    )
    if shown is not None:
        files.append(folder / shown.file)
    return files


def _footage(result: Planar6FreeResult) -> Footage:
    """What the video shows: the logged states, the planned ZMP and the measured COP (on
    the trunk's line, y = 0: the walk is planar)."""
    zero = np.zeros_like(result.zmp_m)
    return Footage(
        t=result.t,
        bodies_m=result.bodies_m,
        # Side-view chains: trunk, right thigh-shank-foot, left thigh-shank-foot.
        chains=((1, 2, 3, 4), (1, 5, 6, 7)),
        mjcf=result.mjcf,
        qpos=result.qpos,
        zmp_plan_m=np.column_stack([result.zmp_plan_m, zero]),
        cop_m=np.column_stack([result.zmp_m, zero]),
        step_starts_s=tuple(float(k.t_s[0]) for k in result.walk.pattern.foot_knots),
        title=f"planar6 free, {result.drive} drive",
    )
