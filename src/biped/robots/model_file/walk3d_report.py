"""The report of a 3D model-file robot's walk: log, plots and the video, and its page.

Files: ``log.csv`` (every logged sample), ``tracking.png`` (each leg joint against its plan),
``tracking_error.png`` (desired minus measured), ``zmp.png`` (the measured centre of
pressure against the planned ZMP), ``margin.png`` (the margins, planned and measured),
``support.png`` (the footprints from above), ``com_error.png`` and the video ``walk.mp4``
(or ``walk.gif``; :mod:`biped.report.video`). The page and
``summary.json`` are written from the returned :class:`~biped.report.walk_page.ReportPage`
by :func:`biped.jobs.walk.run_walk`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from biped.report.figures import figure_axes
from biped.report.files import write_csv
from biped.report.video import Footage, write_walk_video
from biped.report.walk_page import Plot, ReportPage
from biped.report.walk_plots import (
    MM,
    footprint_labels,
    margin_figure,
    support_figure,
    zmp_figure,
)
from biped.report.walk_report import error_grid, joint_grid, save_figure
from biped.report.walk_words import fall_words, free_walk_rows, length_mm
from biped.robots.model_file.walk3d import FileWalkResult
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["write_walk3d_report"]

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
        "Forward (x) and sideways (y) [mm]: the plan's ZMP (dashed) and the centre of "
        "pressure of the floor's forces on the soles; gaps are times no sole touched.",
    ),
    Plot(
        "margin.png",
        "Stability margin over time",
        "How far inside the edge of the support each point stayed [mm], positive inside. "
        "The red line is the stability margin: the centre of pressure inside the polygon of "
        "the soles' actual contacts.",
    ),
    Plot(
        "support.png",
        "Footprints from above",
        "The planned footprints, the planned ZMP and the measured centre of pressure, x and "
        "y on one scale [mm].",
    ),
    Plot(
        "com_error.png",
        "Centre of mass tracking error",
        "Horizontal distance of the model's centre of mass from the planned one [mm].",
    ),
)


def write_walk3d_report(
    result: FileWalkResult,
    folder: Path,
    verdict: WalkVerdict | None = None,
    video: str | bool = "mp4",
) -> ReportPage:
    """Write the log, plots and video of a 3D model-file walk; returns its page.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        verdict: The walk's verdict, said first on the page.
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
    """
    folder.mkdir(parents=True, exist_ok=True)
    t = result.t
    joints = result.joints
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
    files = [write_csv(folder / "log.csv", header, table)]
    name = result.robot
    steps = result.plan.footsteps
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
        ),
        "margin.png": margin_figure(
            t,
            result.margin_plan_m,
            result.margin_m,
            result.support_margin_m,
            f"{name}: distance inside the edge of the support",
        ),
        "support.png": support_figure(
            [steps.footprint(i) for i in range(steps.count)],
            result.zmp_plan_m,
            result.zmp_m,
            f"{name} from above: footprints, planned ZMP and measured centre of pressure",
            labels=footprint_labels(steps.foot),
        ),
    }
    figure, ax = figure_axes(figsize=(9.0, 3.0))
    ax.plot(t, MM * result.com_error_m, color="tab:green")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("COM error [mm]")
    ax.set_title(f"{name}: centre of mass, distance from its plan (horizontal)")
    ax.grid(alpha=0.3)
    figures["com_error.png"] = figure
    files += [save_figure(f, folder / file) for file, f in figures.items()]
    rows = [("controller", result.controller), *free_walk_rows(result, joints)]
    rows += [
        (
            "largest centre of mass error (horizontal)",
            length_mm(float(np.nanmax(result.com_error_m))),
        ),
        ("least stability margin of the plan", length_mm(float(result.margin_plan_m.min()))),
        ("deepest sinking of a sole into the floor", length_mm(result.sinking_m, 2)),
        (
            "planning time",
            f"{result.plan.plan_wall_s:.1f} s ({result.plan_time_share:.2f} s per simulated second)"
            if math.isfinite(result.plan_time_share)
            else f"{result.plan.plan_wall_s:.1f} s",
        ),
    ]
    shown = write_walk_video(folder, _footage(result), video)
    if shown is not None:
        rows.append(shown.row())
        files.append(folder / shown.file)
    return ReportPage(
        title=f"{name} walking free on flat ground ({result.controller})",
        verdict=verdict,
        figures=tuple(rows),
        plots=PLOTS,
        data=(
            (
                "log.csv",
                "every logged sample (every 10 ms): joint angles [rad], centre of mass, ZMP "
                "and margins [m], torques [N·m]",
            ),
        ),
        fall=fall_words(result),
        missing_verdict="no verdict was given to the report",
        summary_entries={"video": shown.summary()} if shown is not None else {},
        files=tuple(files),
    )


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
