"""The plan of a planar model-file biped's walk: seed 000's method on the model's own legs.

Footsteps and hip by seed 000's splines (:mod:`biped.gait.planar_pattern`) on the feet read
from the model (:mod:`biped.robots.model_file.planar_legs`), the legs' angles by the analytic
2-link IK with their rates (:mod:`biped.gait.planar_ik`) for the model's link lengths, mapped
onto the model's joints; the hip's x_sd, x_ed chosen for the largest smallest ZMP margin
(:func:`biped.gait.planar_hip.search_hip_ratios`) as planar6's free walk does.

The ZMP of a planned motion is the model's own: ``mj_inverse`` on a contact-free copy gives
the force and moment the base needs (slides x, z and the pitch hinge), which the floor must
supply (:func:`biped.gait.planar_hip.zmp_from_base_force`, the hinge's moment moved to the
hip). The search plans :data:`SEARCH_STEPS` steps: steps 2 … K-1 of a walk repeat one
periodic cycle, so a 4-step walk holds every phase a longer one has (the start, the cycle
after the start and before the stop, the stop) and the same smallest margin.

The trunk keeps the gait's constant pitch (``[walk] trunk_pitch``, 0 upright by default).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, fields, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import UnreachableError, ValidationError
from biped.gait import planar_ik
from biped.gait.planar_hip import (
    HipChoice,
    PlanarZmp,
    search_hip_ratios,
)
from biped.gait.planar_pattern import (
    PlanarGait,
    PlanarPattern,
    plan_pattern,
    step_too_long,
    with_hip_ratios,
)
from biped.gait.planar_pose import PlanarPose
from biped.params import ParameterSet
from biped.robots.model_file.planar_legs import PlanarLegs
from biped.robots.plan_size import PlanSize
from biped.walk.planar import PlanarPlan, base_forces, contact_free, margin_or_nan, plan_zmp

__all__ = [
    "GRID_STEP",
    "REFINE_STEP",
    "SEARCH_RATE_HZ",
    "SEARCH_STEPS",
    "BaseFrame",
    "PlanarFileGait",
    "PlanarFilePlan",
    "PlanarRows",
    "base_frame",
    "contact_free",
    "leg_angles",
    "model_rows",
    "plan_planar",
    "planar_gait",
    "planned_zmp",
]

Array = NDArray[np.float64]

SEARCH_STEPS = 4
"""Steps of the gaits planned in the hip search (module notes)."""

GRID_STEP = 0.1
"""Coarse grid of the hip search, x_sd / D_s and x_ed / D_s; refined by :data:`REFINE_STEP`
(twice planar6's 0.05 and 0.01: the model's inverse dynamics in Python costs more)."""

REFINE_STEP = 0.02
"""Fine grid of the hip search."""

SEARCH_RATE_HZ = 50.0
"""Sampling rate of the gaits planned in the hip search [Hz] (assumed: fine enough to rank
the grid's gaits, at half planar6's 100 Hz for the cost of the model's inverse dynamics; the
plan kept is computed and checked at the physics rate, and the summary gives its margin:
for walker2d's 0.15 m steps, 29.7 mm at 1 kHz)."""


@dataclass(frozen=True)
class PlanarFileGait(PlanarGait):
    """Seed 000's gait of a planar robot file (:class:`~biped.gait.planar_pattern.PlanarGait`,
    every field described there), with the size of its plan for the estimates."""

    def plan_size(self) -> PlanSize:
        """The size of this walk for the estimates (:mod:`biped.jobs.budget`).

        Priced as planar6's plan per sample (assumed: both keep the same arrays of the
        pattern and its joint rows), with no CSV, plots or animation of its own.
        """
        return PlanSize(
            samples=self.samples,
            plan_part="planar6_plan",
            model_plan_part="planar6_plan",
            csv_values=0,
            plots_part="planar6_plots",
            gif_part="planar6_gif",
            gif_frames=0,
        )


@dataclass(frozen=True)
class PlanarRows:
    """A planned motion in the model's coordinates.

    Attributes:
        q: Leg joint angles in [rad], shape (n, 6), order :attr:`PlanarLegs.joints`.
        dq: Their rates in [rad/s].
        ddq: Their accelerations in [rad/s²].
        qpos: The model's ``qpos`` rows, shape (n, nq).
        qvel: ``qvel`` rows, shape (n, nv).
        qacc: ``qacc`` rows, shape (n, nv).
    """

    q: Array
    dq: Array
    ddq: Array
    qpos: Array
    qvel: Array
    qacc: Array


@dataclass(frozen=True)
class PlanarFilePlan(PlanarPlan):
    """A planned walk of a planar model-file robot: the planar method's one plan record
    (:class:`~biped.walk.planar.PlanarPlan`; its ``q``, ``dq`` in the model's joints) with
    the legs and the model rows it was planned on.

    Attributes:
        legs: The legs it was planned for.
        rows: The motion in the model's coordinates.
    """

    legs: PlanarLegs
    rows: PlanarRows


def planar_gait(
    params: ParameterSet,
    feet_l_an_m: float,
    steps: int,
    step_length_m: float | None = None,
    step_period_s: float | None = None,
    double_support_s: float | None = None,
) -> PlanarFileGait:
    """Seed 000's gait of a planar robot file's ``[walk]``, at the physics rate.

    ``com_height`` is the hip height, ``foot_lift`` the ankle's rise at the swing apex,
    ``trunk_pitch`` (optional, 0) the trunk's lean; the toe-off and heel-strike angles are
    the robot file's (``[walk]``, optional) or the defaults' ``[planar_walk]``, which gives
    the rest of Table 4.1 (apex time and place).

    Args:
        params: The robot's parameters (``[walk]``, ``[planar_walk]``, ``[simulation]``).
        feet_l_an_m: Ankle height above the sole in [m].
        steps: Number of steps.
        step_length_m: Override of the step length in [m].
        step_period_s: Override of the step period in [s].
        double_support_s: Override of the double-support time in [s].

    Raises:
        ValidationError: A value out of range (named as the gait's field).
    """
    walk, table = params.section("walk"), params.section("planar_walk")
    period = float(walk["step_period"].value) if step_period_s is None else step_period_s
    double = float(walk["double_support"].value) if double_support_s is None else double_support_s
    length = float(walk["step_length"].value) if step_length_m is None else step_length_m
    trunk = float(walk["trunk_pitch"].value) if "trunk_pitch" in walk else 0.0

    def angle(key: str) -> float:
        return float((walk[key] if key in walk else table[key]).value)

    return PlanarFileGait(
        closed_form_blends=True,
        steps=steps,
        step_length_m=length,
        period_s=period,
        double_support_ratio=double / period,
        apex_time_ratio=float(table["apex_time_ratio"].value),
        apex_forward_ratio=float(table["apex_forward_ratio"].value),
        apex_height_m=feet_l_an_m + float(walk["foot_lift"].value),
        hip_height_m=float(walk["com_height"].value),
        toe_off_angle_rad=angle("toe_off_angle"),
        heel_strike_angle_rad=angle("heel_strike_angle"),
        rate_hz=1.0 / params.timestep_s,
        trunk_pitch_rad=trunk,
    )


def _leg_columns(legs: PlanarLegs, side: int) -> slice:
    return slice(3 * side, 3 * side + 3)


def leg_angles(legs: PlanarLegs, pattern: PlanarPattern) -> tuple[Array, Array, Array]:
    """Planner angles, rates and accelerations of both legs, each (n, 6) (hip, knee, ankle).

    Args:
        legs: The legs.
        pattern: The planned pattern.

    Raises:
        UnreachableError: A hip-ankle distance exceeds thigh + shank.
    """
    pose, velocity, acceleration = pattern.pose, pattern.velocity, pattern.acceleration
    n = len(pose)
    q, dq, ddq = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 6))
    for side, name in enumerate(("right", "left")):
        thigh, shank, knee = legs.thigh_m[side], legs.shank_m[side], legs.knee_sign[side]
        ankle, foot = f"{name}_ankle_xz", f"{name}_foot_pitch"
        cols = _leg_columns(legs, side)
        q[:, cols] = planar_ik.leg_angles(
            thigh,
            shank,
            knee,
            pose.hip_xz,
            getattr(pose, ankle),
            getattr(pose, foot),
            pose.trunk_pitch,
            pattern.t,
            name,
        )
        rate = np.column_stack(
            [getattr(velocity, ankle) - velocity.hip_xz, getattr(velocity, foot)]
        )
        dq[:, cols] = planar_ik.leg_velocities(
            thigh, shank, q[:, cols], rate, pose.trunk_pitch, velocity.trunk_pitch
        )
        accel = np.column_stack(
            [getattr(acceleration, ankle) - acceleration.hip_xz, getattr(acceleration, foot)]
        )
        ddq[:, cols] = planar_ik.leg_accelerations(
            thigh,
            shank,
            q[:, cols],
            dq[:, cols],
            accel,
            pose.trunk_pitch,
            velocity.trunk_pitch,
            acceleration.trunk_pitch,
        )
    return q, dq, ddq


