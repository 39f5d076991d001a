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
  trunk carried by the planned stance feet (:func:`biped.sim.planar_stance.stance_torques`),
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
from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import InfeasiblePlanError, ValidationError
from biped.gait.planar_pattern import PlanarGait
from biped.params import ParameterSet
from biped.robots.model_file.description import RobotDescription
from biped.robots.model_file.feedforward3d import DriveTooWeakError
from biped.robots.model_file.planar_legs import PlanarLegs
from biped.robots.model_file.planar_plan import (
    PlanarFilePlan,
    PlanarRows,
    contact_free,
    plan_planar,
    standing_rows,
)
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.episode import Episode, run_episode
from biped.sim.episode_control import FeedForward
from biped.sim.free_walk_metrics import LOG_PERIOD_S, FreeWalkMetrics, step_at_fall
from biped.sim.measures import foot_slip_m, margin_in_planned_interval
from biped.sim.monitors import BodyLog, FallDetector, SoleContactLog
from biped.sim.planar_stance import stance_torques
from biped.sim.torque_pd import TorquePD
from biped.sim.torque_plant import TorquePlant

__all__ = [
    "CONTROLLERS",
    "FF_PERIOD",
    "PlanarFileWalkResult",
    "PlannedPitchFall",
    "run_planar_walk",
]

Array = NDArray[np.float64]

CONTROLLERS: tuple[str, ...] = ("computed_torque", "pd")
"""Controllers of a planar model-file robot's walk; the first is the default."""

FF_PERIOD = 10
"""The feed-forward's inverse dynamics runs every this many samples (10 ms at 1 kHz), linear
between (as the 3D walk's, :data:`biped.robots.model_file.feedforward3d.FF_PERIOD`)."""

SATURATION_SHARE = 1.0 - 1e-3
"""A torque within 0.1 % of its limit counts as saturated."""


class PlannedPitchFall:
    """The fall rule of a trunk that walks pitched: its tilt counted from the planned pitch.

    A trunk planned at a lean (``[walk] trunk_pitch``) has fallen when it pitches more than
    ``max_tilt_rad`` away from it; height and contacts as :class:`FallDetector` says.

    Args:
        detector: The fall detector of height and contacts (its own tilt rule switched off:
            ``max_tilt_rad`` = π).
        pitch_qpos: ``qpos`` address of the trunk's pitch hinge.
        planned_qpos: The hinge's planned position in [rad].
        max_tilt_rad: How far the trunk may pitch from its plan in [rad].
    """

    def __init__(
        self, detector: FallDetector, pitch_qpos: int, planned_qpos: float, max_tilt_rad: float
    ) -> None:
        self.detector = detector
        self.pitch_qpos = pitch_qpos
        self.planned_qpos = planned_qpos
        self.max_tilt_rad = max_tilt_rad

    def observe(self, row: int, k: int, data: mujoco.MjData) -> str:
        """Why the robot fell at sample ``row`` ("" when it did not).

        Args:
            row: Index of the logged sample.
            k: Control period index.
            data: The simulation's state.
        """
        off = float(data.qpos[self.pitch_qpos]) - self.planned_qpos
        if abs(off) > self.max_tilt_rad:
            name = self.detector.trunk_name
            return f"{name} pitched {math.degrees(off):+.1f} deg from its planned pitch"
        return self.detector.observe(row, k, data)


