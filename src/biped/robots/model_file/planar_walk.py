"""A planar model-file robot walking free in its sagittal plane in MuJoCo: seed 000's method.

The plan (:mod:`biped.robots.model_file.planar_plan`: splines for feet and hip, the analytic
2-link IK for the model's link lengths, the hip's x_sd, x_ed chosen for ZMP margin) gives the
leg joints' references; the robot file's joint PD drives (``[drive]`` kp, kd, bounded by each
torque motor's limit: :class:`biped.sim.torque_pd.TorquePD`) track them at the physics rate
through :class:`biped.sim.torque_plant.TorquePlant` in the episode loop of
:mod:`biped.sim.episode`. The base's three joints (slide x, slide z, pitch) are free: the
trunk goes where the legs and the contacts take it.

Controllers (:data:`CONTROLLERS`), the PD plus a feed-forward torque:

- ``computed_torque`` (default): the model's inverse dynamics of the planned motion, the
  trunk carried by the planned stance feet (:func:`biped.walk.planar.stance_feedforward`),
  every :data:`FF_PERIOD` samples and linear between;
- ``pd``: no feed-forward.

A fall (the trunk ``[fall] pelvis_drop`` below its planned height, pitched more than
``[fall] trunk_tilt`` from its planned pitch, or anything but a sole on the floor) stops the
run; the result says when and why, and counts only the steps finished before it. Before
anything is simulated, a robot whose drives cannot hold its standing pose is refused
(:class:`biped.robots.model_file.feedforward3d.DriveTooWeakError`: the joint, the torque
needed and the torque available).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.planar_pattern import PlanarGait
from biped.params import ParameterSet
from biped.robots.model_file.description import RobotDescription
from biped.robots.model_file.feedforward3d import DriveTooWeakError
from biped.robots.model_file.planar_legs import PlanarLegs
from biped.robots.model_file.planar_plan import (
    PlanarFilePlan,
    PlanarRows,
    plan_planar,
    standing_rows,
)
from biped.robots.model_file.torque_budget import joint_torques, refuse_over_limit
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.episode_control import FeedForward
from biped.sim.measures import SaturationRule
from biped.sim.planar_stance import stance_torques
from biped.sim.torque_pd import TorquePD
from biped.sim.torque_plant import TorquePlant
from biped.sim.walk_result import WalkResult
from biped.sim.walk_runner import FreeMounting, check_planned_margin, walk_free
from biped.walk.planar import contact_free, stance_feedforward

__all__ = ["CONTROLLERS", "FF_PERIOD", "PlanarFileWalkResult", "run_planar_walk"]

Array = NDArray[np.float64]

CONTROLLERS: tuple[str, ...] = ("computed_torque", "pd")
"""Controllers of a planar model-file robot's walk; the first is the default."""

FF_PERIOD = 10
"""The feed-forward's inverse dynamics runs every this many samples (10 ms at 1 kHz), linear
between (as the 3D walk's, :data:`biped.robots.model_file.feedforward3d.FF_PERIOD`)."""

PlanarFileWalkResult = WalkResult[PlanarFilePlan]
"""A planar model-file robot's walk: the one result record, its plan a
:class:`~biped.robots.model_file.planar_plan.PlanarFilePlan`."""


def plan_details(
    plan: PlanarFilePlan, feedforward_wall_s: float, standing: dict[str, float]
) -> dict[str, object]:
    """The planar method's own summary entries: the hip placement, the legs, planning time.

    Args:
        plan: The plan.
        feedforward_wall_s: Wall-clock time of the feed-forward torques in [s].
        standing: Static torque of each joint standing in [N·m].
    """
    gait, legs = plan.gait, plan.legs
    return {
        "method": "seed 000: splines for feet and hip, analytic 2-link IK",
        "planned_min_margin_m_thesis": (
            plan.hip.thesis_min_margin_m if plan.hip is not None else math.nan
        ),
        "x_sd_ratio": gait.x_sd_ratio,
        "x_ed_ratio": gait.x_ed_ratio,
        "hip_height_m": gait.hip_height_m,
        "trunk_pitch_deg": math.degrees(gait.trunk_pitch_rad),
        "step_length_m": gait.step_length_m,
        "step_period_s": gait.period_s,
        "thigh_m": list(legs.thigh_m),
        "shank_m": list(legs.shank_m),
        "foot_m": {"ankle_height": legs.feet.l_an, "toe": legs.feet.l_af, "heel": legs.feet.l_ab},
        "plan_wall_s": plan.plan_wall_s,
        "feedforward_wall_s": feedforward_wall_s,
        "plan_time_share": (plan.plan_wall_s + feedforward_wall_s) / float(plan.t[-1]),
        "hip_search_gaits": plan.hip.evaluations if plan.hip is not None else 0,
        "standing_torque_nm": standing,
    }


def _feet_bodies(model: mujoco.MjModel, walk: WalkModel) -> list[int]:
    return [int(model.body(f).id) for f in walk.names.feet]