@dataclass(frozen=True)
class BaseFrame:
    """Where the base puts the hip, at one trunk pitch.

    Attributes:
        hip_xz: The hip's (x, z) at the reference slides in [m], shape (2,).
        axes: The slides' x-z axes as columns, shape (2, 2): the hip moves by
            ``axes @ (slide - slide0)``.
        anchor_from_hip_xz: The base hinge's anchor less the hip, (x, z) in [m].
        data: A scratch ``MjData`` of the model.
    """

    hip_xz: Array
    axes: Array
    anchor_from_hip_xz: Array
    data: mujoco.MjData


def base_frame(model: mujoco.MjModel, legs: PlanarLegs, pitch_rad: float) -> BaseFrame:
    """The hip and the slides' axes at the reference slides, the trunk at ``pitch_rad``.

    Args:
        model: The walk model (or its contact-free copy).
        legs: Its legs.
        pitch_rad: Trunk pitch in [rad].
    """
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[legs.base_qpos_index[2]] += legs.pitch_sign * pitch_rad
    mujoco.mj_kinematics(model, data)
    hip = np.array(data.xanchor[model.joint(legs.hip_joint).id][[0, 2]])
    ids = [int(np.flatnonzero(model.jnt_qposadr == a)[0]) for a in legs.base_qpos_index]
    axes = np.column_stack([data.xaxis[j][[0, 2]] for j in ids[:2]])
    anchor = np.array(data.xanchor[ids[2]][[0, 2]])
    return BaseFrame(hip, axes, anchor - hip, data)


