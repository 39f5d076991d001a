"""Per-joint figures of a planned walk: the extremes of its joint trajectories.

Both walk summaries (:mod:`biped.robots.planar6.gait`, :mod:`biped.robots.spatial10.gait`)
report, for every joint, the largest speed and the smallest and largest angle, and print
them as one ``joints`` mapping keyed by joint name.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from biped.gait.trajectory import JointTrajectory

__all__ = ["joint_entries", "joint_extremes", "per_joint"]

Array = NDArray[np.float64]


def per_joint(names: Sequence[str], values: Array) -> dict[str, float]:
    """One value per joint, keyed by joint name.

    Args:
        names: Joint names, length k.
        values: One value per joint, shape (k,).
    """
    return {joint: float(v) for joint, v in zip(names, values, strict=True)}


def joint_extremes(
    joints: JointTrajectory,
) -> tuple[dict[str, float], dict[str, float], dict[str, float]]:
    """Largest |q̇| in [deg/s], smallest and largest angle in [deg] of each joint.

    Args:
        joints: The joint trajectories.

    Returns:
        (max speed, min angle, max angle), each keyed by joint name.
    """
    names = joints.joints
    return (
        per_joint(names, np.degrees(np.abs(joints.dq).max(axis=0))),
        per_joint(names, np.degrees(joints.q.min(axis=0))),
        per_joint(names, np.degrees(joints.q.max(axis=0))),
    )


def joint_entries(
    max_speed_deg_s: Mapping[str, float],
    min_deg: Mapping[str, float],
    max_deg: Mapping[str, float],
    **more: Mapping[str, float],
) -> dict[str, dict[str, float]]:
    """The JSON ``joints`` mapping of a walk summary: per joint, its figures by name.

    Args:
        max_speed_deg_s: Largest |q̇| of each joint in [deg/s].
        min_deg: Smallest angle of each joint in [deg].
        max_deg: Largest angle of each joint in [deg].
        more: Further per-joint figures, listed after those three in this order.
    """
    return {
        joint: {
            "max_speed_deg_s": max_speed_deg_s[joint],
            "min_deg": min_deg[joint],
            "max_deg": max_deg[joint],
            **{name: figure[joint] for name, figure in more.items()},
        }
        for joint in max_speed_deg_s
    }
