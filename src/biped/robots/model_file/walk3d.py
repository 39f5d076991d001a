"""A 3D model-file robot walking free on flat ground in MuJoCo: seed 001's chain, generalised.

The plan (:mod:`biped.robots.model_file.walk3d_plan`: footsteps, ZMP reference, 3D LIPM
preview COM, the model's own ZMP in a second stage, whole-body IK by ``mink``) gives the leg
joints' references; the robot file's joint PD drives (``[drive]`` kp, kd, bounded by each
torque motor's limit: :class:`biped.sim.torque_pd.TorquePD`) track them at the physics rate
on the walk model (:mod:`biped.robots.model_file.walk_model`, arms, waist and head held
rigid), through :class:`biped.sim.torque_plant.TorquePlant` in the episode loop of
:mod:`biped.sim.episode`. Nothing steers the trunk: it goes where the legs and the contacts
take it.

Controllers (:data:`CONTROLLERS`), each the PD plus a feed-forward torque
(:mod:`biped.robots.model_file.feedforward3d`):

- ``computed_torque`` (default): the inverse dynamics of the planned motion, the floor
  carrying the base through the planned stance soles;
- ``pd_ff``: the static torques of the planned posture alone;
- ``pd``: no feed-forward.

A fall (:class:`biped.sim.monitors.FallDetector`: the trunk ``[fall] pelvis_drop`` below its
planned height, tilted beyond ``trunk_tilt``, or anything but a sole on the floor) stops the
run; the result says when and why, and counts only the steps finished before it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from biped.control.stabilizer import StabilizerGains
from biped.errors import ValidationError
from biped.params import ParameterSet
from biped.robots.model_file.description import RobotDescription
from biped.robots.model_file.feedforward3d import (
    check_standing_torques,
    feedforward_torques,
    support_share,
)
from biped.robots.model_file.torque_budget import joint_torques, refuse_over_limit
from biped.robots.model_file.walk3d_plan import Walk3dGait, Walk3dPlan, plan_walk3d
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.episode_control import Controller, FeedForward
from biped.sim.measures import SaturationRule
from biped.sim.stabilizer import BalanceStabilizer
from biped.sim.torque_pd import TorquePD
from biped.sim.torque_plant import TorquePlant
from biped.sim.walk_result import WalkResult
from biped.sim.walk_runner import (
    FreeMounting,
    PlannedWalk,
    check_planned_margin,
    walk_free,
    zmp_steps,
)

__all__ = ["CONTROLLERS", "FileWalkResult", "run_walk3d", "stabilizer_gains"]

Array = NDArray[np.float64]

CONTROLLERS: tuple[str, ...] = ("computed_torque", "pd_ff", "pd")
"""Controllers of a 3D model-file robot's walk; the first is the default."""

FileWalkResult = WalkResult[Walk3dPlan]
"""A 3D model-file robot's walk: the one result record, its plan a :class:`Walk3dPlan`."""


def plan_details(plan: Walk3dPlan, stabilized: bool, sim_s: float) -> dict[str, object]:
    """The 3D method's own summary entries: the stabilizer, planning time and IK figures.

    Args:
        plan: The plan.
        stabilized: Whether the balance stabilizer ran.
        sim_s: The walk's simulated length in [s] (for the planning time's share).
    """
    return {
        "stabilizer": stabilized,
        "plan_wall_s": plan.plan_wall_s,
        "plan_time_share": plan.plan_wall_s / sim_s,
        "plan_cpu_s": plan.plan_cpu_s,
        "ik_samples": int(plan.ik_index.shape[0]),
        "ik_period_s": plan.gait.ik_period_s,
        "ik_ms_per_sample": 1000.0 * plan.ik_time_per_sample_s,
        "ik_max_position_residual_m": float(plan.ik.position_residual_m.max()),
        "ik_max_orientation_residual_rad": float(plan.ik.orientation_residual_rad.max()),
        "interpolation_error_m": plan.interpolation_error_m,
        "zmp_passes": plan.gait.zmp_passes,
        "max_model_zmp_error_m": float(np.abs(plan.model_zmp_m - plan.com.zmp).max()),
    }


