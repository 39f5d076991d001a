"""Analytic inverse kinematics of a planar two-link leg with a foot (seed 000, eqs. 3.14-3.35).

One leg is a hip, a knee and an ankle hinge about the same axis (y), a thigh of length
``thigh_m`` from hip to knee and a shank of ``shank_m`` from knee to ankle; any lengths. All
angles are pitches about +y (:mod:`biped.gait.planar_pose`): link pitches are absolute, joint
angles relative, all zero with the leg straight down, the foot flat and the trunk upright:

- hip = thigh pitch - trunk pitch,
- knee = shank pitch - thigh pitch (flexion > 0 bends the knee forward of the hip-ankle
  line with ``knee_sign = +1``; ``-1`` picks the other branch, a knee behind that line),
- ankle = foot pitch - shank pitch.

The joint rates solve J·q̇ = ẋ and J·q̈ = ẍ - J̇·q̇ with the leg Jacobian (not the thesis'
closed forms, eqs. 3.31/3.35, which divide by β₂ and β₄ and are singular where those vanish;
J is singular only with a straight knee). This module needs numpy only.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped.errors import UnreachableError

__all__ = [
    "REACH_SLACK_M",
    "leg_accelerations",
    "leg_angles",
    "leg_jacobian",
    "leg_velocities",
    "solve_leg",
]

Array = NDArray[np.float64]

REACH_SLACK_M = 1e-12
"""Reach is checked with this slack so that a fully stretched leg sampled exactly at the
limit does not fail on rounding [m]."""


def _down(pitch: Array) -> Array:
    """Unit vector of a downward link with the given pitch, (n, 2) as (x, z)."""
    return np.column_stack([-np.sin(pitch), -np.cos(pitch)])


def leg_angles(
    thigh_m: float,
    shank_m: float,
    knee_sign: int,
    hip_xz: Array,
    ankle_xz: Array,
    foot_pitch: Array,
    trunk_pitch: Array,
    t_s: Array,
    leg: str,
) -> Array:
    """(hip, knee, ankle) angles of one leg in [rad], shape (n, 3) (module notes).

    Args:
        thigh_m: Hip to knee in [m].
        shank_m: Knee to ankle in [m].
        knee_sign: +1 or -1, the knee's branch.
        hip_xz: Hip positions in [m], shape (n, 2).
        ankle_xz: Ankle positions in [m], shape (n, 2).
        foot_pitch: Foot pitches in [rad], shape (n,).
        trunk_pitch: Trunk pitches in [rad], shape (n,) or scalar.
        t_s: Sample times in [s], shape (n,), for the error message.
        leg: The leg's name, for the error message.

    Raises:
        UnreachableError: A hip-ankle distance exceeds thigh + shank.
    """
    d = ankle_xz - hip_xz
    reach = np.hypot(d[:, 0], d[:, 1])
    longest = thigh_m + shank_m
    bad = np.flatnonzero(reach > longest + REACH_SLACK_M)
    if bad.size:
        i = int(bad[0])
        raise UnreachableError(float(t_s[i]), leg, float(reach[i]), longest)
    # Law of cosines, as D_r of eq. (3.16); the sign picks the knee branch.
    cos_knee = (reach**2 - thigh_m**2 - shank_m**2) / (2.0 * thigh_m * shank_m)
    knee = knee_sign * np.arccos(np.clip(cos_knee, -1.0, 1.0))
    # Pitch of the hip-ankle line, then the thigh by the triangle's angle at the hip.
    line_pitch = np.arctan2(-d[:, 0], -d[:, 1])
    thigh_pitch = line_pitch - np.arctan2(shank_m * np.sin(knee), thigh_m + shank_m * np.cos(knee))
    hip = thigh_pitch - trunk_pitch
    ankle = foot_pitch - (thigh_pitch + knee)
    return np.column_stack([hip, knee, ankle])


def leg_jacobian(thigh_m: float, shank_m: float, q_leg: Array, trunk_pitch: object) -> Array:
    """Jacobian of (ankle x - hip x, ankle z - hip z, foot pitch) w.r.t. (hip, knee, ankle).

    Args:
        thigh_m: Hip to knee in [m].
        shank_m: Knee to ankle in [m].
        q_leg: (hip, knee, ankle) angles in [rad], shape (n, 3).
        trunk_pitch: Trunk pitch in [rad], scalar or (n,).

    Returns:
        Shape (n, 3, 3); rows in [m/rad] for positions and [1] for the pitch.
    """
    thigh_pitch = np.asarray(trunk_pitch, dtype=float) + q_leg[:, 0]
    shank_pitch = thigh_pitch + q_leg[:, 1]
    n = q_leg.shape[0]
    jac = np.zeros((n, 3, 3))
    # d = thigh * down(a1) + shank * down(a2), d/da down(a) = (-cos a, sin a).
    jac[:, 0, 0] = -thigh_m * np.cos(thigh_pitch) - shank_m * np.cos(shank_pitch)
    jac[:, 1, 0] = thigh_m * np.sin(thigh_pitch) + shank_m * np.sin(shank_pitch)
    jac[:, 0, 1] = -shank_m * np.cos(shank_pitch)
    jac[:, 1, 1] = shank_m * np.sin(shank_pitch)
    jac[:, 2, :] = 1.0
    return jac


def solve_leg(jac: Array, rhs: Array) -> Array:
    """Solve J·x = rhs for stacked leg Jacobians, (n, 3, 3) and (n, 3) → (n, 3).

    J is block lower-triangular (the ankle angle moves only the foot pitch), so the 2×2
    position block is solved by Cramer's rule and the ankle follows from the pitch row; this
    is the same solution as ``np.linalg.solve`` at a fraction of the cost.

    Args:
        jac: Leg Jacobians, shape (n, 3, 3).
        rhs: Right-hand sides, shape (n, 3).
    """
    a, b, c, d = jac[:, 0, 0], jac[:, 0, 1], jac[:, 1, 0], jac[:, 1, 1]
    det = a * d - b * c
    first = (rhs[:, 0] * d - b * rhs[:, 1]) / det
    second = (a * rhs[:, 1] - c * rhs[:, 0]) / det
    return np.column_stack([first, second, rhs[:, 2] - first - second])


def leg_velocities(
    thigh_m: float,
    shank_m: float,
    q_leg: Array,
    task_rate: Array,
    trunk_pitch: object,
    trunk_rate: Array,
) -> Array:
    """(hip, knee, ankle) rates of one leg from J·q̇ = ẋ, in [rad/s], shape (n, 3).

    Args:
        thigh_m: Hip to knee in [m].
        shank_m: Knee to ankle in [m].
        q_leg: (hip, knee, ankle) angles in [rad], shape (n, 3).
        task_rate: Rates of (ankle x - hip x, ankle z - hip z, foot pitch), shape (n, 3).
        trunk_pitch: Trunk pitch in [rad], scalar or (n,).
        trunk_rate: Trunk pitch rate in [rad/s], shape (n,).
    """
    jac = leg_jacobian(thigh_m, shank_m, q_leg, trunk_pitch)
    # The trunk's own pitch rate moves the leg as a rotation of the hip joint would.
    rhs = task_rate - jac[:, :, 0] * trunk_rate[:, None]
    return solve_leg(jac, rhs)


def leg_accelerations(
    thigh_m: float,
    shank_m: float,
    q_leg: Array,
    dq_leg: Array,
    task_acceleration: Array,
    trunk_pitch: object,
    trunk_rate: Array,
    trunk_acceleration: Array,
) -> Array:
    """(hip, knee, ankle) accelerations from J·q̈ = ẍ - J̇·q̇, in [rad/s²], shape (n, 3).

    Args:
        thigh_m: Hip to knee in [m].
        shank_m: Knee to ankle in [m].
        q_leg: (hip, knee, ankle) angles in [rad], shape (n, 3).
        dq_leg: Their rates in [rad/s], shape (n, 3).
        task_acceleration: Accelerations of (ankle x - hip x, ankle z - hip z, foot pitch),
            shape (n, 3).
        trunk_pitch: Trunk pitch in [rad], scalar or (n,).
        trunk_rate: Trunk pitch rate in [rad/s], shape (n,).
        trunk_acceleration: Trunk pitch acceleration in [rad/s²], shape (n,).
    """
    jac = leg_jacobian(thigh_m, shank_m, q_leg, trunk_pitch)
    thigh_pitch = np.asarray(trunk_pitch, dtype=float) + q_leg[:, 0]
    shank_pitch = thigh_pitch + q_leg[:, 1]
    thigh_rate = trunk_rate + dq_leg[:, 0]
    shank_rate = thigh_rate + dq_leg[:, 1]
    # J̇·q̇ for the position rows: the centripetal terms of the two links.
    centripetal = -(
        thigh_m * _down(thigh_pitch) * thigh_rate[:, None] ** 2
        + shank_m * _down(shank_pitch) * shank_rate[:, None] ** 2
    )
    rhs = task_acceleration.copy()
    rhs[:, :2] -= centripetal
    rhs = rhs - jac[:, :, 0] * trunk_acceleration[:, None]
    return solve_leg(jac, rhs)
