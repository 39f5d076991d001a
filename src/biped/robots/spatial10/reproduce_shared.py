"""What several of spatial10's reproduction rows compute once per report run and share.

Its own module so that the row modules (:mod:`biped.robots.spatial10.reproduce`,
``reproduce_joint``, ``reproduce_pid``, ``reproduce_zigzag``) all import it and none of
them imports another back.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from biped.report.reproduce import ReproduceContext
from biped.robots.spatial10.params import Spatial10Params, shipped_parameters

if TYPE_CHECKING:
    from biped.actuation.study import StudyResult
    from biped.robots.spatial10.gait import Spatial10Walk

__all__ = ["motor_study", "walk_plan"]


def walk_plan(context: ReproduceContext) -> Spatial10Walk:
    """§4.3's walk (Table 4.1's robot) planned once for the rows of a report run.

    Args:
        context: The report run (its shared results).
    """
    from biped.robots.spatial10.gait import Spatial10Walk, plan_walk
    from biped.robots.spatial10.gaits import table_4_1_gait

    def plan() -> Spatial10Walk:
        params = shipped_parameters()
        return plan_walk(Spatial10Params.from_parameters(params), table_4_1_gait(params=params))

    walk = context.shared("s001.walk_plan", plan)
    if not isinstance(walk, Spatial10Walk):
        raise TypeError("the shared plan is not a Spatial10Walk")
    return walk


def motor_study(context: ReproduceContext) -> StudyResult:
    """The single-joint study at the project's settings, shared by the rows of a report run.

    Args:
        context: The report run (its shared results).
    """
    from biped.actuation.study import StudyResult, run_study

    result = context.shared("s001.motor_study", run_study)
    if not isinstance(result, StudyResult):
        raise TypeError("the shared motor study is not a StudyResult")
    return result
