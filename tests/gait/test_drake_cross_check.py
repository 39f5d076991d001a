"""Our COM pattern against an independent LIPM planner: Drake's ``ZmpPlanner`` (optional).

Drake plans the COM by continuous-time LQR on the same ZMP model with the whole future
reference known; its cost weights the ZMP error and the COM acceleration, ours the ZMP error
and the jerk increment, so the two agree only as far as both track the reference closely.
Skipped where pydrake is not installed (``make test EXTRAS=dev,drake`` installs it).
"""

from __future__ import annotations

import numpy as np
import pytest

from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.gait import Spatial10GaitParams, Spatial10Walk, plan_walk

trajectories = pytest.importorskip("pydrake.trajectories")
planning = pytest.importorskip("pydrake.planning")

ROBOT = Spatial10Params.load()


def drake_com(walk: Spatial10Walk, r_weight: float) -> np.ndarray:
    """Drake's COM (x, y) on the footsteps and ZMP knots of ``walk``, at its sample times."""
    reference = walk.reference
    zmp = trajectories.PiecewisePolynomial.FirstOrderHold(
        reference.knot_times_s, reference.knots_m.T
    )
    planner = planning.ZmpPlanner()
    start = np.array([*reference.knots_m[0], 0.0, 0.0])
    planner.Plan(zmp, start, ROBOT.z_cd_m, walk.gait.g, np.eye(2), r_weight * np.eye(2))
    return np.asarray(planner.get_nominal_com().vector_values(reference.t)).T


def test_table_4_1_walk_agrees_with_drake_within_5_mm() -> None:
    walk = plan_walk(ROBOT, Spatial10GaitParams.load(steps=4))
    error = np.abs(drake_com(walk, r_weight=0.1) - walk.com.com)
    assert error.max() < 5e-3  # measured 3.6 mm with both planners on their default weights


def test_brisk_walk_agrees_with_drake_within_2_mm_when_both_track_tightly() -> None:
    gait = Spatial10GaitParams.load(steps=6, step_period_s=1.0, double_support_s=0.3)
    walk = plan_walk(ROBOT, gait.with_options(q_e=1.0, r=1e-6))
    error = np.abs(drake_com(walk, r_weight=1e-4) - walk.com.com)
    assert error.max() < 2e-3  # measured 0.9 mm
