"""spatial10 walking free on flat ground in MuJoCo: the whole chain of seed 001 in the loop.

ZMP-preview COM pattern + swing trajectory + solid-geometry IK
(:func:`biped.gait.spatial10_walk.plan_walk`) give the joint references; joint controllers at
1 kHz (the gait's T) drive the ten geared motors (:mod:`biped.sim.mjcf`) of a robot whose
pelvis is free. Nothing steers the pelvis: it goes where the legs and the contacts take it.

Controllers (:data:`CONTROLLERS`), each a voltage PID (``physics.toml`` [spatial10_control])
bounded by the rated 24 V plus a feed-forward (:mod:`biped.sim.mujoco_control`):

- ``pd``: no feed-forward;
- ``pd_ff``: gravity and friction feed-forward, the static torques of the planned posture;
- ``computed_torque``: the inverse dynamics of the planned motion (default).

Floating base: the joint torques of a planned motion are not those of a fixed-base arm. The
inverse dynamics gives the generalised force the motion needs; its six base components must
come from the floor, through the feet the plan has on the ground. In single support the
stance foot's wrench is fixed by those six equations; in double support the wrench is split
between the feet in proportion to where the planned ZMP lies between them (a weighted least
norm), and the joint torques are what remains: ``τ = f_joints - J_jointsᵀ F``.

Measurements (every :data:`LOG_PERIOD_S`):

- measured ZMP: the centre of pressure of the floor's normal forces on the soles
  (:func:`biped.sim.mujoco_plant` contacts via ``mj_contactForce``), against the pattern's ZMP;
- stability margin: signed distance of the measured ZMP to the planned support polygon;
- COM tracking error: the model's whole-body COM against the planned COM in x-y;
- foot slip: horizontal drift of each sole while the plan has it on the ground;
- sinking: deepest penetration of a sole into the floor.

A fall — pelvis ``[fall] pelvis_drop`` below its planned height, trunk tilted beyond
``trunk_tilt``, or anything but a sole touching the floor — stops the run: the result says
when and which joint was most saturated, and counts only the steps finished before it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.footsteps import signed_distance_to_polygon
from biped.gait.spatial10_walk import Spatial10GaitParams, Spatial10Walk, plan_walk
from biped.params import load_data_file
from biped.robots.spatial10 import JOINTS, Spatial10Params
from biped.sim.free_support import foot_slip_m, joint_torques_on_stance, sole_contacts
from biped.sim.mjcf import FLOOR_GEOM, PhysicsParams, spatial10_mjcf, spatial10_motors
from biped.sim.mujoco_control import InverseDynamics, VoltagePID, feedforward_voltage
from biped.sim.mujoco_plant import MujocoPlant

__all__ = [
    "CONTROLLERS",
    "LOG_PERIOD_S",
    "SETTLE_S",
    "FreeWalkResult",
    "brisk_gait",
    "run_free_walk",
    "table_4_1_gait",
]

Array = NDArray[np.float64]

CONTROLLERS: tuple[str, ...] = ("computed_torque", "pd_ff", "pd")
"""spatial10 joint controllers; the first is the default."""

LOG_PERIOD_S = 0.01
"""Period of the measurements logged in [s]."""

SETTLE_S = 0.1
"""The figures of merit skip this first stretch [s]: the contacts build up after the reset."""

_FF_PERIOD = 10  # the feed-forward is computed every 10 samples and interpolated


def table_4_1_gait(steps: int = 10) -> Spatial10GaitParams:
    """The walk of seed 001, section 4.3 (Table 4.1's robot): 10 s steps, 0.2 m.

    Args:
        steps: Number of steps (swings), >= 2.
    """
    return Spatial10GaitParams.load(steps=steps)


def brisk_gait(steps: int = 20) -> Spatial10GaitParams:
    """A brisk walk of ``physics.toml`` [brisk_walk]: 1 s per step or less.

    Args:
        steps: Number of steps (swings), >= 2.
    """
    brisk = load_data_file("physics.toml")["brisk_walk"]
    return Spatial10GaitParams.load(
        steps=steps,
        step_period_s=brisk["step_period"].value,
        double_support_s=brisk["double_support"].value,
        step_length_m=brisk["step_length"].value,
        swing_height_m=brisk["swing_height"].value,
        swing_profile="arc_quintic",
    )


@dataclass(frozen=True)
class FreeWalkResult:
    """One free walk: the log at :data:`LOG_PERIOD_S` and its figures of merit.

    Attributes:
        controller: Controller name.
        walk: The planned walk.
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, 10).
        q: Joint angles in [rad], shape (m, 10).
        com_m: Whole-body COM of the model (x, y, z) in [m], shape (m, 3).
        com_plan_m: Planned COM (x, y) in [m], shape (m, 2).
        zmp_m: Measured ZMP (centre of pressure) (x, y) in [m], shape (m, 2); NaN in the air.
        zmp_plan_m: The pattern's ZMP (x, y) in [m], shape (m, 2).
        margin_m: Stability margin of the measured ZMP in [m], shape (m,).
        margin_plan_m: Stability margin of the planned ZMP in [m], shape (m,).
        feet_m: Right and left ankle positions in [m], shape (m, 2, 3).
        bodies_m: World positions of every body (for drawing) in [m], shape (m, nbody, 3).
        voltage_v: Voltages in [V], shape (m, 10).
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        steps_planned: Swings in the plan.
        steps_completed: Swings finished (before a fall).
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        slip_m: Largest horizontal drift of a sole on the ground in [m].
        sinking_m: Deepest penetration of a sole into the floor in [m].
        saturated_pct: Share of control periods at the voltage bound per joint in [%], (10,).
    """

    controller: str
    walk: Spatial10Walk
    t: Array
    q_ref: Array
    q: Array
    com_m: Array
    com_plan_m: Array
    zmp_m: Array
    zmp_plan_m: Array
    margin_m: Array
    margin_plan_m: Array
    feet_m: Array
    bodies_m: Array
    voltage_v: Array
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

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time of the closed loop."""
        return self.sim_time_s / max(self.wall_s, 1e-9)

    @property
    def max_tracking_error_deg(self) -> float:
        """Largest joint tracking error over the walk in [deg]."""
        return float(np.degrees(np.abs(self.q_ref - self.q)).max())

    @property
    def zmp_rms_error_m(self) -> float:
        """RMS distance of the measured ZMP from the pattern's ZMP in [m] (on the ground)."""
        d = np.linalg.norm(self.zmp_m - self.zmp_plan_m, axis=1)[self.t >= SETTLE_S]
        d = d[np.isfinite(d)]
        return float(np.sqrt(np.mean(d**2))) if d.size else math.nan

    @property
    def com_error_m(self) -> Array:
        """Horizontal COM tracking error over time in [m], shape (m,)."""
        error: Array = np.linalg.norm(self.com_m[:, :2] - self.com_plan_m, axis=1)
        return error

    @property
    def most_saturated_joint(self) -> str:
        """The joint most often at its voltage bound."""
        return JOINTS[int(np.argmax(self.saturated_pct))]

    def summary(self) -> dict[str, object]:
        """A JSON-ready mapping of the figures of merit (after :data:`SETTLE_S`)."""
        settled = self.t >= SETTLE_S
        margin = self.margin_m[settled]
        finite = margin[np.isfinite(margin)]
        zmp_error = np.linalg.norm(self.zmp_m - self.zmp_plan_m, axis=1)[settled]
        return {
            "robot": "spatial10",
            "controller": self.controller,
            "fell": self.fell,
            "fall_time_s": self.fall_time_s,
            "fall_reason": self.fall_reason,
            "steps_planned": self.steps_planned,
            "steps_completed": self.steps_completed,
            "sim_time_s": self.sim_time_s,
            "wall_s": self.wall_s,
            "real_time_factor": self.real_time_factor,
            "max_tracking_error_deg": self.max_tracking_error_deg,
            "zmp_rms_error_m": self.zmp_rms_error_m,
            "zmp_max_error_m": float(np.nanmax(zmp_error)) if zmp_error.size else math.nan,
            "min_stability_margin_m": float(finite.min()) if finite.size else math.nan,
            "min_planned_margin_m": float(self.margin_plan_m.min()),
            "com_max_error_m": float(self.com_error_m.max()),
            "com_rms_error_m": float(np.sqrt(np.mean(self.com_error_m**2))),
            "foot_slip_m": self.slip_m,
            "sinking_m": self.sinking_m,
            "most_saturated_joint": self.most_saturated_joint,
            "saturated_pct": dict(zip(JOINTS, self.saturated_pct.tolist(), strict=True)),
        }


