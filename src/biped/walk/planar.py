"""Seed 000's planar spline method, the part every planar robot walks by alike.

The pattern (:mod:`biped.gait.planar_pattern`: foot and hip splines), the legs' analytic IK
(:mod:`biped.gait.planar_ik`) and the hip's x_sd, x_ed search for ZMP margin
(:mod:`biped.gait.planar_hip`) are planned on what a planar robot provides: its feet
(``l_an``, ``l_af``, ``l_ab``), its legs' lengths, its joints' signs and zeros and its trunk
pitch. This module turns such a plan into what the runner and the controllers need, one way
for every planar robot (planar6, a planar model file):

- :class:`PlanarPlan`, the one plan record (pattern, joint references, the plan's ZMP, the
  hip search), and its :meth:`~PlanarPlan.planned_walk`, the runner's
  :class:`~biped.sim.walk_runner.PlannedWalk`;
- :func:`flat_feet`, where the plan has each foot flat on the floor and at rest (the slip);
- :func:`contact_free` and :func:`stance_feedforward`, the joint torques of the planned
  motion with the trunk carried by the planned stance feet (:mod:`biped.sim.planar_stance`);
- :func:`base_forces` and :func:`plan_zmp`, the plan's own ZMP: the force and moment the
  base needs for the planned motion (the model's inverse dynamics), which the floor must
  supply, and the support interval of the planned feet;
- :func:`margin_or_nan`, a gait's smallest planned margin for the hip search, NaN for one
  the legs cannot follow.

A step the legs cannot reach is refused by :func:`biped.gait.planar_pattern.step_too_long`
(pure planning, no model).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import JointLimitError, UnreachableError, ValidationError
from biped.gait.planar_hip import HipChoice, PlanarZmp, support_interval, zmp_from_base_force
from biped.gait.planar_pattern import FootGeometry, PlanarGait, PlanarPattern
from biped.sim.planar_stance import stance_torques
from biped.sim.walk_runner import IntervalSupport, PlannedWalk

__all__ = [
    "FLAT_TOLERANCE",
    "PlanarPlan",
    "base_forces",
    "contact_free",
    "flat_feet",
    "margin_or_nan",
    "plan_zmp",
    "stance_feedforward",
]

Array = NDArray[np.float64]

FLAT_TOLERANCE = 1e-9
"""A planned foot is flat and down when its pitch [rad] and its ankle's height above
``l_an`` [m] are both below this."""


def flat_feet(pattern: PlanarPattern, l_an_m: float) -> NDArray[np.bool_]:
    """Whether the plan has the right, left foot flat on the floor at rest, shape (n, 2).

    Args:
        pattern: The planned pattern.
        l_an_m: The feet's ankle height above the sole in [m].
    """
    pose = pattern.pose
    return np.column_stack(
        [
            (np.abs(pitch) < FLAT_TOLERANCE) & (np.abs(ankle[:, 1] - l_an_m) < FLAT_TOLERANCE)
            for ankle, pitch in (
                (pose.right_ankle_xz, pose.right_foot_pitch),
                (pose.left_ankle_xz, pose.left_foot_pitch),
            )
        ]
    )


@dataclass(frozen=True)
class PlanarPlan:
    """A planar walk planned by seed 000's method: the one plan record of every planar robot.

    A robot's own plan may add what only it keeps (a subclass: planar6's joint trajectory
    and summary, a model file's legs and model rows); the runner, the feed-forward and the
    report read these fields.

    Attributes:
        gait: The gait planned (its x_sd, x_ed the ones used).
        feet: The robot's feet (``l_an``, ``l_af``, ``l_ab`` in [m]).
        pattern: Feet and hip in task space.
        q: Joint references in the robot's joint order in [rad], shape (n, k).
        dq: Their rates in [rad/s], shape (n, k).
        zmp: The plan's own ZMP and its support interval.
        hip: The hip search this plan made (None where the gait's x_sd, x_ed were kept or
            were chosen before).
        trunk_height_m: Planned height of the trunk's reference point in [m], shape (n,).
        distance_m: Distance the plan walks in [m].
        plan_wall_s: Wall-clock time of the planning in [s].
    """

    gait: PlanarGait
    feet: FootGeometry
    pattern: PlanarPattern
    q: Array
    dq: Array
    zmp: PlanarZmp
    hip: HipChoice | None
    trunk_height_m: Array
    distance_m: float
    plan_wall_s: float

    @property
    def t(self) -> Array:
        """Sample times in [s], shape (n,)."""
        return self.pattern.t

    def planned_walk(self) -> PlannedWalk:
        """The runner's record of this plan (its steps: start, end and foot of each)."""
        knots = self.pattern.foot_knots
        return PlannedWalk(
            t=self.pattern.t,
            q=self.q,
            trunk_height_m=self.trunk_height_m,
            zmp_m=self.zmp.zmp_x_m,
            margin_m=self.zmp.margin_m,
            support=IntervalSupport(self.zmp.support_m),
            feet_down=flat_feet(self.pattern, self.feet.l_an),
            step_ends_s=tuple(float(k.t_s[-1]) for k in knots),
            step_feet=tuple(k.foot for k in knots),
            step_starts_s=tuple(float(k.t_s[0]) for k in knots),
            distance_m=self.distance_m,
        )


