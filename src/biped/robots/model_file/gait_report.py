"""The plots of a model-file robot's planned walk (``biped gait file --out``).

``joints.png``: each leg joint's planned angle; ``zmp.png``: the planned ZMP and the
whole-body COM seen from above, over the footprints (3D) or against time with the support
interval (planar).
"""

from __future__ import annotations

from pathlib import Path

from biped.report.figures import figure_axes
from biped.report.walk_report import joint_grid, save_figure
from biped.robots.model_file.gait_plan import FileGaitPlan
from biped.robots.model_file.walk3d_plan import Walk3dPlan

__all__ = ["save_gait_plots"]


def save_gait_plots(gait: FileGaitPlan, folder: Path) -> list[Path]:
    """Write ``joints.png`` and ``zmp.png`` of a planned walk; returns the files written.

    Args:
        gait: The planned walk.
        folder: Destination folder (created if missing).
    """
    import matplotlib.patches as patches

    folder.mkdir(parents=True, exist_ok=True)
    t, joints = gait.t, gait.joints
    title = f"{gait.robot} planned joint angles"
    grid = joint_grid(t, joints.q, None, joints.joints, title)
    files = [save_figure(grid, folder / "joints.png")]
    plan = gait.plan
    if isinstance(plan, Walk3dPlan):
        figure, ax = figure_axes(figsize=(9.0, 3.5))
        steps = plan.footsteps
        for x, y in zip(steps.x_m, steps.y_m, strict=True):
            corner = (float(x) - steps.foot_length_m / 2, float(y) - steps.foot_width_m / 2)
            box = patches.Rectangle(
                corner, steps.foot_length_m, steps.foot_width_m, fill=False, color="0.5"
            )
            ax.add_patch(box)
        ax.plot(gait.zmp_m[:, 0], gait.zmp_m[:, 1], "k--", linewidth=0.8, label="planned ZMP")
        ax.plot(gait.com_m[:, 0], gait.com_m[:, 1], color="tab:blue", label="COM")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
    else:
        figure, ax = figure_axes(figsize=(8.0, 3.5))
        support = plan.zmp.support_m
        ax.fill_between(t, support[:, 0], support[:, 1], color="0.85", label="support")
        ax.plot(t, gait.zmp_m[:, 0], "k--", linewidth=0.8, label="planned ZMP")
        ax.plot(t, gait.com_m[:, 0], color="tab:blue", label="COM")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("x [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{gait.robot} planned ZMP and COM")
    files.append(save_figure(figure, folder / "zmp.png"))
    return files
