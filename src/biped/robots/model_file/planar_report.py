"""What a planar model-file robot's walk report says of its plan (the planar method's view,
:func:`biped.report.planar_view.planar_walk_view`).

A planar model's feet walk in one plane: the view from above draws the right foot's
footprints below the left's, one sole width apart.
"""

from __future__ import annotations

from biped.report.free_walk_report import WalkView
from biped.report.planar_view import planar_walk_view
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
    lane = sole_width_m if sole_width_m > 0.0 else plan.feet.l_af
    thesis = float(result.details["planned_min_margin_m_thesis"])  # type: ignore[arg-type]
    return planar_walk_view(
        result,
        f"{result.robot} walking in the sagittal plane (seed 000's method)",
        (-lane, lane),
        sole_width_m,
        (
            ("method", "seed 000's: splines for the feet and the hip, analytic two-link IK"),
            ("controller", result.controller),
        ),
        thesis,
        (("planning time", f"{plan.plan_wall_s:.1f} s"),),
    )