def _stance(walk: Spatial10Walk) -> Array:
    """Which foot the plan has on the ground (right, left) at every sample, (n, 2) bool."""
    plan, reference = walk.footsteps, walk.reference
    index = reference.phase_index()
    out = np.zeros((reference.t.shape[0], 2), dtype=bool)
    for number, phase in enumerate(reference.phases):
        chosen = index == number
        for foot in phase.feet:
            out[chosen, 0 if plan.foot[foot] == "right" else 1] = True
    return out


def _support_share(walk: Spatial10Walk, stance: Array) -> Array:
    """Share of the weight each planned stance foot carries, (n, 2), from the planned ZMP."""
    zmp = walk.com.zmp
    right, left = walk.r_ankle_m[:, :2], walk.l_ankle_m[:, :2]
    line = left - right
    along = np.einsum("ni,ni->n", zmp - right, line) / np.maximum(
        np.einsum("ni,ni->n", line, line), 1e-12
    )
    left_share = np.clip(along, 0.02, 0.98)
    share = np.column_stack([1.0 - left_share, left_share])
    share = np.where(stance, share, 0.0)
    total = share.sum(axis=1, keepdims=True)
    result: Array = share / np.maximum(total, 1e-12)
    return result


def _feedforward(
    walk: Spatial10Walk,
    xml: str,
    plant: MujocoPlant,
    stance: Array,
    dynamic: bool,
) -> Array:
    """Feed-forward joint torques of the planned motion, (n, 10) in [N·m] (module notes)."""
    dynamics = InverseDynamics(xml, plant.qpos_index, plant.dof_index)
    model, data = dynamics.model, dynamics.data
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{s}_ankle") for s in "rl"]
    share = _support_share(walk, stance)
    n = walk.joints.t.shape[0]
    rows = np.unique(np.append(np.arange(0, n, _FF_PERIOD), n - 1))
    joints = walk.joints
    com = walk.com
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    tau = np.empty((rows.shape[0], len(JOINTS)))
    for out, k in enumerate(rows):
        data.qpos[:] = model.qpos0
        data.qpos[:3] = walk.pelvis_m[k]
        data.qpos[plant.qpos_index] = joints.q[k]
        data.qvel[:] = 0.0
        data.qacc[:] = 0.0
        if dynamic:
            data.qvel[:2] = com.com_velocity[k]
            data.qvel[plant.dof_index] = joints.dq[k]
            data.qacc[:2] = com.com_acceleration[k]
            data.qacc[plant.dof_index] = joints.ddq[k]
        mujoco.mj_inverse(model, data)
        needed = np.array(data.qfrc_inverse)
        blocks, weights = [], []
        for foot, site in enumerate(sites):
            if share[k, foot] > 0.0:
                mujoco.mj_jacSite(model, data, jacp, jacr, site)
                blocks.append(np.vstack([jacp, jacr]))  # the wrench of the foot at its ankle
                weights.append(float(share[k, foot]))
        tau[out] = joint_torques_on_stance(needed, blocks, weights, 6)[plant.dof_index]
    full = np.empty((n, len(JOINTS)))
    for j in range(len(JOINTS)):
        full[:, j] = np.interp(np.arange(n), rows, tau[:, j])
    return full


