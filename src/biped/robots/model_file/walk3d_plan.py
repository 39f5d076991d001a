"""A 3D model-file robot's walk, planned by seed 001's method on the robot's own model.

1. Standing pose: the soles where the model puts them at zero leg angles, the whole-body
   COM ``com_height`` above the floor midway between them, the trunk as in the model
   (:mod:`biped.robots.model_file.whole_body_ik`, from the middle of every leg joint's
   range, which bends the knees the way their ranges allow).
2. Footprints of a straight walk from that stance (:func:`biped.gait.footsteps.straight_walk`,
   the left foot first as in seed 001 §4.2), each the sole's box.
3. The zigzag ZMP reference of seed 001 Figs 4.8-4.9 (:func:`biped.gait.zmp.zmp_reference`),
   in single support under the stance ankle (not the sole's centre: there the ankle needs
   the least torque, ``M g`` times the ZMP's distance from it; GR1T2's 41.7 N·m ankles carry
   its 535 N only 7.8 cm off), moved ``zmp_inset`` towards the other foot (a COM that sways
   less: GR1T2's hips roll only 0.09 rad inwards), and the COM pattern of the discrete LQ
   preview servo (3.46)-(3.47) on the 3D LIPM at the constant height ``com_height``
   (:func:`biped.gait.com_pattern.plan_com_preview`).
4. Sole trajectories: stance soles on their footprints, the swing sole on the quintic profile
   of :mod:`biped.gait.swing` (zero speed and acceleration at lift-off and touchdown;
   assumed: the arc of eq. (4.30) lands with a vertical speed a stiff sole bounces on).
5. Whole-body IK by ``mink`` every ``ik_period`` (the whole-body COM on the pattern, the soles
   on their trajectories, the trunk upright), each sample started from the previous ones'
   answers (the second stage's pass from the first pass's answer at that sample); the
   joint angles and the base between IK samples are cubic splines through them (not-a-knot), and
   the rates and accelerations are the splines' derivatives. The splines' own error (the
   soles off their targets between IK samples) is measured by forward kinematics on every
   sample and reported (:attr:`Walk3dPlan.interpolation_error_m`).
6. Second stage (``zmp_passes``, after Kajita et al. 2003, :mod:`biped.gait.multibody_zmp`):
   the ZMP of the model's own bodies on the planned motion (each body a point mass at its
   centre of mass) against the pattern's ZMP; its error corrects the COM pattern by a second
   preview servo, and step 5 runs again.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from biped.errors import ValidationError
from biped.gait.com_pattern import ComPattern, plan_com_preview
from biped.gait.footsteps import FootstepPlan, straight_walk
from biped.gait.multibody_zmp import correct_com, point_mass_zmp
from biped.gait.swing import swing_trajectory
from biped.gait.trajectory import JointTrajectory
from biped.gait.zmp import ZmpReference, stability_margin, zmp_reference
from biped.robots.model_file.walk_model import WalkModel
from biped.robots.model_file.whole_body_ik import IKSolution, WholeBodyIK
from biped.robots.plan_size import PlanSize

__all__ = ["Walk3dGait", "Walk3dPlan", "plan_walk3d", "standing_pose"]

Array = NDArray[np.float64]

_SWING_PROFILE = "quintic"


@dataclass(frozen=True)
class Walk3dGait:
    """What a 3D walk plans.

    Attributes:
        steps: Number of swings (>= 2): a half step out, full steps, a closing half step.
        step_length_m: Distance between successive footprints along x in [m].
        step_period_s: Step period (double + single support) in [s].
        double_support_s: Double-support time in [s], < step_period_s.
        foot_lift_m: Apex of the swing sole above the floor in [m].
        com_height_m: Whole-body COM height above the floor in [m].
        dt_s: Sample period of the plan (the physics timestep) in [s].
        ik_period_s: Period of the IK samples in [s], a whole number of ``dt_s``.
        hold_s: Standing time before the first and after the last step in [s].
        n_preview: Preview length N of the COM servo in samples.
        zmp_inset_m: How far inside each ankle, towards the other foot, the ZMP reference
            runs in single support in [m] (0: under the ankle).
        zmp_passes: Second-stage passes against the model's own ZMP (0: none).
        q_e: Weight Q_e of the COM servo's tracking error (3.29).
        r: Weight R of its input increment (3.29).
    """

    steps: int
    step_length_m: float
    step_period_s: float
    double_support_s: float
    foot_lift_m: float
    com_height_m: float
    dt_s: float = 1e-3
    ik_period_s: float = 0.04
    hold_s: float = 1.0
    n_preview: int = 1500
    zmp_inset_m: float = 0.0
    zmp_passes: int = 1
    q_e: float = 1.0
    r: float = 1e-6

    def __post_init__(self) -> None:
        if isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 2:
            raise ValidationError("steps", self.steps, "an integer >= 2")
        for name in ("step_period_s", "dt_s", "ik_period_s", "com_height_m", "foot_lift_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValidationError(name, value, "a finite number > 0")
        if not (math.isfinite(self.step_length_m) and self.step_length_m >= 0.0):
            raise ValidationError("step_length_m", self.step_length_m, "a length >= 0 m")
        if not 0.0 <= self.double_support_s < self.step_period_s:
            raise ValidationError(
                "double_support_s", self.double_support_s, f"in [0, {self.step_period_s}) s"
            )
        ratio = self.ik_period_s / self.dt_s
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValidationError("ik_period_s", self.ik_period_s, f"a multiple of {self.dt_s} s")
        if self.zmp_passes < 0 or self.n_preview < 0:
            raise ValidationError("zmp_passes", self.zmp_passes, "an integer >= 0")

    @property
    def duration_s(self) -> float:
        """Length of the walk in [s]: the holds, the steps and the closing double support."""
        return 2.0 * self.hold_s + self.steps * self.step_period_s + self.double_support_s

    @property
    def samples(self) -> int:
        """Number of samples t = 0, dt, … up to :attr:`duration_s`."""
        return math.floor(self.duration_s / self.dt_s + 1e-9) + 1

    def with_options(self, **options: Any) -> Walk3dGait:
        """A copy with some fields replaced (validated again).

        Args:
            options: Field values to replace.
        """
        return replace(self, **options)

    def plan_size(self) -> PlanSize:
        """The size of this walk for the estimates (:mod:`biped.jobs.budget`).

        Priced as spatial10's plan with its model stage, per sample (assumed: both keep a
        few arrays of the walk's samples; the IK here runs on 1 sample in 40), with no CSV,
        plots or animation of its own.
        """
        return PlanSize(
            samples=self.samples,
            plan_part="spatial10_plan",
            model_plan_part="spatial10_model_plan",
            csv_values=0,
            plots_part="spatial10_plots",
            gif_part="spatial10_gif",
            gif_frames=0,
        )


@dataclass(frozen=True)
class Walk3dPlan:
    """A planned 3D walk.

    Attributes:
        gait: What was planned.
        footsteps: The footprints (sole centres).
        reference: The ZMP reference and its support phases.
        com: The COM pattern (after the second stage, when it ran).
        qpos: Whole ``qpos`` of the walk model on every sample, shape (n, nq).
        qvel: Whole ``qvel`` (base velocity in the world, its rate of turn), shape (n, nv).
        qacc: Whole ``qacc``, shape (n, nv).
        joints: The leg joints' angles, rates and accelerations.
        sole_m: Planned sole centres in [m], shape (n, 2, 3), right first.
        stance: Which sole the plan has down, shape (n, 2) bool.
        stability_margin_m: Signed distance of the pattern's ZMP to the support in [m], (n,).
        model_zmp_m: ZMP of the model's bodies on the final motion in [m], shape (n, 2).
        ik: The IK samples' answers and residuals (the last pass).
        ik_index: Sample index of each IK sample, shape (m,).
        interpolation_error_m: Largest distance of a sole from its target on any sample [m].
        plan_wall_s: Wall-clock time of the planning in [s].
        ik_wall_s: Wall-clock time of the whole-body IK of the walk's samples in [s] (every
            pass, not the standing pose).
        plan_cpu_s: Processor time of the planning in [s] (the process's, all threads):
            what the planning costs on a machine other jobs share.
    """

    gait: Walk3dGait
    footsteps: FootstepPlan
    reference: ZmpReference
    com: ComPattern
    qpos: Array
    qvel: Array
    qacc: Array
    joints: JointTrajectory
    sole_m: Array
    stance: NDArray[np.bool_]
    stability_margin_m: Array
    model_zmp_m: Array
    ik: IKSolution
    ik_index: NDArray[np.intp]
    interpolation_error_m: float
    plan_wall_s: float
    ik_wall_s: float = math.nan
    plan_cpu_s: float = math.nan

    @property
    def t(self) -> Array:
        """Sample times in [s], shape (n,)."""
        return self.joints.t

    @property
    def ik_time_per_sample_s(self) -> float:
        """Wall-clock time of the IK per sample and pass in [s]."""
        return float(self.ik_wall_s / (self.ik_index.shape[0] * (self.gait.zmp_passes + 1)))

    @property
    def trunk_height_m(self) -> Array:
        """Planned height of the trunk body's origin in [m], shape (n,)."""
        height: Array = self.qpos[:, 2]
        return height


def _leg_addresses(walk: WalkModel) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    model = walk.model
    joints = [model.joint(j).id for leg in walk.names.legs for j in leg]
    return (
        np.array([model.jnt_qposadr[j] for j in joints], dtype=np.intp),
        np.array([model.jnt_dofadr[j] for j in joints], dtype=np.intp),
    )


def standing_pose(walk: WalkModel, com_height_m: float) -> tuple[Array, Array, Array]:
    """The standing pose: qpos, sole centres (2, 3) and sole rotations (2, 3, 3).

    Args:
        walk: The walk model.
        com_height_m: Whole-body COM height in [m].

    Raises:
        IKFailedError: The legs cannot put the COM that high (or low) over the soles.
    """
    model = walk.model
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    soles = [model.geom(s).id for s in walk.names.soles]
    sole_position = np.array([data.geom_xpos[g] for g in soles])
    sole_rotation = np.array([data.geom_xmat[g].reshape(3, 3) for g in soles])
    trunk = model.body(walk.names.trunk).id
    trunk_rotation = data.xmat[trunk].reshape(3, 3).copy()
    start = np.array(model.qpos0)
    address, _ = _leg_addresses(walk)
    joints = [model.joint(j).id for leg in walk.names.legs for j in leg]
    start[address] = model.jnt_range[joints].mean(axis=1)
    start[2] -= float(data.subtree_com[trunk, 2]) - com_height_m
    com = np.array([*sole_position[:, :2].mean(axis=0), com_height_m])
    ik = WholeBodyIK(model, walk.names.trunk, walk.names.soles, start)
    # Twice: the first answer becomes the posture the second is pulled towards.
    first = ik.solve(
        np.zeros(1),
        com[None],
        sole_position[None],
        sole_rotation[None],
        trunk_rotation[None],
        start,
        hint=f"choose a com_height ({com_height_m} m) the legs reach standing",
    )
    ik = WholeBodyIK(model, walk.names.trunk, walk.names.soles, first.qpos[0])
    stand = ik.solve(
        np.zeros(1),
        com[None],
        sole_position[None],
        sole_rotation[None],
        trunk_rotation[None],
        first.qpos[0],
    )
    return stand.qpos[0], sole_position, sole_rotation


def _ankle_offset(walk: WalkModel, stand: Array, sole_position: Array) -> Array:
    """Each ankle's (last leg joint's) position less its sole centre in x-y, (2, 2) [m]."""
    model = walk.model
    data = mujoco.MjData(model)
    data.qpos[:] = stand
    mujoco.mj_kinematics(model, data)
    ankles = [data.xanchor[model.joint(leg[-1]).id, :2] for leg in walk.names.legs]
    offset: Array = np.array(ankles) - sole_position[:, :2]
    return offset


def _soles(
    plan: FootstepPlan, reference: ZmpReference, height_m: float, lift_m: float
) -> tuple[Array, NDArray[np.bool_]]:
    """Sole centres (n, 2, 3), right first, and which is down (n, 2)."""
    t = reference.t
    n = t.shape[0]
    out = np.empty((n, 2, 3))
    down = np.ones((n, 2), dtype=bool)
    for side, foot in enumerate(("right", "left")):
        first = plan.foot.index(foot)
        out[:, side] = [plan.x_m[first], plan.y_m[first], height_m]
    index = reference.phase_index()
    for number, phase in enumerate(reference.phases):
        if len(phase.feet) != 1:
            continue
        support = phase.feet[0]
        if support - 1 < 0 or support + 1 >= plan.count:
            continue
        lift, land = support - 1, support + 1
        side = 0 if plan.foot[lift] == "right" else 1
        chosen = np.flatnonzero(index == number)
        start = np.array([plan.x_m[lift], plan.y_m[lift], height_m])
        end = np.array([plan.x_m[land], plan.y_m[land], height_m])
        swing = swing_trajectory(
            t[chosen], start, end, phase.start_s, phase.end_s, _SWING_PROFILE, lift_m
        )
        out[chosen, side] = swing.position_m
        out[chosen[-1] + 1 :, side] = end
        down[chosen, side] = False
    return out, down


def _splines(t: Array, ik_t: Array, qpos: Array, walk: WalkModel) -> tuple[Array, Array, Array]:
    """qpos, qvel and qacc on every sample from cubic splines through the IK's."""
    model = walk.model
    address, dof = _leg_addresses(walk)
    m = qpos.shape[0]
    rotation = np.empty((m, 3))
    for k in range(m):
        mujoco.mju_quat2Vel(rotation[k], qpos[k, 3:7], 1.0)  # small turns: a rotation vector
    coordinates = np.column_stack([qpos[:, :3], rotation, qpos[:, address]])
    spline = CubicSpline(ik_t, coordinates, axis=0)
    value, rate, acceleration = spline(t), spline(t, 1), spline(t, 2)
    n = t.shape[0]
    q = np.broadcast_to(np.asarray(model.qpos0), (n, model.nq)).copy()
    q[:, :3] = value[:, :3]
    angle = np.linalg.norm(value[:, 3:6], axis=1)
    axis = value[:, 3:6] / np.maximum(angle, 1e-15)[:, None]
    q[:, 3] = np.cos(angle / 2.0)
    q[:, 4:7] = axis * np.sin(angle / 2.0)[:, None]
    q[:, address] = value[:, 6:]
    dq = np.zeros((n, model.nv))
    ddq = np.zeros((n, model.nv))
    dq[:, :6], ddq[:, :6] = rate[:, :6], acceleration[:, :6]
    dq[:, dof], ddq[:, dof] = rate[:, 6:], acceleration[:, 6:]
    return q, dq, ddq


def _kinematics(walk: WalkModel, qpos: Array) -> tuple[Array, Array]:
    """Every body's COM (n, nbody, 3) and the sole centres (n, 2, 3) of a motion."""
    model = walk.model
    data = mujoco.MjData(model)
    right, left = (model.geom(s).id for s in walk.names.soles)
    n = qpos.shape[0]
    bodies = np.empty((n, model.nbody, 3))
    sole = np.empty((n, 2, 3))
    # The views once: each attribute read of MjData makes a new array object, and this loop
    # runs on every sample of the walk.
    position, body_com, geom_position = data.qpos, data.xipos, data.geom_xpos
    kinematics = mujoco.mj_kinematics
    for k in range(n):
        position[:] = qpos[k]
        kinematics(model, data)
        bodies[k] = body_com
        sole[k, 0] = geom_position[right]
        sole[k, 1] = geom_position[left]
    return bodies, sole


def plan_walk3d(walk: WalkModel, gait: Walk3dGait, g: float = 9.81) -> Walk3dPlan:
    """Plan a 3D walk end to end (module notes).

    Args:
        walk: The robot's walk model.
        gait: What to plan.
        g: Gravitational acceleration in [m/s²].

    Raises:
        IKFailedError: A sample the legs cannot reach (its index, time and residual).
        ValidationError: Footprints that overlap, or bad gait numbers.
    """
    started = time.perf_counter()
    started_cpu = time.process_time()
    model = walk.model
    stand, sole_position, sole_rotation = standing_pose(walk, gait.com_height_m)
    box = [model.geom(s).size for s in walk.names.soles]
    centre = sole_position[:, :2].mean(axis=0)
    base = straight_walk(
        gait.steps - 1,
        gait.step_length_m,
        float(sole_position[1, 1] - sole_position[0, 1]),
        2.0 * float(box[0][0]),
        2.0 * float(box[0][1]),
        first_swing="left",
    )
    plan = FootstepPlan(
        base.x_m + float(sole_position[:, 0].mean()),
        base.y_m + float(centre[1]),
        base.foot,
        base.foot_length_m,
        base.foot_width_m,
    )
    # The ZMP reference under each ankle, moved inwards by the inset (module notes); the
    # support polygons stay the soles.
    ankle = _ankle_offset(walk, stand, sole_position)
    side = np.where(np.array(base.foot) == "right", 0, 1)
    inset = np.where(side == 1, -gait.zmp_inset_m, gait.zmp_inset_m)
    targets = FootstepPlan(
        plan.x_m + ankle[side, 0],
        plan.y_m + ankle[side, 1] + inset,
        plan.foot,
        plan.foot_length_m,
        plan.foot_width_m,
    )
    ds_share = gait.double_support_s / gait.step_period_s
    reference = zmp_reference(
        targets, gait.step_period_s, ds_share, gait.dt_s, "zigzag", gait.hold_s
    )
    com = plan_com_preview(
        reference.zmp, gait.dt_s, gait.com_height_m, g, gait.q_e, gait.r, gait.n_preview
    )
    t = reference.t
    n = t.shape[0]
    sole, stance = _soles(plan, reference, float(sole_position[0, 2]), gait.foot_lift_m)
    every = round(gait.ik_period_s / gait.dt_s)
    ik_index = np.unique(np.append(np.arange(0, n, every), n - 1))
    rotations = np.broadcast_to(sole_rotation, (ik_index.shape[0], 2, 3, 3))
    data = mujoco.MjData(model)
    data.qpos[:] = stand
    mujoco.mj_kinematics(model, data)
    trunk = data.xmat[model.body(walk.names.trunk).id].reshape(3, 3).copy()
    trunk_rotations = np.broadcast_to(trunk, (ik_index.shape[0], 3, 3))
    solver = WholeBodyIK(model, walk.names.trunk, walk.names.soles, stand)
    hint = (
        f"shorten the step (step_length {gait.step_length_m} m), lower the foot lift "
        f"({gait.foot_lift_m} m) or the COM ({gait.com_height_m} m)"
    )
    masses = np.array(model.body_mass)
    passes = 0
    ik: IKSolution | None = None
    ik_wall = 0.0
    while True:
        com_targets = np.column_stack(
            [com.com[ik_index], np.full(ik_index.shape[0], gait.com_height_m)]
        )
        # A second pass starts each sample from the first's answer: its COM moved by the
        # correction alone, a few millimetres.
        solving = time.perf_counter()
        ik = solver.solve(
            t[ik_index],
            com_targets,
            sole[ik_index],
            rotations,
            trunk_rotations,
            stand,
            hint,
            starts=None if ik is None else ik.qpos,
        )
        ik_wall += time.perf_counter() - solving
        qpos, qvel, qacc = _splines(t, t[ik_index], ik.qpos, walk)
        bodies, sole_done = _kinematics(walk, qpos)
        model_zmp = point_mass_zmp(bodies[:, 1:], masses[1:], gait.dt_s, g)
        if passes == gait.zmp_passes:
            break
        com = correct_com(com, model_zmp, n_preview=gait.n_preview)
        passes += 1
    address, dof = _leg_addresses(walk)
    names = tuple(j for leg in walk.names.legs for j in leg)
    joints = JointTrajectory(t, qpos[:, address], qvel[:, dof], qacc[:, dof], names)
    return Walk3dPlan(
        gait=gait,
        footsteps=plan,
        reference=reference,
        com=com,
        qpos=qpos,
        qvel=qvel,
        qacc=qacc,
        joints=joints,
        sole_m=sole,
        stance=stance,
        stability_margin_m=stability_margin(plan, reference, com.zmp),
        model_zmp_m=model_zmp,
        ik=ik,
        ik_index=ik_index,
        interpolation_error_m=float(np.linalg.norm(sole_done - sole, axis=2).max()),
        plan_wall_s=time.perf_counter() - started,
        ik_wall_s=ik_wall,
        plan_cpu_s=time.process_time() - started_cpu,
    )
