"""planar6 walking free in the sagittal plane in MuJoCo, its hip chosen for ZMP margin.

The trunk has the three planar joints of :func:`biped.sim.mjcf.planar6_mjcf` with
``free=True`` (slide x, slide z, hinge about +y): nothing holds it up but the feet. The gait
is Table 4.1's (seed 000) with x_sd, x_ed either the thesis' 0.45 / 0.45 or chosen by
:func:`biped.robots.planar6.hip_choice.choose_hip_ratios` for the largest smallest ZMP margin
(Huang et al., reference [1] of seed 000), planned at the physics rate.

Control, at 1 kHz without delay (an idealised controller, not the 100 Hz serial link of the
hung experiment): the computed-torque feed-forward of the planned motion plus a voltage PD
per joint (``physics.toml`` [planar6_free_control]), bounded by the bridges' supply, the
current held to the bridges' limit. The feed-forward is the free model's inverse dynamics on
the planned motion with the trunk's three components carried by the planned stance feet
(:func:`biped.sim.free_support.joint_torques_on_stance`; in double support the load is split
by where the planned ZMP lies between the ankles).

Drive: ``"thesis"`` uses the gear-motors and 12 V / 3 A bridges of seed 000 (``motors.toml``);
``"geared"`` puts the same motors behind the stronger gearhead and bridge of ``physics.toml``
[planar6_free_drive], because the thesis' drive cannot carry the robot (seed 000, chapter 7;
measured here, docs/physics.md).

Measured: the centre of pressure of the floor's forces on the soles (the measured ZMP)
against the planned ZMP (:func:`biped.robots.planar6.hip_choice.planned_zmp`), its margin in the
planned support interval, joint tracking error, steps completed, distance walked. A fall —
trunk pitch beyond ``[fall] trunk_tilt``, hip ``[fall] pelvis_drop`` below its planned
height, or anything but a sole on the floor — ends the run with its time and reason.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.actuation.drive import HBridge
from biped.actuation.motor import GearMotor
from biped.errors import InfeasiblePlanError, ValidationError
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.hip_choice import Planar6Zmp, free_coordinates, planned_zmp
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.sim.free_support import (
    ContactReader,
    foot_slip_m,
    joint_torques_on_stance,
)
from biped.sim.free_walk_metrics import LOG_PERIOD_S, FreeWalkMetrics
from biped.sim.mjcf import (
    FLOOR_GEOM,
    PLANAR6_FREE_BASE,
    PhysicsParams,
    planar6_mjcf,
    planar6_motors,
)
from biped.sim.mujoco_control import VoltagePID, feedforward_voltage
from biped.sim.mujoco_plant import MujocoPlant

__all__ = [
    "CONTROLLER",
    "DRIVES",
    "LOG_PERIOD_S",
    "Planar6FreeResult",
    "free_motors",
    "run_planar6_free",
]

Array = NDArray[np.float64]

CONTROLLER = "computed_torque"
"""The free planar6's controller: computed-torque feed-forward plus a voltage PD."""

DRIVES: tuple[str, ...] = ("geared", "thesis")
"""Drives of the free planar6; the first is the default."""


def free_motors(drive: str, physics: PhysicsParams | None = None) -> tuple[GearMotor, ...]:
    """Gear-motors of the free planar6, order :data:`biped.robots.planar6.JOINTS`.

    Args:
        drive: One of :data:`DRIVES` (module notes).
        physics: Physical properties; the shipped file when None.

    Raises:
        ValidationError: An unknown drive.
    """
    if drive not in DRIVES:
        raise ValidationError("drive", drive, f"one of {list(DRIVES)}")
    motors = planar6_motors()
    if drive == "thesis":
        return motors
    section = (physics or PhysicsParams.load()).sections["planar6_free_drive"]
    ratio, efficiency = section["gear_ratio"].value, section["gear_efficiency"].value
    return tuple(
        GearMotor(m.motor, replace(m.gear, ratio=ratio, efficiency=efficiency), f"{m.name}_free")
        for m in motors
    )


