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
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from biped.control.stabilizer import StabilizerGains
from biped.errors import InfeasiblePlanError, ValidationError
from biped.params import ParameterSet
from biped.robots.model_file.description import RobotDescription
from biped.robots.model_file.feedforward3d import (
    check_standing_torques,
    feedforward_torques,
    support_share,
)
from biped.robots.model_file.walk3d_plan import Walk3dGait, Walk3dPlan, plan_walk3d
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.episode import Episode, run_episode
from biped.sim.episode_control import Controller, FeedForward
from biped.sim.free_walk_metrics import LOG_PERIOD_S, FreeWalkMetrics, step_at_fall
from biped.sim.measures import foot_slip_m, margin_in_planned_polygons
from biped.sim.monitors import BodyLog, FallDetector, SoleContactLog
from biped.sim.stabilizer import BalanceStabilizer
from biped.sim.torque_pd import TorquePD
from biped.sim.torque_plant import TorquePlant

__all__ = ["CONTROLLERS", "FileWalkResult", "run_walk3d", "stabilizer_gains"]

Array = NDArray[np.float64]

CONTROLLERS: tuple[str, ...] = ("computed_torque", "pd_ff", "pd")
"""Controllers of a 3D model-file robot's walk; the first is the default."""

_OTHER = {"right": "left", "left": "right"}

SATURATION_SHARE = 1.0 - 1e-3
"""A torque within 0.1 % of its limit counts as saturated."""


