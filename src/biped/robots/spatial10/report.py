"""The report of a free spatial10 walk: log, plots and the animation, and what its page says.

Files: ``log.csv`` (joints, COM, ZMP, margins over time), ``tracking.png`` (joints against
their plan), ``tracking_error.png`` (desired minus measured), ``zmp.png`` (measured centre of
pressure against the planned ZMP, x and y), ``margin.png`` (how far inside the support each
stayed), ``support.png`` (the footprints from above, ZMP and centre of pressure over them),
``com_error.png`` and the video ``walk.mp4`` (or ``walk.gif``; :mod:`biped.report.video`).
The page (``summary.md``, ``index.html``) and ``summary.json`` are written from the returned
:class:`~biped.report.walk_page.ReportPage` by :func:`biped.jobs.walk.run_walk`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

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
from biped.robots.spatial10.free_walk import FreeWalkResult
from biped.robots.spatial10.params import JOINTS as SPATIAL10_JOINTS
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["walk_footage", "write_free_report"]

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


def write_free_report(
    result: FreeWalkResult,
    folder: Path,
    video: str | bool = "mp4",
    verdict: WalkVerdict | None = None,
) -> ReportPage:
    """Write the log, plots and video of a free spatial10 walk; returns its page.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none).
        verdict: The walk's verdict, said first on the page.
    """
    t = result.t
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
    files = [write_csv(folder / "log.csv", header, table)]
    figures = {
        "tracking.png": joint_grid(
            t,
            result.q_ref,
            result.q,
            SPATIAL10_JOINTS,
            "spatial10: joint angles, desired and measured",
        ),
        "tracking_error.png": error_grid(
            t,
            result.q_ref - result.q,
            SPATIAL10_JOINTS,
            "spatial10: joint tracking error (desired − measured)",
        ),
        "zmp.png": zmp_figure(
            t,
            result.zmp_plan_m,
            result.zmp_m,
            "spatial10: centre of pressure against the planned ZMP",
        ),
        "margin.png": margin_figure(
            t,
            result.margin_plan_m,
            result.margin_m,
            result.support_margin_m,
            "spatial10: distance inside the edge of the support",
        ),
        "support.png": support_figure(
            [result.walk.footsteps.footprint(i) for i in range(result.walk.footsteps.count)],
            result.zmp_plan_m,
            result.zmp_m,
            "spatial10 from above: footprints, planned ZMP and measured centre of pressure",
            labels=footprint_labels(result.walk.footsteps.foot),
        ),
    }
    figure, ax = figure_axes(figsize=(9.0, 3.0))
    ax.plot(t, MM * result.com_error_m, color="tab:green")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("COM error [mm]")
    ax.set_title("spatial10: centre of mass, distance from its plan (horizontal)")
    ax.grid(alpha=0.3)
    figures["com_error.png"] = figure
    files += [save_figure(f, folder / name) for name, f in figures.items()]
    summary: dict[str, Any] = result.summary()
    rows = [("controller", result.controller), *free_walk_rows(result, SPATIAL10_JOINTS)]
    rows += [
        (
            "largest / RMS centre of mass error (horizontal)",
            f"{length_mm(float(summary['com_max_error_m']))} / "
            f"{length_mm(float(summary['com_rms_error_m']))}",
        ),
        ("least stability margin of the plan", length_mm(float(summary["min_planned_margin_m"]))),
        ("deepest sinking of a sole into the floor", length_mm(result.sinking_m, 2)),
    ]
    shown = write_walk_video(folder, walk_footage(result), video)
    if shown is not None:
        rows.append(shown.row())
        files.append(folder / shown.file)
    return ReportPage(
        title=f"spatial10 walking free on flat ground ({result.controller})",
        verdict=verdict,
        figures=tuple(rows),
        plots=PLOTS,
        data=(
            (
                "log.csv",
                "every logged sample (every 10 ms): joint angles [rad], centre of mass, ZMP "
                "and margins [m]",
            ),
        ),
        fall=fall_words(result),
        summary_entries={"video": shown.summary()} if shown is not None else {},
        files=tuple(files),
    )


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
