"""planar6: the 6-DOF planar biped of seed 000 — parameters, D-H kinematics, analytic IK.

Frames and angles
-----------------
The thesis' fixed frame r is our world frame (x forward, y left, z up): its D-H row 0 twists
frame r by α = -90°, so every joint axis z_i of Table 3.1 is world +y, and frame 5 sits l3
to the left (+y) of frame 4. All our angles are rotations about +y by the right-hand rule
("pitch"): a positive pitch turns a downward-pointing link backward (-x) and lifts the heel
of a foot. Link pitches are absolute (w.r.t. the vertical); joint angles are relative:

=========  ====================================  ==================
joint      our angle                             thesis angle
=========  ====================================  ==================
r_ankle    right foot pitch - right shank pitch  θ'2  (eq. 3.22)
r_knee     right shank pitch - right thigh pitch θ3
r_hip      right thigh pitch - trunk pitch       θ4
l_hip      left thigh pitch - trunk pitch        -θ5
l_knee     left shank pitch - left thigh pitch   θ6
l_ankle    left foot pitch - left shank pitch    -θ7
=========  ====================================  ==================

The right foot pitch is θ1 (the D-H chain's base angle). The thesis' left sole angle θ8 of
eq. (3.24) comes out as minus our left foot pitch: fed the same constraint values as θ1
(eqs. 4.13 and 4.19 are identical), the thesis' left foot would roll the wrong way, so we
give both feet the same signed pitch and do not use (3.24) literally.

All six angles are zero when the robot stands straight with its feet flat and trunk upright.
The knee bends forward of the hip-ankle line (flexion positive) with ``knee_sign = +1``;
``knee_sign = -1`` selects the branch that eq. (3.16), sin θ3 < 0, gives when read
literally with (3.14)-(3.15): a knee behind that line.

The leg's closed-form IK and its rates are any planar biped's
(:mod:`biped.gait.planar_ik`), called here with planar6's link lengths; the D-H chain and
the thesis' angles are planar6's own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.gait import planar_ik
from biped.robots.dh import dh_transform
from biped.robots.planar6.params import JOINTS, Planar6Params, Planar6Pose, check_joint_limits

__all__ = [
    "JOINTS",
    "Planar6Frames",
    "Planar6Params",
    "Planar6Pose",
    "check_joint_limits",
    "forward_kinematics",
    "inverse_kinematics",
    "joint_accelerations",
    "joint_velocities",
    "leg_jacobian",
    "thesis_angles",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Planar6Frames:
    """Result of :func:`forward_kinematics`.

    Attributes:
        transforms: ``T_world_frame_i`` for the D-H frames 0…9 of Table 3.1, shape (n, 10, 4, 4).
            Frame 0 is the right toe, 1 the right ankle, 2 the right knee, 3 the hip, 4 the
            pelvis frame (l6 up the trunk), 5 its left twin, 6 the left hip, 7 the left knee,
            8 the left ankle and 9 the point of the left sole under the ankle.
    """

    transforms: Array

    def origin(self, frame: int) -> Array:
        """World position of a frame's origin, shape (n, 3) in [m]."""
        return self.transforms[:, frame, :3, 3]

    @property
    def trunk_pitch(self) -> Array:
        """Trunk pitch in [rad]: frame 4's x axis points up the trunk."""
        x4 = self.transforms[:, 4, :3, 0]
        return np.arctan2(x4[:, 0], x4[:, 2])

    @property
    def left_foot_pitch(self) -> Array:
        """Left foot pitch in [rad]: frame 9's x axis points from the ankle to the sole."""
        x9 = self.transforms[:, 9, :3, 0]
        return np.arctan2(-x9[:, 0], -x9[:, 2])


