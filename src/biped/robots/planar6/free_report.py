"""What a free planar6 walk's report says of its plan (the one writer is
:func:`biped.report.free_walk_report.write_free_walk_report`).

planar6 walks in the sagittal plane: the view from above draws each sole at its leg's side,
``l3 / 2`` from the middle.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from biped.report.free_walk_report import WalkView
from biped.report.walk_plots import sagittal_footprints_m
from biped.report.walk_words import length_mm
from biped.robots.planar6.free_walk import Planar6FreeResult

__all__ = ["footprints_m", "free_walk_view"]

Array = NDArray[np.float64]


def footprints_m(result: Planar6FreeResult, foot_width_m: float) -> tuple[list[Array], list[str]]:
    """The planned footprints seen from above, and their labels
    (:func:`~biped.report.walk_plots.sagittal_footprints_m`): each sole at its leg's side,
    ``l3 / 2`` from the middle.

    Args:
        result: The walk.
        foot_width_m: Width of a sole in [m] (``[body] foot_width``).
    """
    walk = result.plan.walk
    pose = walk.pattern.pose
    ankles = np.column_stack([pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0]])
    half = walk.robot.l3 / 2.0
    return sagittal_footprints_m(
        result.plan.zmp.feet_down,
        ankles,
        walk.robot.l_ab,
        walk.robot.l_af,
        (-half, half),
        foot_width_m,
    )


def free_walk_view(
    result: Planar6FreeResult, extra: Mapping[str, object], foot_width_m: float
) -> WalkView:
    """The page's title, the footprints, the drive and the hip placement.

    Args:
        result: The walk.
        extra: The hip choice's figures (``planned_min_margin_m_thesis``, when chosen).
        foot_width_m: Width of a sole in [m] for the view from above (``[body]
            foot_width``); the footprints are drawn as lines when 0.
    """
    prints, labels = footprints_m(result, foot_width_m)
    gait = result.plan.walk.pattern.gait
    after: tuple[tuple[str, str], ...] = ()
    thesis = extra.get("planned_min_margin_m_thesis")
    if isinstance(thesis, float):
        words = "least stability margin of the plan with the thesis' hip placement"
        after = ((words, length_mm(thesis)),)
    step_s = float(result.plan.walk.joints.t[1])
    idx = np.round(result.t / step_s).astype(int)
    return WalkView(
        title="planar6 walking free in the sagittal plane",
        footprints=prints,
        labels=labels,
        rows_before=(
            ("controller", "computed-torque feed-forward and a voltage PD"),
            ("drive", str(result.details["drive"])),
            (
                "hip placement x_sd / step, x_ed / step",
                f"{gait.x_sd_ratio:.2f}, {gait.x_ed_ratio:.2f}",
            ),
        ),
        rows_after=after,
        support_m=result.plan.zmp.support_m[idx],
    )