@dataclass(frozen=True)
class FileWalkResult(FreeWalkMetrics):
    """One free walk of a 3D model-file robot, logged every ``LOG_PERIOD_S``.

    Attributes:
        robot: The robot's name.
        joints: The driven joints (the logged columns), right leg hip to ankle, then left.
        controller: Controller name.
        plan: The planned walk.
        standing_torque_nm: Static torques of the standing pose in [N·m], shape (k,).
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, k).
        q: Joint angles in [rad], shape (m, k).
        com_m: Whole-body COM of the model in [m], shape (m, 3).
        com_plan_m: Planned COM (x, y) in [m], shape (m, 2).
        zmp_m: Measured ZMP (centre of pressure) in [m], shape (m, 2); NaN in the air.
        zmp_plan_m: The pattern's ZMP in [m], shape (m, 2).
        margin_m: Margin of the measured ZMP in the planned support polygon in [m], (m,).
        margin_plan_m: Margin of the planned ZMP in its support polygon in [m], (m,).
        support_margin_m: Margin of the measured ZMP in the actual contact polygon [m], (m,).
        feet_m: Right and left foot body positions in [m], shape (m, 2, 3).
        bodies_m: Every body's position in [m], shape (m, nbody, 3).
        torque_nm: Joint torques applied in [N·m], shape (m, k): the commands, within each
            joint's limit in force (:class:`biped.sim.torque_plant.TorquePlant`).
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        stabilized: Whether the balance stabilizer ran (:mod:`biped.sim.stabilizer`).
        steps_planned: Swings in the plan.
        steps_completed: Swings finished (before a fall).
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        slip_m: Largest horizontal drift of a sole while planned down in [m].
        sinking_m: Deepest penetration of a sole into the floor in [m].
        saturated_pct: Share of the periods each joint's torque was at its limit in [%], (k,).
        qpos: The full ``qpos`` at the log times (for the video), shape (m, nq); None when
            not kept.
        mjcf: The MJCF text of the model (for the video); empty when not kept.
        step_feet: The foot each planned step moves (``"right"``, ``"left"``), in order.
    """

    joint_names: ClassVar[tuple[str, ...]] = ()

    robot: str
    joints: tuple[str, ...]
    controller: str
    plan: Walk3dPlan
    standing_torque_nm: Array
    t: Array
    q_ref: Array
    q: Array
    com_m: Array
    com_plan_m: Array
    zmp_m: Array
    zmp_plan_m: Array
    margin_m: Array
    margin_plan_m: Array
    support_margin_m: Array
    feet_m: Array
    bodies_m: Array
    torque_nm: Array
    fell: bool
    fall_time_s: float | None
    fall_reason: str
    stabilized: bool
    steps_planned: int
    steps_completed: int
    sim_time_s: float
    wall_s: float
    slip_m: float
    sinking_m: float
    saturated_pct: Array
    qpos: Array | None = None
    mjcf: str = ""
    step_feet: tuple[str, ...] = ()

    @property
    def most_saturated_joint(self) -> str:
        """The joint most often at its limit."""
        return self.joints[int(np.argmax(self.saturated_pct))]

    def step_at_fall(self) -> tuple[int, str] | None:
        """The step under way when the robot fell (1-based) and the foot it moves; None
        when it did not fall."""
        return step_at_fall(self.fell, self.steps_completed, self.step_feet)

    def _step_entries(self) -> dict[str, object]:
        """Summary entries of the step under way at a fall and its foot (None without)."""
        at_fall = self.step_at_fall()
        return {
            "fall_step": at_fall[0] if at_fall else None,
            "fall_foot": at_fall[1] if at_fall else None,
        }

    @property
    def zmp_error_m(self) -> Array:
        """Distance of the measured ZMP from the pattern's in x-y in [m], shape (m,)."""
        error: Array = np.linalg.norm(self.zmp_m - self.zmp_plan_m, axis=1)
        return error

    @property
    def trunk_x_m(self) -> Array:
        """The trunk's x (its free joint's, the first of ``qpos``, as in
        :attr:`Walk3dPlan.trunk_height_m`) at the log times in [m], shape (m,); NaN when
        ``qpos`` was not kept."""
        if self.qpos is None:
            return np.full(self.t.shape, np.nan)
        x: Array = self.qpos[:, 0]
        return x

    @property
    def planned_distance_m(self) -> float:
        """How far the plan takes the trunk forward in [m]."""
        return float(self.plan.qpos[-1, 0] - self.plan.qpos[0, 0])

    @property
    def com_error_m(self) -> Array:
        """Horizontal COM tracking error in [m], shape (m,)."""
        error: Array = np.linalg.norm(self.com_m[:, :2] - self.com_plan_m, axis=1)
        return error

    @property
    def plan_time_share(self) -> float:
        """Wall-clock time of the planning over the walk's simulated length."""
        return self.plan.plan_wall_s / float(self.plan.t[-1])

    def summary(self) -> dict[str, object]:
        """A JSON-ready mapping of the figures of merit (after the first ``SETTLE_S``)."""
        plan = self.plan
        return {
            "robot": self.robot,
            "controller": self.controller,
            "stabilizer": self.stabilized,
            **self._fall_entries(),
            **self._step_entries(),
            **self._distance_entries(),
            **self._tracking_entries(),
            "min_planned_margin_m": float(self.margin_plan_m.min()),
            "com_max_error_m": float(np.nanmax(self.com_error_m)),
            "foot_slip_m": self.slip_m,
            "sinking_m": self.sinking_m,
            "plan_wall_s": plan.plan_wall_s,
            "plan_time_share": self.plan_time_share,
            "plan_cpu_s": plan.plan_cpu_s,
            "ik_samples": int(plan.ik_index.shape[0]),
            "ik_period_s": plan.gait.ik_period_s,
            "ik_ms_per_sample": 1000.0 * plan.ik_time_per_sample_s,
            "ik_max_position_residual_m": float(plan.ik.position_residual_m.max()),
            "ik_max_orientation_residual_rad": float(plan.ik.orientation_residual_rad.max()),
            "interpolation_error_m": plan.interpolation_error_m,
            "zmp_passes": plan.gait.zmp_passes,
            "max_model_zmp_error_m": float(np.abs(plan.model_zmp_m - plan.com.zmp).max()),
            "most_saturated_joint": self.most_saturated_joint,
            "saturated_pct": dict(zip(self.joints, self.saturated_pct.tolist(), strict=True)),
        }