def thesis_angles(params: Planar6Params, q: ArrayLike, right_foot_pitch: ArrayLike) -> Array:
    """The thesis' joint variables (θ1, θ2, …, θ7) of Table 3.1 from our angles, shape (n, 7).

    θ2 is the D-H variable, not the ankle angle: θ2 = 90° - α_r - θ'2 (eq. 3.22).

    Args:
        params: Robot parameters (for α_r).
        q: Our joint angles in [rad], shape (n, 6).
        right_foot_pitch: Right foot pitch θ1 in [rad], scalar or (n,).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    theta1 = np.broadcast_to(np.asarray(right_foot_pitch, dtype=float), q.shape[:1])
    return np.column_stack(
        [
            theta1,
            np.pi / 2 - params.alpha_r - q[:, 0],
            q[:, 1],
            q[:, 2],
            -q[:, 3],
            q[:, 4],
            -q[:, 5],
        ]
    )


def forward_kinematics(
    params: Planar6Params,
    q: ArrayLike,
    right_foot_pitch: ArrayLike = 0.0,
    right_toe_xz: ArrayLike = (0.0, 0.0),
) -> Planar6Frames:
    """Frames 0…9 along the D-H chain of Table 3.1 (eqs. 3.3-3.13), from the right toe.

    Args:
        params: Robot parameters.
        q: Joint angles in [rad], shape (n, 6) in :data:`JOINTS` order.
        right_foot_pitch: Right foot pitch θ1 in [rad], scalar or (n,).
        right_toe_xz: World position of the right toe (frame 0) in [m], (2,) or (n, 2). The
            thesis puts it on the ground at x_a; a z other than 0 lifts the whole chain.

    Returns:
        The world transforms of all ten frames.
    """
    theta = thesis_angles(params, q, right_foot_pitch)
    n = theta.shape[0]
    toe = np.broadcast_to(np.asarray(right_toe_xz, dtype=float), (n, 2))
    t1, t2, t3, t4, t5, t6, t7 = theta.T
    a_r = params.alpha_r
    # Table 3.1, rows 1-9: (θ_i, d_i, a_i); every α_i is 0 after row 0.
    rows = [
        (-(np.pi - (t1 + a_r)), 0.0, params.l0),
        (t2, 0.0, params.l1),
        (-t3, 0.0, params.l2),
        (-t4, 0.0, params.l6),
        (np.full(n, np.pi), params.l3, 0.0),
        (np.zeros(n), 0.0, params.l6),
        (-t5, 0.0, params.l4),
        (t6, 0.0, params.l5),
        (-t7, 0.0, params.l_an),
    ]
    # Row 0: frame r to frame 0, a = x_a, α = -90°.
    transform = dh_transform(np.zeros(n), 0.0, toe[:, 0], -np.pi / 2)
    transform[:, 2, 3] = toe[:, 1]
    frames = np.empty((n, 10, 4, 4))
    frames[:, 0] = transform
    for i, (theta_i, d_i, a_i) in enumerate(rows, start=1):
        transform = transform @ dh_transform(theta_i, d_i, a_i, 0.0)
        frames[:, i] = transform
    return Planar6Frames(frames)


def _leg_lengths(params: Planar6Params, leg: str) -> tuple[float, float]:
    return (params.l2, params.l1) if leg == "right" else (params.l4, params.l5)


def _leg_ik(
    params: Planar6Params,
    leg: str,
    hip_xz: Array,
    ankle_xz: Array,
    foot_pitch: Array,
    trunk_pitch: Array,
    t_s: Array,
) -> Array:
    """(hip, knee, ankle) angles of one leg, shape (n, 3); eqs. (3.14)-(3.27) in our frame."""
    thigh, shank = _leg_lengths(params, leg)
    return planar_ik.leg_angles(
        thigh, shank, params.knee_sign, hip_xz, ankle_xz, foot_pitch, trunk_pitch, t_s, leg
    )


def inverse_kinematics(
    params: Planar6Params, pose: Planar6Pose, t_s: ArrayLike | None = None
) -> Array:
    """Joint angles from the hip and both ankles (eqs. 3.14-3.27, in closed form).

    Args:
        params: Robot parameters.
        pose: Hip, trunk and both feet over n samples.
        t_s: Sample times in [s] for error messages; defaults to the sample index.

    Returns:
        Joint angles in [rad], shape (n, 6), :data:`JOINTS` order.

    Raises:
        UnreachableError: A hip-ankle distance exceeds thigh + shank.
    """
    n = len(pose)
    times = np.arange(n, dtype=float) if t_s is None else np.asarray(t_s, dtype=float)
    right = _leg_ik(
        params,
        "right",
        pose.hip_xz,
        pose.right_ankle_xz,
        pose.right_foot_pitch,
        pose.trunk_pitch,
        times,
    )
    left = _leg_ik(
        params,
        "left",
        pose.hip_xz,
        pose.left_ankle_xz,
        pose.left_foot_pitch,
        pose.trunk_pitch,
        times,
    )
    return np.column_stack([right[:, ::-1], left])


def leg_jacobian(
    params: Planar6Params, leg: str, q_leg: ArrayLike, trunk_pitch: ArrayLike = 0.0
) -> Array:
    """Jacobian of (ankle x - hip x, ankle z - hip z, foot pitch) w.r.t. (hip, knee, ankle).

    Args:
        params: Robot parameters.
        leg: ``"right"`` or ``"left"``.
        q_leg: (hip, knee, ankle) angles in [rad], shape (n, 3).
        trunk_pitch: Trunk pitch in [rad], scalar or (n,).

    Returns:
        Shape (n, 3, 3); rows in [m/rad] for positions and [1] for the pitch.
    """
    if leg not in ("right", "left"):
        raise ValidationError("leg", leg, "'right' or 'left'")
    q_leg = np.atleast_2d(np.asarray(q_leg, dtype=float))
    thigh, shank = _leg_lengths(params, leg)
    return planar_ik.leg_jacobian(thigh, shank, q_leg, trunk_pitch)


def _leg_slices(leg: str) -> tuple[list[int], str, str, str]:
    if leg == "right":
        return [2, 1, 0], "right_ankle_xz", "right_foot_pitch", "right"
    return [3, 4, 5], "left_ankle_xz", "left_foot_pitch", "left"


def _task_rates(pose_rate: Planar6Pose, ankle: str, foot: str) -> Array:
    """(ankle - hip, foot pitch) rates of one leg, shape (n, 3)."""
    relative = getattr(pose_rate, ankle) - pose_rate.hip_xz
    return np.column_stack([relative, getattr(pose_rate, foot)])


def joint_velocities(
    params: Planar6Params, q: ArrayLike, pose_velocity: Planar6Pose, trunk_pitch: ArrayLike = 0.0
) -> Array:
    """Joint velocities by solving J·q̇ = ẋ for each leg (not eqs. 3.31/3.35).

    The thesis' closed forms divide by β₂ and β₄ and are singular where those vanish; J is
    singular only with a straight knee, which the reach check keeps away from.

    Args:
        params: Robot parameters.
        q: Joint angles in [rad], shape (n, 6).
        pose_velocity: Task-space velocities in [m/s] and [rad/s].
        trunk_pitch: Trunk pitch in [rad], scalar or (n,).

    Returns:
        Joint velocities in [rad/s], shape (n, 6).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    out = np.empty_like(q)
    for leg in ("right", "left"):
        cols, ankle, foot, name = _leg_slices(leg)
        thigh, shank = _leg_lengths(params, name)
        rates = _task_rates(pose_velocity, ankle, foot)
        out[:, cols] = planar_ik.leg_velocities(
            thigh, shank, q[:, cols], rates, trunk_pitch, pose_velocity.trunk_pitch
        )
    return out


