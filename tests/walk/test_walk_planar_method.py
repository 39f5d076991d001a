"""Seed 000's planar method's shared part (:mod:`biped.walk.planar`), on planar6's plan.

Closed forms where there are some (the base carries the robot's weight at rest; the foot
flat and down where its pitch is 0 and its ankle at ``l_an``), and the sparse feed-forward
against the dense one it stands for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from biped.errors import JointLimitError, UnreachableError, ValidationError
from biped.gait.planar_hip import PlanarZmp
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.hip_choice import free_coordinates, planned_zmp
from biped.robots.planar6.model import PLANAR6_FREE_BASE, planar6_mjcf, planar6_names
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.sim.walk_runner import IntervalSupport
from biped.walk.planar import (
    PlanarPlan,
    base_forces,
    contact_free,
    flat_feet,
    margin_or_nan,
    stance_feedforward,
)


@dataclass(frozen=True)
class Planned:
    robot: Planar6Params
    walk: Planar6Walk
    model: mujoco.MjModel
    zmp: PlanarZmp


@pytest.fixture(scope="module")
def planned() -> Planned:
    params = shipped_parameters()
    robot = Planar6Params.from_parameters(params)
    gait = Planar6GaitParams.from_parameters(params, steps=4, rate_hz=100.0)
    walk = plan_walk(robot, gait)
    model = mujoco.MjModel.from_xml_string(planar6_mjcf(params, free=True))
    return Planned(robot, walk, model, planned_zmp(walk, model))


def test_held_still_the_base_needs_the_robots_weight_and_no_push(planned: Planned) -> None:
    free = contact_free(planned.model)
    qpos = free_coordinates(planned.walk, free)[0][:1]  # the first pose, held still
    dofs = [free.jnt_dofadr[free.joint(j).id] for j in PLANAR6_FREE_BASE]
    still = np.zeros((1, free.nv))
    needed = base_forces(free, (qpos, still, still), dofs)
    weight_n = float(free.body_mass.sum()) * -float(free.opt.gravity[2])
    assert needed[0, 1] == pytest.approx(weight_n, rel=1e-9)
    assert abs(needed[0, 0]) < 1e-9 * weight_n


def test_a_foot_is_flat_where_its_pitch_is_zero_and_its_ankle_at_l_an(planned: Planned) -> None:
    pose, l_an = planned.walk.pattern.pose, planned.robot.l_an
    flat = flat_feet(planned.walk.pattern, l_an)
    assert flat.shape == (len(pose), 2)
    assert flat[0].all() and flat[-1].all()  # standing at both ends
    for side, (ankle, pitch) in enumerate(
        ((pose.right_ankle_xz, pose.right_foot_pitch), (pose.left_ankle_xz, pose.left_foot_pitch))
    ):
        expected = (np.abs(pitch) < 1e-9) & (np.abs(ankle[:, 1] - l_an) < 1e-9)
        np.testing.assert_array_equal(flat[:, side], expected)
    # Each foot leaves the floor in its swing: at each step's apex knot it is not flat.
    t = planned.walk.pattern.t
    for knots in planned.walk.pattern.foot_knots:
        apex = int(np.argmin(np.abs(t - knots.t_s[2])))
        assert not flat[apex, 0 if knots.foot == "right" else 1]


def test_the_sparse_feedforward_is_the_dense_one_at_its_samples_and_linear_between(
    planned: Planned,
) -> None:
    free = contact_free(planned.model, frictionless=True)
    assert free.dof_frictionloss.max() == 0.0 and free is not planned.model
    assert planned.model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_CONTACT) == 0
    rows = free_coordinates(planned.walk, free)
    feet = [free.body(f).id for f in planar6_names(True).feet]
    dofs = np.array([free.jnt_dofadr[free.joint(j).id] for j in JOINTS])
    args = (free, rows, feet, planned.walk.pattern, planned.zmp, dofs)
    dense = stance_feedforward(*args)
    sparse = stance_feedforward(*args, every=10)
    n = dense.shape[0]
    kept = np.append(np.arange(0, n, 10), n - 1)
    np.testing.assert_array_equal(sparse[kept], dense[kept])
    # Sample 15 is halfway between the kept 10 and 20.
    np.testing.assert_allclose(sparse[15], 0.5 * (dense[10] + dense[20]), rtol=1e-12, atol=1e-12)
    with pytest.raises(ValidationError, match="every"):
        stance_feedforward(*args, every=0)


def test_the_runners_record_is_the_plans(planned: Planned) -> None:
    walk, zmp = planned.walk, planned.zmp
    plan = PlanarPlan(
        gait=walk.pattern.gait,
        feet=planned.robot,
        pattern=walk.pattern,
        q=walk.joints.q,
        dq=walk.joints.dq,
        zmp=zmp,
        hip=None,
        trunk_height_m=walk.pattern.pose.hip_xz[:, 1],
        distance_m=walk.summary.distance_m,
        plan_wall_s=0.0,
    )
    record = plan.planned_walk()
    assert record.t is walk.pattern.t and record.q is walk.joints.q
    assert isinstance(record.support, IntervalSupport)
    np.testing.assert_array_equal(record.margin_m, zmp.margin_m)
    np.testing.assert_array_equal(record.feet_down, flat_feet(walk.pattern, planned.robot.l_an))
    knots = walk.pattern.foot_knots
    assert record.step_feet == tuple(k.foot for k in knots) == ("right", "left", "right", "left")
    assert record.step_starts_s == tuple(float(k.t_s[0]) for k in knots)
    assert record.step_ends_s == tuple(float(k.t_s[-1]) for k in knots)
    assert record.distance_m == pytest.approx(3 * walk.pattern.gait.step_length_m, rel=1e-12)


def test_a_gait_the_legs_cannot_follow_has_no_margin(planned: Planned) -> None:
    assert margin_or_nan(lambda: planned.zmp) == planned.zmp.min_margin_m

    def unreachable() -> PlanarZmp:
        raise UnreachableError(0.5, "right", 0.6, 0.5)

    def outside() -> PlanarZmp:
        raise JointLimitError("right_knee", 0.5, 2.0, -1.0, 1.0)

    assert math.isnan(margin_or_nan(unreachable)) and math.isnan(margin_or_nan(outside))
