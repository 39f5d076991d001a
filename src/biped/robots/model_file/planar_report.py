"""What a planar model-file robot's walk report says of its plan (the one writer is
:func:`biped.report.free_walk_report.write_free_walk_report`).

A planar model's feet walk in one plane: the view from above draws the right foot's
footprints below the left's, one sole width apart.
"""

from __future__ import annotations

import numpy as np

from biped.report.free_walk_report import WalkView
from biped.report.walk_plots import sagittal_footprints_m
from biped.report.walk_words import length_mm
from biped.robots.model_file.planar_walk import PlanarFileWalkResult

__all__ = ["planar_view"]


def planar_view(result: PlanarFileWalkResult, sole_width_m: float = 0.0) -> WalkView:
    """The page's title, the footprints, the method, the hip placement and planning time.

    Args:
        result: The walk.
        sole_width_m: Width of a sole in [m] for the view from above (the robot file's
            foot box); the footprints are drawn as lines when 0.
    """
    plan = result.plan
    pose = plan.pattern.pose
    ankles = np.column_stack([pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0]])
    feet = plan.legs.feet
    lane = sole_width_m if sole_width_m > 0.0 else feet.l_af
    prints, labels = sagittal_footprints_m(
        plan.zmp.feet_down, ankles, feet.l_ab, feet.l_af, (-lane, lane), sole_width_m
    )
    gait = plan.gait
    idx = np.round(result.t * gait.rate_hz).astype(int)
    thesis = float(result.details["planned_min_margin_m_thesis"])  # type: ignore[arg-type]
    return WalkView(
        title=f"{result.robot} walking in the sagittal plane (seed 000's method)",
        footprints=prints,
        labels=labels,
        rows_before=(
            ("method", "seed 000's: splines for the feet and the hip, analytic two-link IK"),
            ("controller", result.controller),
            (
                "hip placement x_sd / step, x_ed / step",
                f"{gait.x_sd_ratio:.2f}, {gait.x_ed_ratio:.2f}",
            ),
        ),
        rows_after=(
            (
                "least stability margin of the plan with the thesis' hip placement",
                length_mm(thesis),
            ),
            ("planning time", f"{plan.plan_wall_s:.1f} s"),
        ),
        support_m=plan.zmp.support_m[idx],
    )