def contact_free(model: mujoco.MjModel, frictionless: bool = False) -> mujoco.MjModel:
    """A copy of a model with contacts switched off, for its inverse dynamics.

    Args:
        model: The walk model (not changed).
        frictionless: Also zero the joints' Coulomb friction (for a feed-forward whose
            voltage adds its own friction term,
            :func:`biped.sim.mujoco_control.feedforward_voltage`).
    """
    free = copy.copy(model)
    free.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    if frictionless:
        free.dof_frictionloss[:] = 0.0
    return free


def stance_feedforward(
    free: mujoco.MjModel,
    rows: tuple[Array, Array, Array],
    feet: list[int],
    pattern: PlanarPattern,
    zmp: PlanarZmp,
    dofs: NDArray[np.intp],
    every: int = 1,
) -> Array:
    """Joint torques of the planned motion with the trunk carried by the stance feet.

    The inverse dynamics runs at every ``every``-th sample and the last, linear between
    (every sample when 1).

    Args:
        free: The walk model with contacts off (:func:`contact_free`).
        rows: The model's ``qpos``, ``qvel``, ``qacc`` of the planned motion, each (n, ·).
        feet: Body ids of the right and left foot.
        pattern: The planned pattern (its ankles, for the double-support split).
        zmp: The plan's ZMP and the feet it has down.
        dofs: ``qvel`` address of each driven joint, shape (k,).
        every: Samples between two inverse dynamics, >= 1.

    Returns:
        Joint torques in [N·m], shape (n, k).

    Raises:
        ValidationError: ``every`` below 1.
    """
    if every < 1:
        raise ValidationError("every", every, "at least 1 sample")
    pose = pattern.pose
    ankles = (pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0])
    if every == 1:
        return stance_torques(free, rows, feet, zmp.feet_down, zmp.zmp_x_m, ankles, dofs)
    n = rows[0].shape[0]
    k = np.unique(np.append(np.arange(0, n, every), n - 1))
    sparse = stance_torques(
        free,
        (rows[0][k], rows[1][k], rows[2][k]),
        feet,
        zmp.feet_down[k],
        zmp.zmp_x_m[k],
        (ankles[0][k], ankles[1][k]),
        dofs,
    )
    return np.column_stack([np.interp(np.arange(n), k, column) for column in sparse.T])


def base_forces(
    free: mujoco.MjModel,
    rows: tuple[Array, Array, Array],
    base_dofs: NDArray[np.intp] | list[int],
    data: mujoco.MjData | None = None,
) -> Array:
    """The generalised force the planned motion needs at the base's three dofs.

    What the floor must supply for the motion: ``mj_inverse`` on the model with contacts off,
    read at the base's slide x, slide z and pitch hinge.

    Args:
        free: The walk model with contacts off (:func:`contact_free`).
        rows: The model's ``qpos``, ``qvel``, ``qacc`` of the planned motion, each (n, ·).
        base_dofs: ``qvel`` addresses of the slide x, the slide z and the hinge, (3,).
        data: A scratch ``MjData`` of ``free`` (a new one when None).

    Returns:
        Force x, force z in [N] and the hinge's moment in [N·m], shape (n, 3).
    """
    data = mujoco.MjData(free) if data is None else data
    qpos, qvel, qacc = rows
    needed = np.empty((qpos.shape[0], 3))
    for k in range(qpos.shape[0]):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(free, data)
        needed[k] = data.qfrc_inverse[base_dofs]
    return needed


def plan_zmp(
    feet: FootGeometry,
    pattern: PlanarPattern,
    force_x_n: Array,
    force_z_n: Array,
    moment_y_nm: Array,
) -> PlanarZmp:
    """The plan's ZMP from the force and moment about the hip the floor must supply, and
    the support interval of its feet (:mod:`biped.gait.planar_hip`).

    Args:
        feet: The robot's feet.
        pattern: The planned pattern (its hip and feet).
        force_x_n: Horizontal force in [N], shape (n,).
        force_z_n: Vertical force in [N], shape (n,), > 0.
        moment_y_nm: Moment about +y through the hip in [N·m], shape (n,).
    """
    zmp = zmp_from_base_force(force_x_n, force_z_n, moment_y_nm, pattern.pose.hip_xz)
    support, down = support_interval(feet, pattern)
    return PlanarZmp(pattern.t, zmp, support, down)


def margin_or_nan(zmp_of: Callable[[], PlanarZmp]) -> float:
    """A gait's smallest planned ZMP margin in [m]; NaN for one the legs cannot follow.

    Args:
        zmp_of: Plans the gait and returns its ZMP; raises :class:`UnreachableError` or
            :class:`JointLimitError` where the legs cannot follow it.
    """
    try:
        return zmp_of().min_margin_m
    except (UnreachableError, JointLimitError):
        return math.nan
