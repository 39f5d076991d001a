"""What a free spatial10 walk's report says of its plan (the one writer is
:func:`biped.report.free_walk_report.write_free_walk_report`)."""

from __future__ import annotations

from biped.report.free_walk_report import WalkView, zmp_footprints
from biped.robots.spatial10.free_walk import FreeWalkResult

__all__ = ["free_walk_view"]


def free_walk_view(result: FreeWalkResult) -> WalkView:
    """The page's title, the planned footprints and the controller's row.

    Args:
        result: The walk.
    """
    prints, labels = zmp_footprints(result.plan.footsteps)
    return WalkView(
        title=f"spatial10 walking free on flat ground ({result.controller})",
        footprints=prints,
        labels=labels,
        rows_before=(("controller", result.controller),),
    )
