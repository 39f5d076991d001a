"""What a planar walk's report says of its plan, for every robot walked by seed 000's method
(the one writer is :func:`biped.report.free_walk_report.write_free_walk_report`).

The plan is the planar method's one record (:class:`biped.walk.planar.PlanarPlan`): the view
from above draws each foot's planned footprints in its own lane, the ZMP plot shades the
planned support interval, and the page gives the hip placement (x_sd, x_ed) and, where the
hip was chosen, the least margin the thesis' placement would have had. A robot gives only
its title, its lanes and the rows that are its own.
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np

from biped.report.free_walk_report import WalkView
from biped.report.walk_plots import sagittal_footprints_m
from biped.report.walk_words import length_mm
from biped.sim.walk_result import WalkResult
from biped.walk.planar import PlanarPlan

__all__ = ["HIP_ROW", "THESIS_ROW", "planar_walk_view"]

HIP_ROW = "hip placement x_sd / step, x_ed / step"
"""The page's row of the hip placement."""

THESIS_ROW = "least stability margin of the plan with the thesis' hip placement"
"""The page's row of the thesis' hip placement's margin."""

Plan = TypeVar("Plan", bound=PlanarPlan)


def planar_walk_view(
    result: WalkResult[Plan],
    title: str,
    lanes_m: tuple[float, float],
    sole_width_m: float,
    rows_before: tuple[tuple[str, str], ...],
    thesis_margin_m: float | None = None,
    rows_after: tuple[tuple[str, str], ...] = (),
) -> WalkView:
    """The page's title, the footprints, the support interval and the hip placement.

    Args:
        result: The walk.
        title: The page's title.
        lanes_m: y of the right and the left foot's footprints in [m].
        sole_width_m: Width of a sole in [m]; the footprints are drawn as lines when 0.
        rows_before: The robot's rows before the hip placement (method, controller, drive).
        thesis_margin_m: The plan's least margin with the thesis' hip placement in [m], said
            after the shared figures when given.
        rows_after: The robot's rows after that one.
    """
    plan = result.plan
    pose = plan.pattern.pose
    ankles = np.column_stack([pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0]])
    feet = plan.feet
    prints, labels = sagittal_footprints_m(
        plan.zmp.feet_down, ankles, feet.l_ab, feet.l_af, lanes_m, sole_width_m
    )
    gait = plan.gait
    hip = (HIP_ROW, f"{gait.x_sd_ratio:.2f}, {gait.x_ed_ratio:.2f}")
    after = rows_after
    if thesis_margin_m is not None:
        after = ((THESIS_ROW, length_mm(thesis_margin_m)), *rows_after)
    idx = np.round(result.t * gait.rate_hz).astype(int)
    return WalkView(
        title=title,
        footprints=prints,
        labels=labels,
        rows_before=(*rows_before, hip),
        rows_after=after,
        support_m=plan.zmp.support_m[idx],
    )