def model_rows(
    model: mujoco.MjModel,
    legs: PlanarLegs,
    frame: BaseFrame,
    pattern: PlanarPattern,
    angles: tuple[Array, ...],
) -> PlanarRows:
    """The pattern and its leg angles in the model's coordinates.

    Args:
        model: The walk model.
        legs: Its legs.
        frame: The base at the pattern's trunk pitch (:func:`base_frame`).
        pattern: The pattern (constant trunk pitch).
        angles: Planner angles, rates and accelerations of the legs, each (n, 6).
    """
    q, dq, ddq = angles
    pitch = float(pattern.gait.trunk_pitch_rad)
    hip0, axes = frame.hip_xz, frame.axes
    n = q.shape[0]
    qpos = np.tile(model.qpos0, (n, 1))
    qvel, qacc = np.zeros((n, model.nv)), np.zeros((n, model.nv))
    slides = legs.base_qpos_index[:2]
    qpos[:, slides] += np.linalg.solve(axes, (pattern.pose.hip_xz - hip0).T).T
    qpos[:, legs.base_qpos_index[2]] += legs.pitch_sign * pitch
    # The base's three joints come first: their qpos and qvel addresses are the same.
    qvel[:, slides] = np.linalg.solve(axes, pattern.velocity.hip_xz.T).T
    qacc[:, slides] = np.linalg.solve(axes, pattern.acceleration.hip_xz.T).T
    q_model = legs.to_model(q)
    dq_model, ddq_model = legs.sign * dq, legs.sign * ddq
    qpos[:, legs.qpos_index] = q_model
    qvel[:, legs.dof_index] = dq_model
    qacc[:, legs.dof_index] = ddq_model
    return PlanarRows(q_model, dq_model, ddq_model, qpos, qvel, qacc)