def check_standing(
    free: mujoco.MjModel,
    walk: WalkModel,
    rows: PlanarRows,
    dof_index: NDArray[np.intp],
    limit_nm: Array,
) -> Array:
    """The static torques of the standing pose on both feet; refuse a drive too weak.

    Args:
        free: The walk model with contacts off.
        walk: The walk model.
        rows: The standing pose (:func:`biped.robots.model_file.planar_plan.standing_rows`).
        dof_index: ``qvel`` address of each driven joint, shape (k,).
        limit_nm: Their torque limits in [N·m], shape (k,).

    Returns:
        The torques in [N·m], shape (k,).

    Raises:
        DriveTooWeakError: A joint needs more than its limit (the one most over it).
    """
    # Both feet flat side by side at x = 0: the load is split in half.
    torque: Array = stance_torques(
        free,
        (rows.qpos, rows.qvel, rows.qacc),
        _feet_bodies(free, walk),
        np.ones((1, 2), dtype=bool),
        np.zeros(1),
        (np.zeros(1), np.zeros(1)),
        dof_index,
    )[0]
    over = np.abs(torque) / limit_nm
    worst = int(np.argmax(over))
    if over[worst] > 1.0:
        raise DriveTooWeakError(
            (*walk.names.legs[0], *walk.names.legs[1])[worst],
            float(abs(torque[worst])),
            float(limit_nm[worst]),
        )
    return torque


def run_planar_walk(
    desc: RobotDescription,
    walk: WalkModel,
    legs: PlanarLegs,
    gait: PlanarGait,
    params: ParameterSet,
    controller: str = CONTROLLERS[0],
    progress: Callable[[float], None] | None = None,
    min_planned_margin_m: float | None = 0.0,
    choose_hip: bool = True,
    refuse_torque: bool = True,
) -> PlanarFileWalkResult:
    """Plan and simulate one walk (module notes).

    Args:
        desc: The robot file (its drives).
        walk: Its walk model.
        legs: Its legs (:func:`biped.robots.model_file.planar_legs.planar_legs`).
        gait: What to plan, at the physics rate.
        params: The robot's parameters (``[fall]``).
        controller: One of :data:`CONTROLLERS`.
        progress: Called now and then with the fraction simulated.
        min_planned_margin_m: Refuse a plan whose ZMP comes closer than this to the end of
            its support interval in [m] (no check when None).
        choose_hip: Choose x_sd, x_ed for ZMP margin (else keep the gait's).
        refuse_torque: Refuse a plan whose feed-forward torque (computed torque's, whatever
            the controller) exceeds a joint's limit in force.

    Raises:
        ValidationError: An unknown controller, a gait rate that is not the physics rate, or
            a step the legs cannot reach (the longest that fits named).
        JointLimitError: The plan leaves a joint's range.
        DriveTooWeakError: A leg drive cannot hold the robot standing.
        InfeasiblePlanError: The plan's ZMP leaves its support (``min_planned_margin_m``).
        TorqueLimitError: The plan needs more torque of a joint than its limit
            (``refuse_torque``).
    """
    if controller not in CONTROLLERS:
        raise ValidationError("controller", controller, f"one of {list(CONTROLLERS)}")
    model = walk.model
    dt_s = float(model.opt.timestep)
    if abs(gait.rate_hz * dt_s - 1.0) > 1e-9:
        raise ValidationError("rate_hz", gait.rate_hz, f"the physics rate, {1.0 / dt_s:g} Hz")
    joints = desc.joints
    plant = TorquePlant(model, joints, walk.names.actuators, dt_s)
    free = contact_free(model)
    stand = standing_rows(model, legs, gait)
    standing = check_standing(free, walk, stand, plant.dof_index, plant.torque_limit_nm)
    plan = plan_planar(model, legs, gait, choose_hip)
    rows = plan.rows
    planned = plan.planned_walk()
    check_planned_margin(desc.name, planned, min_planned_margin_m)
    n = plan.t.shape[0]
    start = time.perf_counter()
    # The plan's torques are computed torque's feed-forward: what the motors must give for
    # the planned motion, whichever controller then tracks it.
    rows_model = (rows.qpos, rows.qvel, rows.qacc)
    needed = stance_feedforward(
        free,
        rows_model,
        _feet_bodies(free, walk),
        plan.pattern,
        plan.zmp,
        plant.dof_index,
        FF_PERIOD,
    )
    feedforward_wall_s = time.perf_counter() - start
    if refuse_torque:
        needs = joint_torques(joints, needed, plant.torque_limit_nm)
        refuse_over_limit(desc.name, needs, planar=True)
    tau = np.zeros((n, len(joints))) if controller == "pd" else needed
    plant.base_qpos = np.array(rows.qpos[0])
    kp = np.array([desc.drives[j].kp_nm_rad for j in joints])
    kd = np.array([desc.drives[j].kd_nms_rad for j in joints])
    pd = TorquePD(kp, kd, plant.torque_limit_nm, dt_s, rows.q, rows.dq)
    fall = params.section("fall")
    names = walk.names
    slide_x, pitch_q = int(legs.base_qpos_index[0]), int(legs.base_qpos_index[2])
    # A trunk planned at a lean ([walk] trunk_pitch) has fallen when it pitches trunk_tilt
    # away from its plan.
    mounting = FreeMounting.on_floor(
        names.trunk,
        names.feet,
        names.soles,
        walk.floor,
        fall,
        (slide_x, pitch_q),
        float(rows.qpos[0, pitch_q]),
    )
    standing_nm = dict(zip(joints, standing.tolist(), strict=True))
    return walk_free(
        desc.name,
        controller,
        joints,
        plan,
        planned,
        plant,
        FeedForward(pd, tau),
        mounting,
        SaturationRule.of_torque_plant(plant),
        walk.xml,
        progress,
        plan_details(plan, feedforward_wall_s, standing_nm),
    )