@dataclass(frozen=True)
class Planar6FreeResult(FreeWalkMetrics):
    """One free planar6 walk: the log at :data:`LOG_PERIOD_S` and its figures of merit.

    Attributes:
        drive: Drive name (:data:`DRIVES`).
        walk: The planned walk.
        planned: ZMP and support interval of the plan at every sample of the walk.
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, 6).
        q: Joint angles in [rad], shape (m, 6).
        trunk: Trunk x [m], height of the hip [m] and pitch [rad], shape (m, 3).
        zmp_m: Measured ZMP (centre of pressure) x in [m], shape (m,); NaN in the air.
        zmp_plan_m: Planned ZMP x in [m], shape (m,).
        margin_m: Margin of the measured ZMP in the planned support in [m], shape (m,).
        margin_plan_m: Margin of the planned ZMP in [m], shape (m,).
        support_margin_m: Stability margin of the measured ZMP in the actual contact polygon
            (the soles' contacts' x range) in [m], shape (m,); NaN in the air.
        bodies_m: World positions of every body (for drawing) in [m], shape (m, nbody, 3).
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        steps_planned: Steps in the plan.
        steps_completed: Steps whose moving foot was down and flat again before a fall.
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        slip_m: Largest horizontal drift of an ankle while the plan has its foot flat and at
            rest in [m].
        saturated_pct: Share of control periods at the voltage or current limit, per joint,
            in [%], shape (6,).
    """

    joint_names = JOINTS

    drive: str
    walk: Planar6Walk
    planned: Planar6Zmp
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
    fell: bool
    fall_time_s: float | None
    fall_reason: str
    steps_planned: int
    steps_completed: int
    sim_time_s: float
    wall_s: float
    slip_m: float
    saturated_pct: Array

    @property
    def distance_m(self) -> float:
        """How far the trunk went forward in [m], to the end of the run or the fall."""
        return float(self.trunk[-1, 0] - self.trunk[0, 0])

    @property
    def zmp_error_m(self) -> Array:
        """Distance of the measured from the planned ZMP in x in [m], shape (m,)."""
        error: Array = np.abs(self.zmp_m - self.zmp_plan_m)
        return error

    def summary(self) -> dict[str, object]:
        """A JSON-ready mapping of the figures of merit."""
        gait = self.walk.pattern.gait
        return {
            "robot": "planar6",
            "hung": False,
            "controller": CONTROLLER,
            "drive": self.drive,
            **self._fall_entries(),
            "distance_m": self.distance_m,
            "planned_distance_m": self.walk.summary.distance_m,
            "x_sd_ratio": gait.x_sd_ratio,
            "x_ed_ratio": gait.x_ed_ratio,
            "x_sd_m": gait.x_sd_ratio * gait.step_length_m,
            "x_ed_m": gait.x_ed_ratio * gait.step_length_m,
            **self._tracking_entries(),
            "min_planned_margin_m": self.planned.min_margin_m,
            "foot_slip_m": self.slip_m,
            **self._saturation_entries(),
        }


def _feedforward(walk: Planar6Walk, xml: str, planned: Planar6Zmp, dofs: NDArray[np.intp]) -> Array:
    """Joint torques of the planned motion with the trunk carried by the feet, (n, 6) [N·m]."""
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    model.dof_frictionloss[:] = 0.0  # the explicit Coulomb term of feedforward_voltage
    data = mujoco.MjData(model)
    qpos, qvel, qacc = free_coordinates(walk, model)
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{s}_foot") for s in "rl"]
    ankles = (walk.pattern.pose.right_ankle_xz[:, 0], walk.pattern.pose.left_ankle_xz[:, 0])
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    n = qpos.shape[0]
    tau = np.empty((n, len(JOINTS)))
    for k in range(n):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(model, data)
        down = planned.feet_down[k]
        if down.all():
            # Share of the front foot from where the planned ZMP lies between the ankles.
            rear, front = sorted((0, 1), key=lambda f: ankles[f][k])
            span = ankles[front][k] - ankles[rear][k]
            along = (planned.zmp_x_m[k] - ankles[rear][k]) / span if span > 1e-6 else 0.5
            share = [0.0, 0.0]
            share[front] = float(np.clip(along, 0.02, 0.98))
            share[rear] = 1.0 - share[front]
        else:
            share = [1.0 if d else 0.0 for d in down]
        blocks, weights = [], []
        for foot, body in enumerate(feet):
            if share[foot] > 0.0:
                mujoco.mj_jacBody(model, data, jacp, jacr, body)
                blocks.append(np.vstack([jacp[[0, 2]], jacr[[1]]]))  # F_x, F_z, M_y at the ankle
                weights.append(share[foot])
        tau[k] = joint_torques_on_stance(np.array(data.qfrc_inverse), blocks, weights, 3)[dofs]
    return tau