def planned_zmp(
    free: mujoco.MjModel,
    legs: PlanarLegs,
    frame: BaseFrame,
    pattern: PlanarPattern,
    rows: PlanarRows,
) -> PlanarZmp:
    """The plan's own ZMP from the model's inverse dynamics, and its support (module notes).

    Args:
        free: The walk model with contacts off (:func:`contact_free`).
        legs: Its legs.
        frame: The base of ``free`` at the pattern's trunk pitch (:func:`base_frame`).
        pattern: The pattern.
        rows: The motion in the model's coordinates.
    """
    rows_model = (rows.qpos, rows.qvel, rows.qacc)
    # The base's three dofs come first (planar_legs checks it): qpos and qvel addresses agree.
    needed = base_forces(free, rows_model, legs.base_qpos_index, frame.data)
    # The slides' forces are axesᵀ·F; the hinge's moment is about its anchor, a fixed point of
    # the trunk at its constant pitch: moved to the hip, M_hip = M_a + (r_z F_x - r_x F_z).
    force = np.asarray(np.linalg.solve(frame.axes.T, needed[:, :2].T).T, dtype=float)
    r = frame.anchor_from_hip_xz
    moment = legs.pitch_sign * needed[:, 2] + r[1] * force[:, 0] - r[0] * force[:, 1]
    return plan_zmp(legs.feet, pattern, force[:, 0], force[:, 1], moment)


def _reach_error(legs: PlanarLegs, gait: PlanarGait, error: UnreachableError) -> Exception:
    return step_too_long(legs.feet, gait, lambda pattern: leg_angles(legs, pattern), error)


def _check_reach(legs: PlanarLegs, gait: PlanarGait) -> None:
    """Raise the step error (with the longest step that fits) where the legs cannot reach."""
    try:
        leg_angles(legs, plan_pattern(legs.feet, gait))
    except UnreachableError as error:
        raise _reach_error(legs, gait, error) from error


def standing_rows(model: mujoco.MjModel, legs: PlanarLegs, gait: PlanarGait) -> PlanarRows:
    """The walk's first sample, the robot standing on both feet, in the model's coordinates.

    Args:
        model: The walk model.
        legs: Its legs.
        gait: The gait (its hip height and trunk pitch; the pattern starts at rest).

    Raises:
        UnreachableError: The hip is too high for the legs.
    """
    whole = plan_pattern(legs.feet, gait.with_options(steps=2, rate_hz=SEARCH_RATE_HZ))
    first = [
        PlanarPose(**{f.name: getattr(pose, f.name)[:1] for f in fields(PlanarPose)})
        for pose in (whole.pose, whole.velocity, whole.acceleration)
    ]
    pattern = replace(whole, t=whole.t[:1], pose=first[0], velocity=first[1], acceleration=first[2])
    frame = base_frame(model, legs, gait.trunk_pitch_rad)
    rows = model_rows(model, legs, frame, pattern, leg_angles(legs, pattern))
    return PlanarRows(
        q=rows.q[:1],
        dq=np.zeros_like(rows.dq[:1]),
        ddq=np.zeros_like(rows.ddq[:1]),
        qpos=rows.qpos[:1],
        qvel=np.zeros_like(rows.qvel[:1]),
        qacc=np.zeros_like(rows.qacc[:1]),
    )


def _min_margin(
    model: mujoco.MjModel, legs: PlanarLegs, frame: BaseFrame, feet: PlanarPattern, gait: PlanarGait
) -> float:
    """Smallest planned ZMP margin in [m]; NaN for a gait the legs cannot follow.

    ``feet`` is a pattern of the same gait but for x_sd, x_ed: its feet are kept.
    """
    pattern = with_hip_ratios(feet, gait.x_sd_ratio, gait.x_ed_ratio)

    def zmp() -> PlanarZmp:
        rows = model_rows(model, legs, frame, pattern, leg_angles(legs, pattern))
        legs.check_limits(rows.q, pattern.t)
        return planned_zmp(model, legs, frame, pattern, rows)

    return margin_or_nan(zmp)


