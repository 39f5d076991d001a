"""A plan's feed-forward joint torques against the torque limits in force.

A robot file's walk plans a motion, then computes the joint torques that motion needs
(inverse dynamics of the plan, the trunk carried by the planned stance soles). Each joint's
peak of those torques is set against its limit in force: the robot file's ``[drive]``
``torque_limit``, else the model's effort (the actuator force range MuJoCo clamps at).
:func:`refuse_over_limit` refuses a plan whose peak exceeds a limit, before anything is
simulated: a motor cannot give what the plan needs, so the walk would saturate and fall.

This module only compares; the torques come from the walk methods
(:mod:`biped.robots.model_file.walk3d`, :mod:`biped.robots.model_file.planar_walk`) and from
:func:`biped.robots.model_file.plan_torques.plan_torques_nm` (``biped gait file``,
``biped robot check``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError, ValidationError

__all__ = ["JointTorque", "TorqueLimitError", "joint_torques", "refuse_over_limit"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class JointTorque:
    """One leg joint's peak feed-forward torque of a plan and its limit.

    Attributes:
        joint: The joint.
        peak_nm: Largest feed-forward torque magnitude of the plan in [N·m].
        limit_nm: The torque limit in force in [N·m], > 0.
    """

    joint: str
    peak_nm: float
    limit_nm: float

    def __post_init__(self) -> None:
        if not self.limit_nm > 0:
            raise ValidationError(f"{self.joint} torque limit", self.limit_nm, "> 0 N*m")

    @property
    def ratio(self) -> float:
        """Peak over limit (> 1: the plan needs more than the motor gives)."""
        return self.peak_nm / self.limit_nm


def joint_torques(
    joints: Sequence[str], torques_nm: Array, limits_nm: Array
) -> tuple[JointTorque, ...]:
    """Each joint's peak torque of a plan against its limit.

    Args:
        joints: The joints, in the columns' order.
        torques_nm: The plan's feed-forward torques in [N·m], shape (n, k).
        limits_nm: Each joint's limit in force in [N·m], shape (k,).
    """
    peaks = np.abs(np.asarray(torques_nm, dtype=float)).max(axis=0)
    return tuple(
        JointTorque(name, float(peaks[j]), float(limits_nm[j])) for j, name in enumerate(joints)
    )


class TorqueLimitError(BipedError):
    """A plan needs more feed-forward torque of a joint than its limit in force.

    Args:
        robot: The robot's name.
        joint: The joint most over its limit.
        peak_nm: The plan's peak torque of it in [N·m].
        limit_nm: Its limit in force in [N·m].
        planar: Whether the walk is planar (no ZMP inset to name).

    Attributes:
        joint: The joint most over its limit.
        peak_nm: The plan's peak torque of it in [N·m].
        limit_nm: Its limit in force in [N·m].
    """

    def __init__(
        self, robot: str, joint: str, peak_nm: float, limit_nm: float, planar: bool = False
    ) -> None:
        self.joint = joint
        self.peak_nm = peak_nm
        self.limit_nm = limit_nm
        # A planar walk has no ZMP inset: its ZMP stays in the sagittal plane.
        inset = "" if planar else ", for an ankle a larger [walk] zmp_inset"
        super().__init__(
            f"{robot}'s plan needs {peak_nm:.1f} N*m of {joint}, over its {limit_nm:.1f} N*m "
            f"torque limit ({100 * peak_nm / limit_nm:.0f} %): plan less (a longer "
            f"--step-period, a shorter --step-length, another [walk] com_height{inset}), or "
            f"raise [drive.{joint}] torque_limit if the motor can; --force goes on with it anyway"
        )


def refuse_over_limit(robot: str, needs: Sequence[JointTorque], planar: bool = False) -> None:
    """Refuse a plan whose peak torque exceeds a joint's limit (the one most over it named).

    Args:
        robot: The robot's name.
        needs: Each joint's peak and limit (:func:`joint_torques`).
        planar: Whether the walk is planar (its message names no ZMP inset).

    Raises:
        TorqueLimitError: A peak over its limit.
    """
    worst = max(needs, key=lambda need: need.ratio, default=None)
    if worst is not None and worst.ratio > 1.0:
        raise TorqueLimitError(robot, worst.joint, worst.peak_nm, worst.limit_nm, planar)