@dataclass(frozen=True)
class PlanarFileWalkResult(FreeWalkMetrics):
    """One free walk of a planar model-file robot, logged every ``LOG_PERIOD_S``.

    Attributes:
        robot: The robot's name.
        joints: The driven joints (the logged columns), right leg hip to ankle, then left.
        controller: Controller name.
        plan: The planned walk.
        thesis_min_margin_m: The plan's smallest ZMP margin with the thesis' x_sd, x_ed
            (0.45, 0.45) in [m]; NaN when the legs cannot follow it or no hip was chosen.
        feedforward_wall_s: Wall-clock time of the feed-forward torques in [s].
        standing_torque_nm: Static torques of the standing pose in [N·m], shape (k,).
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, k).
        q: Joint angles in [rad], shape (m, k).
        trunk: Trunk x [m], trunk body height [m] and base pitch [rad], shape (m, 3).
        zmp_m: Measured ZMP (centre of pressure) x in [m], shape (m,); NaN in the air.
        zmp_plan_m: The plan's own ZMP x in [m], shape (m,).
        margin_m: Margin of the measured ZMP in the planned support interval in [m], (m,).
        margin_plan_m: Margin of the planned ZMP in its support interval in [m], (m,).
        support_margin_m: Margin of the measured ZMP in the actual contact interval [m], (m,).
        bodies_m: Every body's position in [m], shape (m, nbody, 3).
        torque_nm: Joint torques applied in [N·m], shape (m, k): the commands, within each
            joint's limit in force (:class:`biped.sim.torque_plant.TorquePlant`).
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        steps_planned: Steps in the plan.
        steps_completed: Steps finished (before a fall).
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        slip_m: Largest horizontal drift of a foot while planned flat in [m].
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
    plan: PlanarFilePlan
    thesis_min_margin_m: float
    feedforward_wall_s: float
    standing_torque_nm: Array
    t: Array
    q_ref: Array
    q: Array
    trunk: Array
    zmp_m: Array
    zmp_plan_m: Array
    margin_m: Array
    margin_plan_m: Array
    support_margin_m: Array
    bodies_m: Array
    torque_nm: Array
    fell: bool
    fall_time_s: float | None
    fall_reason: str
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
        """Distance of the measured ZMP from the plan's in x in [m], shape (m,)."""
        error: Array = np.abs(self.zmp_m - self.zmp_plan_m)
        return error

    @property
    def trunk_x_m(self) -> Array:
        """The trunk's x (its base's slide joint) at the log times in [m], shape (m,)."""
        x: Array = self.trunk[:, 0]
        return x

    @property
    def planned_distance_m(self) -> float:
        """How far the plan takes the trunk forward in [m] (its base's slide joint)."""
        x = self.plan.rows.qpos[:, int(self.plan.legs.base_qpos_index[0])]
        return float(x[-1] - x[0])

    @property
    def plan_time_share(self) -> float:
        """Wall-clock time of the planning and the feed-forward over the walk's simulated
        length."""
        return (self.plan.plan_wall_s + self.feedforward_wall_s) / float(self.plan.t[-1])

    def summary(self) -> dict[str, object]:
        """A JSON-ready mapping of the figures of merit (after the first ``SETTLE_S``)."""
        plan, gait = self.plan, self.plan.gait
        legs = plan.legs
        return {
            "robot": self.robot,
            "method": "seed 000: splines for feet and hip, analytic 2-link IK",
            "controller": self.controller,
            **self._fall_entries(),
            **self._step_entries(),
            **self._distance_entries(),
            **self._tracking_entries(),
            "min_planned_margin_m": float(self.margin_plan_m.min()),
            "planned_min_margin_m_thesis": self.thesis_min_margin_m,
            "x_sd_ratio": gait.x_sd_ratio,
            "x_ed_ratio": gait.x_ed_ratio,
            "hip_height_m": gait.hip_height_m,
            "trunk_pitch_deg": math.degrees(gait.trunk_pitch_rad),
            "step_length_m": gait.step_length_m,
            "step_period_s": gait.period_s,
            "thigh_m": list(legs.thigh_m),
            "shank_m": list(legs.shank_m),
            "foot_m": {
                "ankle_height": legs.feet.l_an,
                "toe": legs.feet.l_af,
                "heel": legs.feet.l_ab,
            },
            "foot_slip_m": self.slip_m,
            "sinking_m": self.sinking_m,
            "plan_wall_s": plan.plan_wall_s,
            "feedforward_wall_s": self.feedforward_wall_s,
            "plan_time_share": self.plan_time_share,
            "hip_search_gaits": plan.hip.evaluations if plan.hip is not None else 0,
            "standing_torque_nm": dict(
                zip(self.joints, self.standing_torque_nm.tolist(), strict=True)
            ),
            "most_saturated_joint": self.most_saturated_joint,
            "saturated_pct": dict(zip(self.joints, self.saturated_pct.tolist(), strict=True)),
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


def _flat_feet(plan: PlanarFilePlan) -> NDArray[np.bool_]:
    """Whether the plan has the right, left foot flat on the floor, shape (n, 2)."""
    pose, l_an = plan.pattern.pose, plan.legs.feet.l_an
    return np.column_stack(
        [
            (np.abs(pitch) < 1e-9) & (np.abs(ankle[:, 1] - l_an) < 1e-9)
            for ankle, pitch in (
                (pose.right_ankle_xz, pose.right_foot_pitch),
                (pose.left_ankle_xz, pose.left_foot_pitch),
            )
        ]
    )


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

    Raises:
        ValidationError: An unknown controller, a gait rate that is not the physics rate, or
            a step the legs cannot reach (the longest that fits named).
        JointLimitError: The plan leaves a joint's range.
        DriveTooWeakError: A leg drive cannot hold the robot standing.
        InfeasiblePlanError: The plan's ZMP leaves its support (``min_planned_margin_m``).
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
    margin_plan = plan.zmp.margin_m
    if min_planned_margin_m is not None and float(margin_plan.min()) < min_planned_margin_m:
        worst = int(np.argmin(margin_plan))
        raise InfeasiblePlanError(desc.name, float(margin_plan[worst]), float(plan.t[worst]))
    rows = plan.rows
    n = plan.t.shape[0]
    start = time.perf_counter()
    if controller == "pd":
        tau = np.zeros((n, len(joints)))
    else:
        pose = plan.pattern.pose
        # Every FF_PERIOD-th sample and the last; linear between.
        k = np.unique(np.append(np.arange(0, n, FF_PERIOD), n - 1))
        sparse = stance_torques(
            free,
            (rows.qpos[k], rows.qvel[k], rows.qacc[k]),
            _feet_bodies(free, walk),
            plan.zmp.feet_down[k],
            plan.zmp.zmp_x_m[k],
            (pose.right_ankle_xz[k, 0], pose.left_ankle_xz[k, 0]),
            plant.dof_index,
        )
        tau = np.column_stack([np.interp(np.arange(n), k, column) for column in sparse.T])
    feedforward_wall_s = time.perf_counter() - start
    plant.base_qpos = np.array(rows.qpos[0])
    kp = np.array([desc.drives[j].kp_nm_rad for j in joints])
    kd = np.array([desc.drives[j].kd_nms_rad for j in joints])
    pd = TorquePD(kp, kd, plant.torque_limit_nm, dt_s, rows.q, rows.dq)
    every = max(1, round(LOG_PERIOD_S / dt_s))
    logged = np.arange(0, n, every)
    m = logged.shape[0]
    fall = params.section("fall")
    names = walk.names
    contacts = SoleContactLog(model, names.soles, walk.floor, m, along_x=True)
    slide_x, pitch_q = int(legs.base_qpos_index[0]), int(legs.base_qpos_index[2])
    logged_qpos = (slide_x, pitch_q, *range(model.nq))  # the trunk's x and pitch, then all
    bodies = BodyLog(model, m, (*names.feet, names.trunk), qpos=logged_qpos)
    detector = FallDetector(
        model, names.trunk, plan.trunk_height_m, fall["pelvis_drop"].value, math.pi, contacts
    )
    monitor = PlannedPitchFall(
        detector, pitch_q, float(rows.qpos[0, pitch_q]), float(fall["trunk_tilt"].value)
    )
    episode = Episode(plant, FeedForward(pd, tau), n, every, (contacts, bodies, monitor))
    log = run_episode(episode, rows.q[0], progress)
    fell = log.stopped_at is not None
    k_end = n - 1 if log.stopped_at is None else log.stopped_at
    fall_time = float(plan.t[k_end]) if fell else None
    row = log.rows
    idx = logged[:row]
    landed = [float(knots.t_s[-1]) for knots in plan.pattern.foot_knots]
    done = sum(1 for t_flat in landed if fall_time is None or t_flat <= fall_time)
    zmp = contacts.cop_m[:row, 0]
    ran = log.periods_applied
    saturated = np.abs(log.commands[:ran]) >= SATURATION_SHARE * plant.torque_limit_nm
    trunk = np.column_stack(
        [bodies.qpos[:row, 0], bodies.chosen_m[:row, 2, 2], bodies.qpos[:row, 1]]
    )
    thesis = plan.hip.thesis_min_margin_m if plan.hip is not None else math.nan
    return PlanarFileWalkResult(
        robot=desc.name,
        joints=joints,
        controller=controller,
        plan=plan,
        thesis_min_margin_m=thesis,
        feedforward_wall_s=feedforward_wall_s,
        standing_torque_nm=standing,
        t=plan.t[idx],
        q_ref=rows.q[idx],
        q=log.measured[idx],
        trunk=trunk,
        zmp_m=zmp,
        zmp_plan_m=plan.zmp.zmp_x_m[idx],
        margin_m=margin_in_planned_interval(zmp, plan.zmp.support_m[idx]),
        margin_plan_m=margin_plan[idx],
        support_margin_m=contacts.support_margin_m[:row],
        bodies_m=bodies.all_m[:row],
        torque_nm=log.commands[idx],
        fell=fell,
        fall_time_s=fall_time,
        fall_reason=log.reason,
        steps_planned=len(landed),
        steps_completed=done,
        sim_time_s=float(plan.t[k_end]),
        wall_s=log.wall_s,
        slip_m=foot_slip_m(bodies.chosen_m[:row, :2], _flat_feet(plan)[idx]),
        sinking_m=contacts.deepest_m,
        saturated_pct=100.0 * saturated.sum(axis=0) / max(ran, 1),
        qpos=bodies.qpos[:row, 2:],
        mjcf=walk.xml,
        step_feet=tuple(knots.foot for knots in plan.pattern.foot_knots),
    )