def run_walk3d(
    desc: RobotDescription,
    walk: WalkModel,
    gait: Walk3dGait,
    params: ParameterSet,
    controller: str = CONTROLLERS[0],
    progress: Callable[[float], None] | None = None,
    min_planned_margin_m: float | None = 0.0,
    refuse_torque: bool = True,
) -> FileWalkResult:
    """Plan and simulate one walk (module notes).

    Args:
        desc: The robot file (its drives).
        walk: Its walk model.
        gait: What to plan.
        params: The robot's parameters (``[fall]``).
        controller: One of :data:`CONTROLLERS`.
        progress: Called now and then with the fraction simulated.
        min_planned_margin_m: Refuse a plan whose ZMP comes closer than this to the edge of
            its support polygon in [m] (no check when None).
        refuse_torque: Refuse a plan whose feed-forward torque (computed torque's, whatever
            the controller) exceeds a joint's limit in force.

    Raises:
        ValidationError: An unknown controller, or a gait period that is not the timestep.
        IKFailedError: A planned sample the legs cannot reach (sample, time, residual).
        DriveTooWeakError: A leg drive cannot hold the robot standing.
        InfeasiblePlanError: The plan's ZMP leaves its support (``min_planned_margin_m``).
        TorqueLimitError: The plan needs more torque of a joint than its limit
            (``refuse_torque``).
    """
    if controller not in CONTROLLERS:
        raise ValidationError("controller", controller, f"one of {list(CONTROLLERS)}")
    model = walk.model
    if abs(gait.dt_s - float(model.opt.timestep)) > 1e-12:
        raise ValidationError("dt_s", gait.dt_s, f"the physics timestep, {model.opt.timestep} s")
    joints = desc.joints
    plant = TorquePlant(model, joints, walk.names.actuators, gait.dt_s)
    plan = plan_walk3d(walk, gait)
    standing = check_standing_torques(
        walk, plan.qpos[0], joints, plant.dof_index, plant.torque_limit_nm
    )
    support, ends, feet, starts = zmp_steps(plan.footsteps, plan.reference)
    planned = PlannedWalk(
        t=plan.t,
        q=plan.joints.q,
        trunk_height_m=plan.trunk_height_m,
        zmp_m=plan.com.zmp,
        margin_m=plan.stability_margin_m,
        support=support,
        feet_down=plan.stance,
        step_ends_s=ends,
        step_feet=feet,
        step_starts_s=starts,
        distance_m=float(plan.qpos[-1, 0] - plan.qpos[0, 0]),
        com_m=plan.com.com,
    )
    check_planned_margin(desc.name, planned, min_planned_margin_m)
    n = plan.t.shape[0]
    # The plan's torques are computed torque's feed-forward: what the motors must give for
    # the planned motion, whichever controller then tracks it.
    needed = feedforward_torques(plan, walk, plant.dof_index)
    if refuse_torque:
        refuse_over_limit(desc.name, joint_torques(joints, needed, plant.torque_limit_nm))
    if controller == "pd":
        tau = np.zeros((n, len(joints)))
    elif controller == "pd_ff":
        static = _static_plan(plan)
        tau = feedforward_torques(static, walk, plant.dof_index)
    else:
        tau = needed
    plant.base_qpos = np.array(plan.qpos[0])
    kp = np.array([desc.drives[j].kp_nm_rad for j in joints])
    kd = np.array([desc.drives[j].kd_nms_rad for j in joints])
    pd = TorquePD(kp, kd, plant.torque_limit_nm, gait.dt_s, plan.joints.q, plan.joints.dq)
    fall = params.section("fall")
    control: Controller = FeedForward(pd, tau)
    gains = stabilizer_gains(params)
    if gains.enabled:
        control = BalanceStabilizer(
            control,
            model,
            plant.data,
            walk.names.trunk,
            walk.names.legs,
            walk.names.soles,
            walk.floor,
            plant.dof_index,
            kp,
            plan.com.com,
            support_share(plan),
            math.sqrt(plan.com.g / plan.com.z_c_m),
            gait.dt_s,
            gains,
        )
    names = walk.names
    mounting = FreeMounting.on_floor(names.trunk, names.feet, names.soles, walk.floor, fall)
    details = {
        **plan_details(plan, gains.enabled, float(plan.t[-1])),
        "standing_torque_nm": dict(zip(joints, standing.tolist(), strict=True)),
    }
    return walk_free(
        desc.name,
        controller,
        joints,
        plan,
        planned,
        plant,
        control,
        mounting,
        SaturationRule.of_torque_plant(plant),
        walk.xml,
        progress,
        details,
    )


def stabilizer_gains(params: ParameterSet) -> StabilizerGains:
    """The balance stabilizer's gains of a parameter set (off without a ``[stabilizer]``).

    Args:
        params: The robot's parameters.
    """
    if "stabilizer" not in params.sections:
        return StabilizerGains()
    return StabilizerGains.from_section(params.section("stabilizer"))


def _static_plan(plan: Walk3dPlan) -> Walk3dPlan:
    """The plan with its rates and accelerations zeroed (the static torques of its poses)."""
    return replace(plan, qvel=np.zeros_like(plan.qvel), qacc=np.zeros_like(plan.qacc))
