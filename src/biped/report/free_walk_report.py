"""The one report writer of a free walk, for every robot: log, plots, video and its page.

Files: ``log.csv`` (every logged sample: joints, then the trunk and the ZMP along x for a
walk in the sagittal plane, or the COM and the ZMP in x-y for a 3D one, the margins, the
commands), ``tracking.png`` and ``tracking_error.png`` (each joint against its plan, and the
difference), ``zmp.png`` (the measured centre of pressure against the planned ZMP),
``margin.png`` (the margins, planned and measured), ``support.png`` (the footprints from
above), ``com_error.png`` (a 3D walk) or ``trunk.png`` (the trunk's pitch, a planar walk) and
the video ``walk.mp4`` (or ``walk.gif``; :mod:`biped.report.video`). The page
(``summary.md``, ``index.html``) and ``summary.json`` are written from the returned
:class:`~biped.report.walk_page.ReportPage` by :func:`biped.jobs.walk.run_walk`.

What a walk method adds (the footprints it planned, its own rows, the page's title) comes in
one :class:`WalkView`; the rest is the result's (:class:`biped.sim.walk_result.WalkResult`).
A planar walk's feet walk in one plane: the view from above draws its footprints one sole
width apart, and the ZMP and the centre of pressure, measured along x only, on the line
between them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biped.gait.footsteps import FootstepPlan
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
from biped.sim.walk_result import WalkResult
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["WalkView", "walk_footage", "write_free_walk_report", "zmp_footprints"]

Array = NDArray[np.float64]

_UNITS = {"v": ("voltage_v", "voltages [V]"), "nm": ("torque_nm", "torques [N·m]")}

_TRACKING = (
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
)
_PLOTS_3D = (
    *_TRACKING,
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
_PLOTS_PLANAR = (
    *_TRACKING,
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
        "The planned footprints [mm]; the walk is planar, so the feet are drawn one sole "
        "width apart and the ZMP and the centre of pressure, known along x only, between them.",
    ),
    Plot("trunk.png", "Trunk pitch", "The trunk's pitch over the walk [deg], forward positive."),
)


@dataclass(frozen=True)
class WalkView:
    """What a walk method adds to the report of one of its walks.

    Attributes:
        title: The page's title.
        footprints: The planned footprints seen from above, (p_i, 2) each in [m].
        labels: Their labels.
        rows_before: Rows said before the shared figures (the method, the controller).
        rows_after: Rows said after them (the plan's own figures).
        support_m: A planar walk's planned support interval at the log times in [m],
            shape (m, 2), shaded in ``zmp.png``; None for a 3D walk.
    """

    title: str
    footprints: Sequence[Array]
    labels: Sequence[str]
    rows_before: tuple[tuple[str, str], ...] = ()
    rows_after: tuple[tuple[str, str], ...] = ()
    support_m: Array | None = None


def zmp_footprints(footsteps: FootstepPlan) -> tuple[list[Array], list[str]]:
    """A ZMP plan's footprints and their labels, for :attr:`WalkView.footprints`.

    Args:
        footsteps: The plan's footprints.
    """
    prints = [footsteps.footprint(i) for i in range(footsteps.count)]
    return prints, footprint_labels(footsteps.foot)


def _log_table(result: WalkResult[Any]) -> tuple[list[str], Array, str]:
    """The log's header, its table and what its columns hold."""
    joints = result.joints
    column, unit_words = _UNITS[result.command_unit]
    header = ["t_s", *(f"{j}_ref_rad" for j in joints), *(f"{j}_rad" for j in joints)]
    parts = [result.t, result.q_ref, result.q]
    if result.zmp_m.ndim == 1:
        header += ["trunk_x_m", "trunk_z_m", "trunk_pitch_rad", "zmp_x_m", "zmp_plan_x_m"]
        parts += [result.trunk, result.zmp_m, result.zmp_plan_m]
        holds = "joint angles [rad], trunk [m, rad], ZMP and margins [m]"
    else:
        nan = np.full((result.t.shape[0], 3), np.nan)
        com = result.com_m if result.com_m is not None else nan
        com_plan = result.com_plan_m if result.com_plan_m is not None else nan[:, :2]
        header += ["com_x_m", "com_y_m", "com_z_m", "com_plan_x_m", "com_plan_y_m"]
        header += ["zmp_x_m", "zmp_y_m", "zmp_plan_x_m", "zmp_plan_y_m"]
        parts += [com, com_plan, result.zmp_m, result.zmp_plan_m]
        holds = "joint angles [rad], centre of mass, ZMP and margins [m]"
    header += ["margin_m", "margin_plan_m", "support_margin_m", *(f"{j}_{column}" for j in joints)]
    parts += [result.margin_m, result.margin_plan_m, result.support_margin_m, result.commands]
    return header, np.column_stack(parts), f"{holds}, {unit_words}"


def write_free_walk_report(
    result: WalkResult[Any],
    folder: Path,
    view: WalkView,
    verdict: WalkVerdict | None = None,
    video: str | bool = "mp4",
) -> ReportPage:
    """Write the log, plots and video of a free walk; returns its page.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        view: What the walk's method adds.
        verdict: The walk's verdict, said first on the page.
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
    """
    folder.mkdir(parents=True, exist_ok=True)
    header, table, holds = _log_table(result)
    files = [write_csv(folder / "log.csv", header, table)]
    t, joints, name = result.t, result.joints, result.robot
    planar = result.zmp_m.ndim == 1
    if planar:
        middle = np.zeros_like(t)
        zmp_plan = np.column_stack([result.zmp_plan_m, middle])
        cop = np.column_stack([result.zmp_m, middle])
        note = "planar walk: ZMP and centre of pressure along x only, drawn between the feet"
    else:
        zmp_plan, cop, note = result.zmp_plan_m, result.zmp_m, ""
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
            support_m=view.support_m,
        ),
        "margin.png": margin_figure(
            t,
            result.margin_plan_m,
            result.margin_m,
            result.support_margin_m,
            f"{name}: distance inside the edge of the support",
        ),
        "support.png": support_figure(
            list(view.footprints),
            zmp_plan,
            cop,
            f"{name} from above: footprints, planned ZMP and measured centre of pressure",
            note=note,
            labels=list(view.labels),
        ),
    }
    figure, ax = figure_axes(figsize=(9.0, 3.0))
    ax.set_xlabel("time [s]")
    ax.grid(alpha=0.3)
    com_error = result.com_error_m
    rows = [*view.rows_before, *free_walk_rows(result, joints)]
    if com_error is not None:
        ax.plot(t, MM * com_error, color="tab:green")
        ax.set_ylabel("COM error [mm]")
        ax.set_title(f"{name}: centre of mass, distance from its plan (horizontal)")
        figures["com_error.png"] = figure
        rms = float(np.sqrt(np.nanmean(com_error**2)))
        largest = float(np.nanmax(com_error))
        rows.append(
            (
                "largest / RMS centre of mass error (horizontal)",
                f"{length_mm(largest)} / {length_mm(rms)}",
            )
        )
    else:
        ax.plot(t, np.degrees(result.trunk[:, 2]), color="tab:red")
        ax.set_ylabel("trunk pitch [deg]")
        ax.set_title(f"{name}: trunk pitch")
        figures["trunk.png"] = figure
    files += [save_figure(f, folder / file) for file, f in figures.items()]
    rows += [
        ("least stability margin of the plan", length_mm(result.min_planned_margin_m)),
        *view.rows_after,
        ("deepest sinking of a sole into the floor", length_mm(result.sinking_m, 2)),
    ]
    shown = write_walk_video(folder, walk_footage(result), video)
    if shown is not None:
        rows.append(shown.row())
        files.append(folder / shown.file)
    return ReportPage(
        title=view.title,
        verdict=verdict,
        figures=tuple(rows),
        plots=_PLOTS_PLANAR if planar else _PLOTS_3D,
        data=(("log.csv", f"every logged sample (every 10 ms): {holds}"),),
        fall=fall_words(result),
        summary_entries={"video": shown.summary()} if shown is not None else {},
        files=tuple(files),
    )


def walk_footage(result: WalkResult[Any]) -> Footage:
    """What the video shows: the logged states, the planned ZMP and the measured centre of
    pressure (a planar walk's on the line of its bodies); the fallback drawing joins each
    body to its parent.

    Args:
        result: The walk.
    """
    parents = result.body_parents
    chains = tuple((parents[b], b) for b in range(2, len(parents)))
    zmp_plan, cop = result.zmp_plan_m, result.zmp_m
    if cop.ndim == 1:
        line = np.full_like(cop, float(np.nanmean(result.bodies_m[:, 1:, 1])))
        zmp_plan, cop = np.column_stack([zmp_plan, line]), np.column_stack([cop, line])
    return Footage(
        t=result.t,
        bodies_m=result.bodies_m,
        chains=chains,
        mjcf=result.mjcf,
        qpos=result.qpos,
        zmp_plan_m=zmp_plan,
        cop_m=cop,
        step_starts_s=result.step_starts_s,
        title=f"{result.robot}, {result.controller}",
    )
