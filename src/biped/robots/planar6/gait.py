"""planar6 joint trajectories from the walking pattern (seed 000, section 4.5, eq. 4.27).

:func:`plan_walk` runs the whole chain — splines, IK, joint velocities and accelerations from
the leg Jacobians — checks reach and joint ranges, and summarises the result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.errors import UnreachableError
from biped.gait import planar_pattern
from biped.gait.joint_extremes import joint_entries, joint_extremes, per_joint
from biped.gait.planar_pattern import step_too_long
from biped.gait.trajectory import JointTrajectory
from biped.robots.planar6 import (
    JOINTS,
    Planar6Params,
    Planar6Pose,
    check_joint_limits,
    forward_kinematics,
    inverse_kinematics,
    joint_accelerations,
    joint_velocities,
)
from biped.robots.planar6.pattern import Planar6GaitParams, Planar6Pattern, plan_pattern

__all__ = ["Planar6Walk", "WalkSummary", "plan_walk", "sole_points", "stick_points", "summarize"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class WalkSummary:
    """Figures of merit of a planned walk.

    Attributes:
        samples: Number of samples.
        duration_s: Length of the walk in [s].
        distance_m: Distance the hip travels in [m].
        max_joint_speed_deg_s: Largest |q̇| of each joint in [deg/s].
        min_deg: Smallest angle of each joint in [deg].
        max_deg: Largest angle of each joint in [deg].
        range_use_pct: Share of each joint's allowed range the walk sweeps in [%].
        limit_margin_deg: Closest approach of each joint to a limit in [deg].
        reach_margin_mm: Smallest (thigh + shank - hip-ankle distance) over both legs in [mm].
        max_penetration_mm: Deepest toe or heel below the ground in [mm] (0 when none).
    """

    samples: int
    duration_s: float
    distance_m: float
    max_joint_speed_deg_s: dict[str, float]
    min_deg: dict[str, float]
    max_deg: dict[str, float]
    range_use_pct: dict[str, float]
    limit_margin_deg: dict[str, float]
    reach_margin_mm: float
    max_penetration_mm: float

    def as_dict(self) -> dict[str, object]:
        """A JSON-ready mapping of the summary."""
        return {
            "samples": self.samples,
            "duration_s": self.duration_s,
            "distance_m": self.distance_m,
            "max_joint_speed_deg_s": max(self.max_joint_speed_deg_s.values()),
            "joints": joint_entries(
                self.max_joint_speed_deg_s,
                self.min_deg,
                self.max_deg,
                range_use_pct=self.range_use_pct,
                limit_margin_deg=self.limit_margin_deg,
            ),
            "reach_margin_mm": self.reach_margin_mm,
            "max_penetration_mm": self.max_penetration_mm,
        }


@dataclass(frozen=True)
class Planar6Walk:
    """A planned planar6 walk: task-space pattern, joint trajectories and their summary."""

    robot: Planar6Params
    pattern: Planar6Pattern
    joints: JointTrajectory
    summary: WalkSummary


def sole_points(robot: Planar6Params, ankle_xz: Array, pitch: Array) -> tuple[Array, Array]:
    """World (x, z) of the toe and the heel of a foot, each (n, 2) in [m].

    Args:
        robot: Robot parameters (foot geometry).
        ankle_xz: Ankle positions in [m], shape (n, 2).
        pitch: Foot pitches in [rad], shape (n,).
    """
    return planar_pattern.sole_points(robot, ankle_xz, pitch)


def _reach_margin_m(robot: Planar6Params, pose: Planar6Pose) -> float:
    right = np.hypot(*(pose.right_ankle_xz - pose.hip_xz).T)
    left = np.hypot(*(pose.left_ankle_xz - pose.hip_xz).T)
    return float(min(robot.l1 + robot.l2 - right.max(), robot.l4 + robot.l5 - left.max()))


def summarize(
    robot: Planar6Params, pattern: Planar6Pattern, joints: JointTrajectory
) -> WalkSummary:
    """Summary figures of a walk (see :class:`WalkSummary`).

    Args:
        robot: Robot parameters (limits, leg lengths, feet).
        pattern: The task-space pattern.
        joints: Its joint trajectories.
    """
    signs = np.array([1.0, robot.knee_sign, 1.0, 1.0, robot.knee_sign, 1.0])
    flexed = joints.q * signs
    lower, upper = np.array(robot.lower), np.array(robot.upper)
    low, high = flexed.min(axis=0), flexed.max(axis=0)
    lowest_sole = min(
        float(points[:, 1].min())
        for ankle, pitch in (
            (pattern.pose.right_ankle_xz, pattern.pose.right_foot_pitch),
            (pattern.pose.left_ankle_xz, pattern.pose.left_foot_pitch),
        )
        for points in sole_points(robot, ankle, pitch)
    )
    max_speed, min_deg, max_deg = joint_extremes(joints)
    return WalkSummary(
        samples=int(joints.t.shape[0]),
        duration_s=float(joints.t[-1]),
        distance_m=float(pattern.pose.hip_xz[-1, 0] - pattern.pose.hip_xz[0, 0]),
        max_joint_speed_deg_s=max_speed,
        min_deg=min_deg,
        max_deg=max_deg,
        range_use_pct=per_joint(JOINTS, 100.0 * (high - low) / (upper - lower)),
        limit_margin_deg=per_joint(JOINTS, np.degrees(np.minimum(low - lower, upper - high))),
        reach_margin_mm=1e3 * _reach_margin_m(robot, pattern.pose),
        max_penetration_mm=1e3 * max(0.0, -lowest_sole),
    )


def _joint_trajectory(robot: Planar6Params, pattern: Planar6Pattern) -> JointTrajectory:
    q = inverse_kinematics(robot, pattern.pose, pattern.t)
    dq = joint_velocities(robot, q, pattern.velocity)
    ddq = joint_accelerations(robot, q, dq, pattern.velocity, pattern.acceleration)
    return JointTrajectory(pattern.t, q, dq, ddq, JOINTS)


def plan_walk(
    robot: Planar6Params, gait: Planar6GaitParams, explain_reach: bool = True
) -> Planar6Walk:
    """Plan a planar6 walk end to end and check it.

    Args:
        robot: Robot parameters.
        gait: Gait parameters.
        explain_reach: On a step the legs cannot reach, search the longest step that fits
            and say so in a :class:`ValidationError`; when False, raise the IK's
            :class:`UnreachableError` at once (cheaper, for searches over many gaits).

    Returns:
        Pattern, joint trajectories and summary.

    Raises:
        ValidationError: The step is too long for the legs at this hip height (names the
            longest step that fits).
        UnreachableError: The pose is out of reach even for short steps (hip too high), or
            out of reach at all with ``explain_reach`` False.
        JointLimitError: A joint leaves its range.
    """
    pattern = plan_pattern(robot, gait)
    try:
        joints = _joint_trajectory(robot, pattern)
    except UnreachableError as error:
        if not explain_reach:
            raise
        refusal = step_too_long(
            robot, gait, lambda p: inverse_kinematics(robot, p.pose, p.t), error
        )
        if refusal is error:
            raise
        raise refusal from error
    check_joint_limits(robot, joints.q, joints.t)
    return Planar6Walk(robot, pattern, joints, summarize(robot, pattern, joints))


def stick_points(
    robot: Planar6Params,
    walk: Planar6Walk,
    samples: slice | NDArray[np.intp] | None = None,
) -> dict[str, Array]:
    """World (x, z) of the points a side-view stick figure joins, each (m, 2) in [m].

    Computed by the D-H forward kinematics from the right toe, so a drawing shows what the
    joint trajectories do, not what the pattern asked for.

    Args:
        robot: Robot parameters.
        walk: The planned walk.
        samples: The samples to compute (a slice or indices); all n when None.
    """
    rows = slice(None) if samples is None else samples
    pose = walk.pattern.pose
    pitch = pose.right_foot_pitch[rows]
    right_toe, right_heel = sole_points(robot, pose.right_ankle_xz[rows], pitch)
    frames = forward_kinematics(robot, walk.joints.q[rows], pitch, right_toe)
    xz = [0, 2]
    left_ankle = frames.origin(8)[:, xz]
    left_toe, left_heel = sole_points(robot, left_ankle, frames.left_foot_pitch)
    return {
        "right_toe": right_toe,
        "right_heel": right_heel,
        "right_ankle": frames.origin(1)[:, xz],
        "right_knee": frames.origin(2)[:, xz],
        "hip": frames.origin(3)[:, xz],
        "pelvis": frames.origin(4)[:, xz],
        "left_knee": frames.origin(7)[:, xz],
        "left_ankle": left_ankle,
        "left_toe": left_toe,
        "left_heel": left_heel,
    }
