"""The report of a planar model-file robot's walk: log and plots, and what its page says.

Files: ``log.csv`` (every logged sample), ``tracking.png`` and ``tracking_error.png`` (each
leg joint against its plan, and the difference), ``zmp.png`` (the measured centre of
pressure against the plan's ZMP and its support interval), ``margin.png`` (the margins,
planned and measured), ``support.png`` (the footprints from above), ``trunk.png`` and the
video ``walk.mp4`` (or ``walk.gif``; :mod:`biped.report.video`). The
page and ``summary.json`` are written from the returned
:class:`~biped.report.walk_page.ReportPage` by :func:`biped.jobs.walk.run_walk`.

A planar model's feet walk in one plane: the view from above draws the right foot's
footprints below the left's, one sole width apart, and the ZMP and the centre of pressure,
measured along x only, on the line between them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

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
from biped.robots.model_file.planar_walk import PlanarFileWalkResult
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["write_planar_report"]

PLOTS = (
    Plot(
        "tracking.png",
        "Joint angles: desired and measured",
        "Each leg joint's planned angle (dashed) and the angle the simulation measured [deg].",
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
        "The planned footprints [mm]; the model is planar, so its feet are drawn one sole "
        "width apart and the ZMP and the centre of pressure, known along x only, between them.",
    ),
    Plot("trunk.png", "Trunk pitch", "The base's pitch over the walk [deg]."),
)


def write_planar_report(
    result: PlanarFileWalkResult,
    folder: Path,
    verdict: WalkVerdict | None = None,
    sole_width_m: float = 0.0,
    video: str | bool = "mp4",
) -> ReportPage:
    """Write the log, plots and video of a planar model-file walk; returns its page.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        verdict: The walk's verdict, said first on the page.
        sole_width_m: Width of a sole in [m] for the view from above (the robot file's
            foot box); the footprints are drawn as lines when 0.
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
    """
    folder.mkdir(parents=True, exist_ok=True)
    t, joints = result.t, result.joints
    header = ["t_s", *(f"{j}_ref_rad" for j in joints), *(f"{j}_rad" for j in joints)]
    header += ["trunk_x_m", "trunk_z_m", "trunk_pitch_rad", "zmp_x_m", "zmp_plan_x_m"]
    header += ["margin_m", "margin_plan_m", "support_margin_m"]
    header += [f"{j}_torque_nm" for j in joints]
    table = np.column_stack(
        [
            t,
            result.q_ref,
            result.q,
            result.trunk,
            result.zmp_m,
            result.zmp_plan_m,
            result.margin_m,
            result.margin_plan_m,
            result.support_margin_m,
            result.torque_nm,
        ]
    )
    files = [write_csv(folder / "log.csv", header, table)]
    name = result.robot
    idx = np.round(t * result.plan.gait.rate_hz).astype(int)
    plan = result.plan
    pose = plan.pattern.pose
    ankles = np.column_stack([pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0]])
    lane = sole_width_m if sole_width_m > 0.0 else plan.legs.feet.l_af
    prints, labels = sagittal_footprints_m(
        plan.zmp.feet_down,
        ankles,
        plan.legs.feet.l_ab,
        plan.legs.feet.l_af,
        (-lane, lane),
        sole_width_m,
    )
    middle = np.zeros_like(t)
    figures = {
        "tracking.png": joint_grid(
            t, result.q_ref, result.q, joints, f"{name}: joint angles, desired and measured"
        ),
        "tracking_error.png": error_grid(
            t, result.q_ref - result.q, joints, f"{name}: joint tracking error (desired − measured)"
        ),
        "zmp.png": zmp_figure(
            t,
            result.zmp_plan_m,
            result.zmp_m,
            f"{name}: centre of pressure against the planned ZMP",
            support_m=plan.zmp.support_m[idx],
        ),
        "margin.png": margin_figure(
            t,
            result.margin_plan_m,
            result.margin_m,
            result.support_margin_m,
            f"{name}: distance inside the edge of the support",
        ),
        "support.png": support_figure(
            prints,
            np.column_stack([result.zmp_plan_m, middle]),
            np.column_stack([result.zmp_m, middle]),
            f"{name} from above: footprints, planned ZMP and measured centre of pressure",
            note="planar model: feet drawn one sole width apart; ZMP and centre of pressure "
            "along x only",
            labels=labels,
        ),
    }
    figure, ax = figure_axes(figsize=(9.0, 3.0))
    ax.plot(t, np.degrees(result.trunk[:, 2]), color="tab:red")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("base pitch [deg]")
    ax.set_title(f"{name}: trunk pitch")
    ax.grid(alpha=0.3)
    figures["trunk.png"] = figure
    files += [save_figure(f, folder / file) for file, f in figures.items()]
    gait = plan.gait
    rows = [
        ("method", "seed 000's: splines for the feet and the hip, analytic two-link IK"),
        ("controller", result.controller),
        ("hip placement x_sd / step, x_ed / step", f"{gait.x_sd_ratio:.2f}, {gait.x_ed_ratio:.2f}"),
        *free_walk_rows(result, joints),
        ("least stability margin of the plan", length_mm(float(result.margin_plan_m.min()))),
        (
            "least stability margin of the plan with the thesis' hip placement",
            length_mm(result.thesis_min_margin_m),
        ),
        ("deepest sinking of a sole into the floor", length_mm(result.sinking_m, 2)),
        ("planning time", f"{plan.plan_wall_s:.1f} s"),
    ]
    shown = write_walk_video(folder, _footage(result), video)
    if shown is not None:
        rows.append(shown.row())
        files.append(folder / shown.file)
    return ReportPage(
        title=f"{name} walking in the sagittal plane (seed 000's method)",
        verdict=verdict,
        figures=tuple(rows),
        plots=PLOTS,
        data=(
            (
                "log.csv",
                "every logged sample (every 10 ms): joint angles [rad], trunk [m, rad], ZMP "
                "and margins [m], torques [N·m]",
            ),
        ),
        fall=fall_words(result),
        summary_entries={"video": shown.summary()} if shown is not None else {},
        files=tuple(files),
    )


def _footage(result: PlanarFileWalkResult) -> Footage:
    """What the video shows: the logged states, the plan's ZMP and the measured COP (on
    the trunk's line: the walk is planar); the fallback drawing joins each body to its
    parent."""
    chains: tuple[tuple[int, ...], ...] = ()
    if result.mjcf:
        import mujoco

        parents = mujoco.MjModel.from_xml_string(result.mjcf).body_parentid
        chains = tuple((int(parents[b]), b) for b in range(2, parents.shape[0]))
    line = np.full_like(result.zmp_m, float(np.nanmean(result.bodies_m[:, 1:, 1])))
    return Footage(
        t=result.t,
        bodies_m=result.bodies_m,
        chains=chains,
        mjcf=result.mjcf,
        qpos=result.qpos,
        zmp_plan_m=np.column_stack([result.zmp_plan_m, line]),
        cop_m=np.column_stack([result.zmp_m, line]),
        step_starts_s=tuple(float(k.t_s[0]) for k in result.plan.pattern.foot_knots),
        title=f"{result.robot}, {result.controller}",
    )