def joint_accelerations(
    params: Planar6Params,
    q: ArrayLike,
    dq: ArrayLike,
    pose_velocity: Planar6Pose,
    pose_acceleration: Planar6Pose,
    trunk_pitch: ArrayLike = 0.0,
) -> Array:
    """Joint accelerations from J·q̈ = ẍ - J̇·q̇, in [rad/s²], shape (n, 6).

    Args:
        params: Robot parameters.
        q: Joint angles in [rad], shape (n, 6).
        dq: Joint velocities in [rad/s], shape (n, 6).
        pose_velocity: Task-space velocities.
        pose_acceleration: Task-space accelerations in [m/s²] and [rad/s²].
        trunk_pitch: Trunk pitch in [rad], scalar or (n,).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    dq = np.atleast_2d(np.asarray(dq, dtype=float))
    out = np.empty_like(q)
    for leg in ("right", "left"):
        cols, ankle, foot, name = _leg_slices(leg)
        thigh, shank = _leg_lengths(params, name)
        out[:, cols] = planar_ik.leg_accelerations(
            thigh,
            shank,
            q[:, cols],
            dq[:, cols],
            _task_rates(pose_acceleration, ankle, foot),
            trunk_pitch,
            pose_velocity.trunk_pitch,
            pose_acceleration.trunk_pitch,
        )
    return out