def run_walk3d(
    desc: RobotDescription,
    walk: WalkModel,
    gait: Walk3dGait,
    params: ParameterSet,
    controller: str = CONTROLLERS[0],
    progress: Callable[[float], None] | None = None,
    min_planned_margin_m: float | None = 0.0,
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

    Raises:
        ValidationError: An unknown controller, or a gait period that is not the timestep.
        IKFailedError: A planned sample the legs cannot reach (sample, time, residual).
        DriveTooWeakError: A leg drive cannot hold the robot standing.
        InfeasiblePlanError: The plan's ZMP leaves its support (``min_planned_margin_m``).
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
    margin_plan = plan.stability_margin_m
    if min_planned_margin_m is not None and float(margin_plan.min()) < min_planned_margin_m:
        worst = int(np.argmin(margin_plan))
        raise InfeasiblePlanError(desc.name, float(margin_plan[worst]), float(plan.t[worst]))
    n = plan.t.shape[0]
    if controller == "pd":
        tau = np.zeros((n, len(joints)))
    elif controller == "pd_ff":
        static = _static_plan(plan)
        tau = feedforward_torques(static, walk, plant.dof_index)
    else:
        tau = feedforward_torques(plan, walk, plant.dof_index)
    plant.base_qpos = np.array(plan.qpos[0])
    kp = np.array([desc.drives[j].kp_nm_rad for j in joints])
    kd = np.array([desc.drives[j].kd_nms_rad for j in joints])
    pd = TorquePD(kp, kd, plant.torque_limit_nm, gait.dt_s, plan.joints.q, plan.joints.dq)
    every = max(1, round(LOG_PERIOD_S / gait.dt_s))
    logged = np.arange(0, n, every)
    m = logged.shape[0]
    fall = params.section("fall")
    contacts = SoleContactLog(model, walk.names.soles, walk.floor, m)
    bodies = BodyLog(model, m, walk.names.feet, qpos=np.arange(model.nq), com_of=walk.names.trunk)
    detector = FallDetector(
        model,
        walk.names.trunk,
        plan.trunk_height_m,
        fall["pelvis_drop"].value,
        fall["trunk_tilt"].value,
        contacts,
    )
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
    episode = Episode(plant, control, n, every, (contacts, bodies, detector))
    log = run_episode(episode, plan.joints.q[0], progress)
    fell = log.stopped_at is not None
    k_end = n - 1 if log.stopped_at is None else log.stopped_at
    fall_time = float(plan.t[k_end]) if fell else None
    row = log.rows
    idx = logged[:row]
    swings = [p for p in plan.reference.phases if len(p.feet) == 1]
    done = sum(1 for p in swings if fall_time is None or p.end_s <= fall_time)
    zmp = contacts.cop_m[:row]
    polygons = [plan.footsteps.support_polygon(p.feet) for p in plan.reference.phases]
    margin = margin_in_planned_polygons(zmp, plan.reference.phase_index()[idx], polygons)
    ran = log.periods_applied
    saturated = np.abs(log.commands[:ran]) >= SATURATION_SHARE * plant.torque_limit_nm
    return FileWalkResult(
        robot=desc.name,
        joints=joints,
        controller=controller,
        plan=plan,
        standing_torque_nm=standing,
        t=plan.t[idx],
        q_ref=plan.joints.q[idx],
        q=log.measured[idx],
        com_m=bodies.com_m[:row],
        com_plan_m=plan.com.com[idx],
        zmp_m=zmp,
        zmp_plan_m=plan.com.zmp[idx],
        margin_m=margin,
        margin_plan_m=margin_plan[idx],
        support_margin_m=contacts.support_margin_m[:row],
        feet_m=bodies.chosen_m[:row],
        bodies_m=bodies.all_m[:row],
        torque_nm=log.commands[idx],
        fell=fell,
        fall_time_s=fall_time,
        fall_reason=log.reason,
        stabilized=gains.enabled,
        steps_planned=len(swings),
        steps_completed=done,
        sim_time_s=float(plan.t[k_end]),
        wall_s=log.wall_s,
        slip_m=foot_slip_m(bodies.chosen_m[:row], plan.stance[idx]),
        sinking_m=contacts.deepest_m,
        saturated_pct=100.0 * saturated.sum(axis=0) / max(ran, 1),
        qpos=bodies.qpos[:row],
        mjcf=walk.xml,
        # A swing's support is one footprint: the other foot moves.
        step_feet=tuple(_OTHER[plan.footsteps.foot[p.feet[0]]] for p in swings),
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
