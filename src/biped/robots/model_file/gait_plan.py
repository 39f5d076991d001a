"""A model-file robot's walk planned but not simulated (``biped gait file``).

The plan is the one ``biped walk`` would simulate: a 3D robot file's by seed 001's method
(:func:`biped.robots.model_file.walk3d_plan.plan_walk3d`, on the walk model of
:meth:`FileWalk.walk_model <biped.robots.model_file.walk3d_experiment.FileWalk.walk_model>`),
a planar one's by seed 000's (:func:`biped.robots.model_file.planar_plan.plan_planar`, the
hip's x_sd, x_ed chosen for ZMP margin as ``biped walk`` chooses them). Besides the plan's own
arrays this gives, from the model's kinematics on every sample, the whole-body centre of mass
and the legs' reach: each leg's largest hip-to-ankle distance (first to last leg joint's
anchor) over that distance at the model's reference pose (its legs straight in both example
robot files), so 1 is a leg stretched as far as at the reference. And each leg joint's
feed-forward torques, as the walk computes them
(:func:`biped.robots.model_file.plan_torques.plan_torques_nm`), their peak against the
joint's limit in force (the robot file's ``[drive]`` ``torque_limit``, else the model's
effort).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.gait.trajectory import JointTrajectory
from biped.params import ParameterSet
from biped.robots.model_file.file_robot import FileRobot
from biped.robots.model_file.plan_torques import plan_torques_nm
from biped.robots.model_file.planar_experiment import PlanarFileWalk
from biped.robots.model_file.planar_plan import PlanarFilePlan, plan_planar
from biped.robots.model_file.torque_budget import JointTorque, joint_torques
from biped.robots.model_file.walk3d_experiment import FileWalk
from biped.robots.model_file.walk3d_plan import Walk3dPlan, plan_walk3d
from biped.robots.model_file.walk_model import WalkModel

__all__ = ["FileGaitPlan", "plan_file_gait"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FileGaitPlan:
    """A model-file robot's planned walk, with what ``biped gait file`` writes of it.

    Attributes:
        robot: The robot's name.
        plan: The planner's own result.
        joints: The leg joints' planned angles [rad], rates [rad/s], accelerations.
        com_m: Planned whole-body centre of mass in [m], shape (n, 3), from the model's
            kinematics on every sample.
        zmp_m: The plan's ZMP in [m], shape (n, 2) (planar: y is the COM's, constant).
        margin_m: Signed distance of the plan's ZMP to its support in [m], shape (n,).
        reach_ratio: Each leg's largest hip-to-ankle distance over its reference one
            (module notes), right then left.
        torques_nm: The plan's feed-forward joint torques in [N·m], shape (n, k), the
            joints of ``joints``.
        torques: Each joint's peak torque against its limit in force.
    """

    robot: str
    plan: Walk3dPlan | PlanarFilePlan
    joints: JointTrajectory
    com_m: Array
    zmp_m: Array
    margin_m: Array
    reach_ratio: tuple[float, float]
    torques_nm: Array
    torques: tuple[JointTorque, ...]

    @property
    def t(self) -> Array:
        """Sample times in [s], shape (n,)."""
        return self.joints.t

    def summary(self) -> dict[str, Any]:
        """A JSON-ready mapping of what was planned and what it cost."""
        plan, joints = self.plan, self.joints
        common: dict[str, Any] = {
            "robot": self.robot,
            "samples": int(self.t.shape[0]),
            "duration_s": float(self.t[-1]),
            "plan_wall_s": plan.plan_wall_s,
            "min_planned_margin_m": float(self.margin_m.min()),
            "reach_ratio": list(self.reach_ratio),
            "distance_m": float(self.com_m[-1, 0] - self.com_m[0, 0]),
        }
        if isinstance(plan, Walk3dPlan):
            gait = plan.gait
            own: dict[str, Any] = {
                "method": "seed 001: ZMP preview COM, whole-body IK (mink)",
                "planar": False,
                "steps": gait.steps,
                "step_length_m": gait.step_length_m,
                "step_period_s": gait.step_period_s,
                "double_support_s": gait.double_support_s,
                "com_height_m": gait.com_height_m,
                "foot_lift_m": gait.foot_lift_m,
                "zmp_passes": gait.zmp_passes,
                "plan_cpu_s": plan.plan_cpu_s,
                "ik_samples": int(plan.ik_index.shape[0]),
                "ik_period_s": gait.ik_period_s,
                "ik_ms_per_sample": 1000.0 * plan.ik_time_per_sample_s,
                "ik_max_position_residual_m": float(plan.ik.position_residual_m.max()),
                "ik_max_orientation_residual_rad": float(plan.ik.orientation_residual_rad.max()),
                "interpolation_error_m": plan.interpolation_error_m,
                "max_model_zmp_error_m": float(np.abs(plan.model_zmp_m - plan.com.zmp).max()),
            }
        else:
            pgait, legs = plan.gait, plan.legs
            own = {
                "method": "seed 000: splines for feet and hip, analytic 2-link IK",
                "planar": True,
                "steps": pgait.steps,
                "step_length_m": pgait.step_length_m,
                "step_period_s": pgait.period_s,
                "double_support_s": pgait.double_support_ratio * pgait.period_s,
                "hip_height_m": pgait.hip_height_m,
                "trunk_pitch_deg": math.degrees(pgait.trunk_pitch_rad),
                "x_sd_ratio": pgait.x_sd_ratio,
                "x_ed_ratio": pgait.x_ed_ratio,
                "hip_search_gaits": plan.hip.evaluations if plan.hip is not None else 0,
                "thigh_m": list(legs.thigh_m),
                "shank_m": list(legs.shank_m),
            }
        per_joint = {
            name: {
                "min_deg": math.degrees(float(joints.q[:, j].min())),
                "max_deg": math.degrees(float(joints.q[:, j].max())),
                "max_speed_deg_s": math.degrees(float(np.abs(joints.dq[:, j]).max())),
                "peak_torque_nm": need.peak_nm,
                # No limit in force (a model without effort, a file without torque_limit).
                "torque_limit_nm": need.limit_nm if math.isfinite(need.limit_nm) else None,
                "torque_ratio": need.ratio,
            }
            for j, (name, need) in enumerate(zip(joints.joints, self.torques, strict=True))
        }
        return {**common, **own, "joints": per_joint}


def _kinematics(walk: WalkModel, qpos: Array) -> tuple[Array, tuple[float, float]]:
    """Whole-body COM on every sample [m], and each leg's reach ratio (module notes)."""
    model = walk.model
    data = mujoco.MjData(model)
    ends = [(int(model.joint(leg[0]).id), int(model.joint(leg[-1]).id)) for leg in walk.names.legs]

    def spans() -> Array:
        return np.array([np.linalg.norm(data.xanchor[a] - data.xanchor[b]) for a, b in ends])

    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    reference = spans()
    n = qpos.shape[0]
    com = np.empty((n, 3))
    longest = np.zeros(len(ends))
    for k in range(n):
        data.qpos[:] = qpos[k]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        com[k] = data.subtree_com[0]
        longest = np.maximum(longest, spans())
    ratio = longest / reference
    return com, (float(ratio[0]), float(ratio[1]))