def _lowest_ratio(reach_m: float, step_m: float) -> float:
    """The lowest x_sd (x_ed) / D_s searched: the hip at most the toe (heel) ahead of (behind)
    the stance ankle, on the coarse grid, above -1."""
    steps = math.floor(min(reach_m / step_m, 0.95) / GRID_STEP + 1e-9)
    return -steps * GRID_STEP if steps else 0.0


def _feet_key(gait: PlanarGait) -> tuple[float, ...]:
    """What the feet's pattern of a gait depends on (not the hip's ratios or height)."""
    return (
        gait.step_length_m,
        gait.period_s,
        gait.double_support_ratio,
        gait.apex_time_ratio,
        gait.apex_forward_ratio,
        gait.apex_height_m,
        gait.toe_off_angle_rad,
        gait.heel_strike_angle_rad,
        gait.rate_hz,
        float(gait.steps),
    )


def plan_planar(
    model: mujoco.MjModel, legs: PlanarLegs, gait: PlanarGait, choose_hip: bool = True
) -> PlanarFilePlan:
    """Plan a planar model-file walk (module notes).

    Args:
        model: The walk model.
        legs: Its legs.
        gait: The gait (at the physics rate).
        choose_hip: Search x_sd, x_ed for the largest smallest ZMP margin; False keeps the
            gait's.

    Raises:
        ValidationError: The step is too long for the legs (names the longest that fits),
            or no x_sd, x_ed gives a gait the legs follow.
        UnreachableError: The hip is too high for the legs even for short steps.
        JointLimitError: A planned joint angle leaves the model's range.
    """
    start = time.perf_counter()
    free = contact_free(model)
    frame = base_frame(free, legs, gait.trunk_pitch_rad)
    hip: HipChoice | None = None
    if choose_hip:
        search = gait.with_options(steps=min(gait.steps, SEARCH_STEPS))
        feet = plan_pattern(legs.feet, search.with_options(rate_hz=SEARCH_RATE_HZ))
        feet_of = {_feet_key(search): feet}

        def margin(g: PlanarGait) -> float:
            # The search changes x_sd, x_ed only; a refused search probes other steps, lifts
            # and periods (what would reach), whose feet are planned anew.
            key = _feet_key(g)
            if key not in feet_of:
                feet_of[key] = plan_pattern(legs.feet, g)
            return _min_margin(free, legs, frame, feet_of[key], g)

        try:
            hip = search_hip_ratios(
                search,
                margin,
                grid_step=GRID_STEP,
                refine_step=REFINE_STEP,
                search_rate_hz=SEARCH_RATE_HZ,
                x_sd_min=_lowest_ratio(legs.feet.l_af, gait.step_length_m),
                x_ed_min=_lowest_ratio(legs.feet.l_ab, gait.step_length_m),
            )
        except ValidationError:
            _check_reach(legs, gait)  # a step too long says so, with the longest that fits
            raise
        gait = hip.gait(gait)
    pattern = plan_pattern(legs.feet, gait)
    try:
        angles = leg_angles(legs, pattern)
    except UnreachableError as error:
        raise _reach_error(legs, gait, error) from error
    rows = model_rows(model, legs, frame, pattern, angles)
    legs.check_limits(rows.q, pattern.t)
    zmp = planned_zmp(free, legs, frame, pattern, rows)
    data = mujoco.MjData(model)
    data.qpos[:] = rows.qpos[0]
    mujoco.mj_kinematics(model, data)
    hinge = int(np.flatnonzero(model.jnt_qposadr == legs.base_qpos_index[2])[0])
    trunk = model.jnt_bodyid[hinge]
    height = np.full(pattern.t.shape[0], float(data.xpos[trunk, 2]))
    slide_x = int(legs.base_qpos_index[0])
    return PlanarFilePlan(
        gait=gait,
        feet=legs.feet,
        pattern=pattern,
        q=rows.q,
        dq=rows.dq,
        zmp=zmp,
        hip=hip,
        trunk_height_m=height,
        distance_m=float(rows.qpos[-1, slide_x] - rows.qpos[0, slide_x]),
        plan_wall_s=time.perf_counter() - start,
        legs=legs,
        rows=rows,
    )