def _flat(walk: Planar6Walk) -> NDArray[np.bool_]:
    """Whether the plan has the right, left foot flat on the floor at rest, (n, 2)."""
    pose, l_an = walk.pattern.pose, walk.robot.l_an
    return np.column_stack(
        [
            (np.abs(pitch) < 1e-9) & (np.abs(ankle[:, 1] - l_an) < 1e-9)
            for ankle, pitch in (
                (pose.right_ankle_xz, pose.right_foot_pitch),
                (pose.left_ankle_xz, pose.left_foot_pitch),
            )
        ]
    )


def run_planar6_free(
    gait: Planar6GaitParams,
    drive: str = "geared",
    current_limit_a: float | None = None,
    progress: Callable[[float], None] | None = None,
    min_planned_margin_m: float | None = None,
) -> Planar6FreeResult:
    """Walk planar6 free in the sagittal plane in MuJoCo.

    Args:
        gait: Gait parameters (its ``rate_hz`` is replaced by the physics rate).
        drive: One of :data:`DRIVES`.
        current_limit_a: Override of the bridges' current limit in [A] (the drive's own:
            3 A of seed 000 for ``"thesis"``, [planar6_free_drive] for ``"geared"``).
        progress: Called now and then with the fraction of the walk simulated.
        min_planned_margin_m: Refuse, before simulating, a plan whose ZMP comes closer than
            this to the end of its planned support in [m] (no check when None).

    Returns:
        The log and figures of merit; a fall is reported in it, never raised.

    Raises:
        ValidationError: An unknown drive, or a gait the legs cannot follow.
        JointLimitError: The plan leaves a joint's range.
        InfeasiblePlanError: The plan's ZMP leaves its support (``min_planned_margin_m``).
    """
    physics = PhysicsParams.load()
    robot = Planar6Params.load()
    motors = free_motors(drive, physics)
    dt_s = physics.timestep_s
    walk = plan_walk(robot, gait.with_options(rate_hz=1.0 / dt_s))
    xml = planar6_mjcf(robot, physics, free=True, motors=motors)
    model = mujoco.MjModel.from_xml_string(xml)
    bridge = HBridge.load()
    if drive == "geared":
        section = physics.sections["planar6_free_drive"]
        bridge = replace(
            bridge,
            supply_voltage_v=section["supply_voltage"].value,
            current_limit_a=section["current_limit"].value,
        )
    if current_limit_a is not None:
        bridge = replace(bridge, current_limit_a=current_limit_a)
    plant = MujocoPlant(model, JOINTS, motors, dt_s, "voltage", bridge)
    planned = planned_zmp(walk, xml)
    if min_planned_margin_m is not None and planned.min_margin_m < min_planned_margin_m:
        worst = int(np.argmin(planned.margin_m))
        raise InfeasiblePlanError("planar6", planned.min_margin_m, float(planned.t[worst]))
    joints = walk.joints
    v_ff = feedforward_voltage(motors, _feedforward(walk, xml, planned, plant.dof_index), joints.dq)
    gains = physics.sections["planar6_free_control"]
    bound = bridge.supply_voltage_v
    pid = VoltagePID(gains["kp"].value, gains["kd"].value, 0.0, dt_s, bound, len(JOINTS))
    fall = physics.sections["fall"]
    drop_m, tilt_rad = fall["pelvis_drop"].value, fall["trunk_tilt"].value
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    soles = tuple(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{s}_sole") for s in "rl")
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{s}_foot") for s in "rl"]
    trunk_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
    base = [
        model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)]
        for j in PLANAR6_FREE_BASE
    ]
    hip_plan_z = walk.pattern.pose.hip_xz[:, 1]
    n = joints.t.shape[0]
    every = max(1, round(LOG_PERIOD_S / dt_s))
    m = (n - 1) // every + 1
    log_q = np.full((m, len(JOINTS)), np.nan)
    log_trunk = np.full((m, 3), np.nan)
    log_zmp = np.full(m, np.nan)
    log_support = np.full(m, np.nan)
    log_feet = np.full((m, 2, 3), np.nan)
    log_bodies = np.full((m, model.nbody, 3), np.nan)
    all_v = np.zeros((n, len(JOINTS)))
    all_i = np.zeros((n, len(JOINTS)))
    reader = ContactReader(model, soles, floor)
    span = bridge.current_limit_a * 0.999
    fell, fall_time, reason = False, None, ""
    plant.reset(joints.q[0])
    data = plant.data
    qpos, xpos, qpos_index = data.qpos, data.xpos, plant.qpos_index
    q_ref, dq_ref = joints.q, joints.dq
    step_into, advance = pid.step_into, plant.advance
    row, k = 0, 0
    start = time.perf_counter()
    for k in range(n):
        q = qpos[qpos_index]
        volts = all_v[k]
        step_into(q_ref[k], dq_ref[k], q, v_ff[k], volts)
        if k % every == 0:
            hip_z = float(xpos[trunk_id, 2])
            pitch = float(qpos[base[2]])
            cop, log_support[row], _, other = reader.read(data, along_x=True)
            log_q[row] = q
            log_trunk[row] = (qpos[base[0]], hip_z, pitch)
            log_zmp[row] = cop[0]
            log_feet[row] = xpos[feet]
            log_bodies[row] = xpos
            row += 1
            low = hip_z < hip_plan_z[k] - drop_m
            if low or abs(pitch) > tilt_rad or other:
                fell, fall_time = True, float(joints.t[k])
                reason = (
                    f"hip {hip_plan_z[k] - hip_z:.3f} m below its plan"
                    if low
                    else f"trunk pitched {math.degrees(pitch):.1f} deg"
                    if abs(pitch) > tilt_rad
                    else "a shank or the trunk touched the floor"
                )
                break
            if progress is not None and row % 50 == 0:
                progress(k / n)
        advance(volts)
        all_i[k] = plant.current_a
    # Periods that ran: every one to the end, or those before the fall's.
    ran = k if fell else n
    saturated = ((np.abs(all_i[:ran]) >= span) | (np.abs(all_v[:ran]) >= bound)).sum(axis=0)
    wall = time.perf_counter() - start
    if progress is not None:
        progress(1.0)
    idx = np.arange(row) * every
    landed = [float(knots.t_s[-1]) for knots in walk.pattern.foot_knots]
    done = sum(1 for t_flat in landed if fall_time is None or t_flat <= fall_time)
    support = planned.support_m[idx]
    zmp = log_zmp[:row]
    margin = np.minimum(zmp - support[:, 0], support[:, 1] - zmp)
    return Planar6FreeResult(
        drive=drive,
        walk=walk,
        planned=planned,
        t=joints.t[idx],
        q_ref=joints.q[idx],
        q=log_q[:row],
        trunk=log_trunk[:row],
        zmp_m=zmp,
        zmp_plan_m=planned.zmp_x_m[idx],
        margin_m=margin,
        margin_plan_m=planned.margin_m[idx],
        support_margin_m=log_support[:row],
        bodies_m=log_bodies[:row],
        fell=fell,
        fall_time_s=fall_time,
        fall_reason=reason,
        steps_planned=len(landed),
        steps_completed=done,
        sim_time_s=float(joints.t[k]) if fell else float(joints.t[-1]),
        wall_s=wall,
        slip_m=foot_slip_m(log_feet[:row], _flat(walk)[idx]),
        saturated_pct=100.0 * saturated / max(k + 1, 1),
    )