def plan_file_gait(
    robot: FileRobot, params: ParameterSet, given: Mapping[str, object]
) -> FileGaitPlan:
    """Plan a model-file robot's free walk as ``biped walk`` would, without simulating it.

    Args:
        robot: The robot (from :func:`biped.robots.registry.load_file`).
        params: Its parameters (``[walk]``, ``[simulation]``, any overrides).
        given: The walk's options given (``steps``, ``step_length_m``, ``step_period_s``,
            ``double_support_s``), as :class:`FileWalkOptions
            <biped.robots.model_file.walk3d_experiment.FileWalkOptions>` takes them.

    Raises:
        ValidationError: A bad option, or a step the legs cannot reach.
        IKFailedError: A 3D sample the legs cannot reach.
        UnreachableError: A planar hip too high for the legs.
        JointLimitError: A planned angle out of a joint's range.
    """
    experiment = robot.walk_experiments()["free"]
    if isinstance(experiment, PlanarFileWalk):
        options = experiment.options(given)
        walk, legs = experiment.walk_model(params)
        planar = plan_planar(walk.model, legs, options.gait(params, legs))
        joints = JointTrajectory(
            planar.t, planar.rows.q, planar.rows.dq, planar.rows.ddq, legs.joints
        )
        com, reach = _kinematics(walk, planar.rows.qpos)
        zmp = np.column_stack([planar.zmp.zmp_x_m, com[:, 1]])
        torques, limits = plan_torques_nm(walk, legs.joints, planar)
        return FileGaitPlan(
            robot.name,
            planar,
            joints,
            com,
            zmp,
            planar.zmp.margin_m,
            reach,
            torques,
            joint_torques(joints.joints, torques, limits),
        )
    if not isinstance(experiment, FileWalk):  # pragma: no cover - a FileRobot has one of two
        raise TypeError(f"no plan for {type(experiment).__name__}")
    options3d = experiment.options(given)
    walk = experiment.walk_model(params)
    spatial = plan_walk3d(walk, options3d.gait(params))
    com, reach = _kinematics(walk, spatial.qpos)
    torques3d, limits3d = plan_torques_nm(walk, spatial.joints.joints, spatial)
    return FileGaitPlan(
        robot.name,
        spatial,
        spatial.joints,
        com,
        spatial.com.zmp,
        spatial.stability_margin_m,
        reach,
        torques3d,
        joint_torques(spatial.joints.joints, torques3d, limits3d),
    )
