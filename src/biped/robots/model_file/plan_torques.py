"""The feed-forward joint torques of a robot file's planned walk, as the walk computes them.

Shared by ``biped gait file`` (:mod:`biped.robots.model_file.gait_plan`, which reports each
joint's peak against its limit) and ``biped robot check``
(:mod:`biped.robots.model_file.check`). The torques are those of the walk's default
controller, computed torque: the inverse dynamics of the planned motion with the trunk
carried by the planned stance soles (:func:`biped.robots.model_file.feedforward3d.
feedforward_torques` for a 3D robot, :func:`biped.walk.planar.stance_feedforward` for a
planar one), every ``FF_PERIOD`` samples and linear between, as the walk's.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.robots.model_file.feedforward3d import feedforward_torques
from biped.robots.model_file.planar_plan import PlanarFilePlan
from biped.robots.model_file.planar_walk import FF_PERIOD
from biped.robots.model_file.walk3d_plan import Walk3dPlan
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.torque_plant import TorquePlant
from biped.walk.planar import contact_free, stance_feedforward

__all__ = ["limits_nm", "plan_torques_nm"]

Array = NDArray[np.float64]


def limits_nm(walk: WalkModel, joints: tuple[str, ...]) -> Array:
    """Each joint's torque limit in force [N·m], as the walk's plant clamps its motors.

    The loader sets a joint's actuator force range to the robot file's ``[drive]``
    ``torque_limit``, else leaves the model's effort (:mod:`biped.robots.model_file.model`);
    the plant takes the tightest bound MuJoCo enforces (inf where none is).

    Args:
        walk: The robot's walk model.
        joints: The leg joints.
    """
    model = walk.model
    limit: Array = TorquePlant(
        model, joints, walk.names.actuators, float(model.opt.timestep)
    ).torque_limit_nm
    return limit


def _dofs(model: mujoco.MjModel, joints: tuple[str, ...]) -> NDArray[np.intp]:
    return np.array([model.jnt_dofadr[model.joint(j).id] for j in joints], dtype=np.intp)


def plan_torques_nm(
    walk: WalkModel, joints: tuple[str, ...], plan: Walk3dPlan | PlanarFilePlan
) -> tuple[Array, Array]:
    """The feed-forward joint torques of a planned walk, as the walk computes them.

    Args:
        walk: The walk model the plan was made on.
        joints: The leg joints, right then left.
        plan: The planner's result (:func:`biped.robots.model_file.walk3d_plan.plan_walk3d`
            or :func:`biped.robots.model_file.planar_plan.plan_planar`).

    Returns:
        Torques in [N·m], shape (n, k), a column per joint, and each one's limit in force in
        [N·m], shape (k,) (:func:`limits_nm`).
    """
    if isinstance(plan, Walk3dPlan):
        torques: Array = feedforward_torques(plan, walk, _dofs(walk.model, joints))
        return torques, limits_nm(walk, joints)
    free = contact_free(walk.model)
    rows = plan.rows
    planar: Array = stance_feedforward(
        free,
        (rows.qpos, rows.qvel, rows.qacc),
        [int(free.body(f).id) for f in walk.names.feet],
        plan.pattern,
        plan.zmp,
        _dofs(free, joints),
        FF_PERIOD,
    )
    return planar, limits_nm(walk, joints)
