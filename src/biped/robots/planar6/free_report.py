"""The report of a free planar6 walk (``biped walk --robot planar6``) and what its page says.

Files: ``log.csv`` (joints, trunk, measured and planned ZMP and margins over time),
``tracking.png`` and ``tracking_error.png`` (joints against their plan, and the difference),
``zmp.png`` (measured centre of pressure against the planned ZMP inside the planned support
interval), ``margin.png``, ``support.png`` (the footprints from above), ``trunk.png`` (the
trunk's pitch) and ``walk.gif``. The page and ``summary.json`` are written from the returned
:class:`~biped.report.walk_page.ReportPage` by :func:`biped.jobs.walk.run_walk`.

planar6 walks in the sagittal plane: its centre of pressure is measured along x alone, so the
view from above draws it, and the planned ZMP, on the line midway between the feet.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.report.figures import figure_axes
from biped.report.files import write_csv
from biped.report.video import Footage, write_walk_video
from biped.report.walk_page import Plot, ReportPage
from biped.report.walk_plots import (
    margin_figure,
    sagittal_footprints_m,
    support_figure,
    zmp_figure,
)
from biped.report.walk_report import error_grid, joint_grid, save_figure
from biped.report.walk_words import fall_words, free_walk_rows, length_mm
from biped.robots.planar6 import JOINTS
from biped.robots.planar6.free_walk import Planar6FreeResult
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["footprints_m", "write_planar6_free_report"]

Array = NDArray[np.float64]

PLOTS = (
    Plot(
        "tracking.png",
        "Joint angles: desired and measured",
        "Each joint's planned angle (dashed) and the angle the simulation measured [deg].",
    ),
    Plot(
        "tracking_error.png",
        "Joint tracking error",
        "Desired minus measured angle of each joint [deg]; each panel names its largest.",
    ),
    Plot(
        "zmp.png",
        "Centre of pressure against the planned ZMP",
        "Forward position [mm]: the plan's ZMP (dashed), the measured centre of pressure, "
        "and the planned support interval (shaded) they must stay in.",
    ),
    Plot(
        "margin.png",
        "Stability margin over time",
        "How far inside the edge of the support each point stayed [mm], positive inside. "
        "The red line is the stability margin: the centre of pressure inside the soles' "
        "actual contacts.",
    ),
    Plot(
        "support.png",
        "Footprints from above",
        "The planned footprints [mm]; the robot is planar, so the planned ZMP and the centre "
        "of pressure are known along x only and drawn midway between the feet.",
    ),
    Plot("trunk.png", "Trunk pitch", "The trunk's pitch over the walk [deg], forward positive."),
)


def footprints_m(result: Planar6FreeResult, foot_width_m: float) -> tuple[list[Array], list[str]]:
    """The planned footprints seen from above, and their labels
    (:func:`~biped.report.walk_plots.sagittal_footprints_m`): each sole at its leg's side,
    ``l3 / 2`` from the middle.

    Args:
        result: The walk.
        foot_width_m: Width of a sole in [m] (``[body] foot_width``).
    """
    robot = result.walk.robot
    pose = result.walk.pattern.pose
    ankles = np.column_stack([pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0]])
    half = robot.l3 / 2.0
    return sagittal_footprints_m(
        result.planned.feet_down, ankles, robot.l_ab, robot.l_af, (-half, half), foot_width_m
    )


def write_planar6_free_report(
    result: Planar6FreeResult,
    folder: Path,
    video: str | bool = "mp4",
    extra: Mapping[str, object] | None = None,
    verdict: WalkVerdict | None = None,
    foot_width_m: float = 0.0,
) -> ReportPage:
    """Write the log, plots and video of a free planar6 walk; returns its page.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
        extra: The hip choice's figures (``planned_min_margin_m_chosen`` and ``_thesis``).
        verdict: The walk's verdict, said first on the page.
        foot_width_m: Width of a sole in [m] for the view from above (``[body]
            foot_width``); the footprints are drawn as lines when 0.
    """
    folder.mkdir(parents=True, exist_ok=True)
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
    files = [write_csv(folder / "log.csv", header, table)]
    t = result.t
    idx = np.round(t / float(result.walk.joints.t[1])).astype(int)
    middle = np.zeros_like(t)
    prints, labels = footprints_m(result, foot_width_m)
    figures = {
        "tracking.png": joint_grid(
            t, result.q_ref, result.q, JOINTS, "planar6 free: joint angles, desired and measured"
        ),
        "tracking_error.png": error_grid(
            t,
            result.q_ref - result.q,
            JOINTS,
            "planar6 free: joint tracking error (desired − measured)",
        ),
        "zmp.png": zmp_figure(
            t,
            result.zmp_plan_m,
            result.zmp_m,
            "planar6 free: centre of pressure against the planned ZMP",
            support_m=result.planned.support_m[idx],
        ),
        "margin.png": margin_figure(
            t,
            result.margin_plan_m,
            result.margin_m,
            result.support_margin_m,
            "planar6 free: distance inside the edge of the support",
        ),
        "support.png": support_figure(
            prints,
            np.column_stack([result.zmp_plan_m, middle]),
            np.column_stack([result.zmp_m, middle]),
            "planar6 from above: footprints, planned ZMP and measured centre of pressure",
            note="planar robot: ZMP and centre of pressure along x only, drawn midway "
            "between the feet",
            labels=labels,
        ),
    }
    figure, ax = figure_axes(figsize=(9.0, 3.0))
    ax.plot(t, np.degrees(result.trunk[:, 2]), color="tab:red")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("trunk pitch [deg]")
    ax.set_title("planar6 free: trunk pitch")
    ax.grid(alpha=0.3)
    figures["trunk.png"] = figure
    files += [save_figure(f, folder / name) for name, f in figures.items()]
    gait = result.walk.pattern.gait
    rows = [
        ("controller", "computed-torque feed-forward and a voltage PD"),
        ("drive", result.drive),
        (
            "hip placement x_sd / step, x_ed / step",
            f"{gait.x_sd_ratio:.2f}, {gait.x_ed_ratio:.2f}",
        ),
        *free_walk_rows(result, JOINTS),
        ("least stability margin of the plan", length_mm(result.planned.min_margin_m)),
    ]
    given = dict(extra or {})
    if "planned_min_margin_m_thesis" in given:
        rows.append(
            (
                "least stability margin of the plan with the thesis' hip placement",
                length_mm(float(given["planned_min_margin_m_thesis"])),  # type: ignore[arg-type]
            )
        )
    shown = write_walk_video(folder, _footage(result), video)
    if shown is not None:
        rows.append(shown.row())
        files.append(folder / shown.file)
    return ReportPage(
        title="planar6 walking free in the sagittal plane",
        verdict=verdict,
        figures=tuple(rows),
        plots=PLOTS,
        data=(
            (
                "log.csv",
                "every logged sample (every 10 ms): joint angles [rad], trunk [m, rad], ZMP "
                "and margins [m]",
            ),
        ),
        fall=fall_words(result),
        summary_entries={"video": shown.summary()} if shown is not None else {},
        files=tuple(files),
    )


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
