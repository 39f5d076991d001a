"""What a 3D model-file robot's walk report says of its plan (the one writer is
:func:`biped.report.free_walk_report.write_free_walk_report`)."""

from __future__ import annotations

import math

from biped.report.free_walk_report import WalkView, zmp_footprints
from biped.robots.model_file.walk3d import FileWalkResult

__all__ = ["walk3d_view"]


def walk3d_view(result: FileWalkResult) -> WalkView:
    """The page's title, the planned footprints, the controller and the planning time.

    Args:
        result: The walk.
    """
    prints, labels = zmp_footprints(result.plan.footsteps)
    wall_s = result.plan.plan_wall_s
    share = float(result.details["plan_time_share"])  # type: ignore[arg-type]
    planning = (
        f"{wall_s:.1f} s ({share:.2f} s per simulated second)"
        if math.isfinite(share)
        else f"{wall_s:.1f} s"
    )
    return WalkView(
        title=f"{result.robot} walking free on flat ground ({result.controller})",
        footprints=prints,
        labels=labels,
        rows_before=(("controller", result.controller),),
        rows_after=(("planning time", planning),),
    )