def run_free_walk(
    gait: Spatial10GaitParams | None = None,
    controller: str = "computed_torque",
    progress: Callable[[float], None] | None = None,
) -> FreeWalkResult:
    """Walk spatial10 free on flat ground in MuJoCo.

    Args:
        gait: Gait parameters; Table 4.1's walk of seed 001 section 4.3 when None.
        controller: One of :data:`CONTROLLERS`.
        progress: Called now and then with the fraction of the walk simulated.

    Returns:
        The log and figures of merit; a fall is reported in it, never raised.

    Raises:
        ValidationError: An unknown controller, or a gait whose period is not the physics
            timestep.
        UnreachableError: The plan asks a leg for more than it reaches.
        JointLimitError: The plan leaves a joint's range.
    """
    if controller not in CONTROLLERS:
        raise ValidationError("controller", controller, f"one of {list(CONTROLLERS)}")
    gait = gait or table_4_1_gait()
    robot = Spatial10Params.load()
    physics = PhysicsParams.load()
    if abs(gait.dt_s - physics.timestep_s) > 1e-12:
        raise ValidationError("dt_s", gait.dt_s, f"the physics timestep, {physics.timestep_s} s")
    walk = plan_walk(robot, gait)
    xml = spatial10_mjcf(robot, physics)
    model = mujoco.MjModel.from_xml_string(xml)
    motors = spatial10_motors(physics)
    bound = motors[0].motor.rated_voltage_v
    base = np.array(model.qpos0)
    base[:3] = walk.pelvis_m[0]
    plant = MujocoPlant(model, JOINTS, motors, gait.dt_s, "voltage", base_qpos=base)
    joints = walk.joints
    n = joints.t.shape[0]
    stance = _stance(walk)
    if controller == "pd":
        v_ff = np.zeros((n, len(JOINTS)))
    else:
        tau = _feedforward(walk, xml, plant, stance, dynamic=controller == "computed_torque")
        speed = joints.dq if controller == "computed_torque" else np.zeros_like(joints.dq)
        v_ff = feedforward_voltage(motors, tau, speed)
    gains = physics.sections["spatial10_control"]
    pid = VoltagePID(
        gains["kp"].value, gains["kd"].value, gains["ki"].value, gait.dt_s, bound, len(JOINTS)
    )
    fall = physics.sections["fall"]
    drop_m, cos_tilt = fall["pelvis_drop"].value, math.cos(fall["trunk_tilt"].value)
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    sole_ids = (
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "r_sole"),
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "l_sole"),
    )
    foot_ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{s}_foot") for s in "rl"]
    pelvis_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    every = max(1, round(LOG_PERIOD_S / gait.dt_s))
    logged = np.arange(0, n, every)
    m = logged.shape[0]
    log_q = np.full((m, len(JOINTS)), np.nan)
    log_com = np.full((m, 3), np.nan)
    log_zmp = np.full((m, 2), np.nan)
    log_feet = np.full((m, 2, 3), np.nan)
    log_bodies = np.full((m, model.nbody, 3), np.nan)
    log_v = np.zeros((m, len(JOINTS)))
    saturated = np.zeros(len(JOINTS))
    deepest = 0.0
    fell, fall_time, reason = False, None, ""
    plant.reset(joints.q[0])
    data = plant.data
    qpos_index = plant.qpos_index
    q_ref, dq_ref = joints.q, joints.dq
    row = 0
    start = time.perf_counter()
    k = 0
    for k in range(n):
        q = data.qpos[qpos_index]
        volts = pid.step(q_ref[k], dq_ref[k], q, v_ff[k])
        saturated += np.abs(volts) >= bound
        if k % every == 0:
            log_q[row] = q
            log_com[row] = data.subtree_com[pelvis_id]
            cop, depth, other = sole_contacts(model, data, sole_ids, floor)
            log_zmp[row] = cop
            deepest = max(deepest, depth)
            log_feet[row] = data.xpos[foot_ids]
            log_bodies[row] = data.xpos
            log_v[row] = volts
            pelvis_z = data.xpos[pelvis_id, 2]
            upright = data.xmat[pelvis_id, 8]
            if pelvis_z < robot.z_cd_m - drop_m or upright < cos_tilt or other:
                fell, fall_time = True, float(joints.t[k])
                reason = (
                    "pelvis dropped"
                    if pelvis_z < robot.z_cd_m - drop_m
                    else "trunk tilted"
                    if upright < cos_tilt
                    else "a leg or the pelvis touched the floor"
                )
                row += 1
                break
            row += 1
            if progress is not None and row % 50 == 0:
                progress(k / n)
        plant.advance(volts)
    wall = time.perf_counter() - start
    if progress is not None:
        progress(1.0)
    sim_time = float(joints.t[k]) if fell else float(joints.t[-1])
    idx = logged[:row]
    swings = [p for p in walk.reference.phases if len(p.feet) == 1]
    done = sum(1 for p in swings if fall_time is None or p.end_s <= fall_time)
    zmp_plan = walk.com.zmp[idx]
    margin = np.full(row, np.nan)
    phase_of = walk.reference.phase_index()[idx]
    for number, phase in enumerate(walk.reference.phases):
        chosen = (phase_of == number) & np.isfinite(log_zmp[:row, 0])
        if np.any(chosen):
            polygon = walk.footsteps.support_polygon(phase.feet)
            margin[chosen] = signed_distance_to_polygon(log_zmp[:row][chosen], polygon)
    feet = log_feet[:row]
    return FreeWalkResult(
        controller=controller,
        walk=walk,
        t=joints.t[idx],
        q_ref=q_ref[idx],
        q=log_q[:row],
        com_m=log_com[:row],
        com_plan_m=walk.com.com[idx],
        zmp_m=log_zmp[:row],
        zmp_plan_m=zmp_plan,
        margin_m=margin,
        margin_plan_m=walk.stability_margin_m[idx],
        feet_m=feet,
        bodies_m=log_bodies[:row],
        voltage_v=log_v[:row],
        fell=fell,
        fall_time_s=fall_time,
        fall_reason=reason,
        steps_planned=len(swings),
        steps_completed=done,
        sim_time_s=sim_time,
        wall_s=wall,
        slip_m=foot_slip_m(feet, stance[idx]),
        sinking_m=deepest,
        saturated_pct=100.0 * saturated / max(k + 1, 1),
    )
