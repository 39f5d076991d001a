"""What a free planar6 walk's report says of its plan (the planar method's view,
:func:`biped.report.planar_view.planar_walk_view`).

planar6 walks in the sagittal plane: the view from above draws each sole at its leg's side,
``l3 / 2`` from the middle.
"""

from __future__ import annotations

from biped.report.free_walk_report import WalkView
from biped.report.planar_view import planar_walk_view
from biped.robots.planar6.free_walk import Planar6FreeResult

__all__ = ["free_walk_view"]


def free_walk_view(result: Planar6FreeResult, foot_width_m: float) -> WalkView:
    """The page's title, the footprints, the drive and the hip placement (the thesis'
    placement's margin when the plan's hip was chosen).

    Args:
        result: The walk.
        foot_width_m: Width of a sole in [m] for the view from above (``[body]
            foot_width``); the footprints are drawn as lines when 0.
    """
    half = result.plan.walk.robot.l3 / 2.0
    hip = result.plan.hip
    return planar_walk_view(
        result,
        "planar6 walking free in the sagittal plane",
        (-half, half),
        foot_width_m,
        (
            ("controller", "computed-torque feed-forward and a voltage PD"),
            ("drive", str(result.details["drive"])),
        ),
        hip.thesis_min_margin_m if hip is not None else None,
    )
