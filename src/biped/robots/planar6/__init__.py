"""planar6: the 6-DOF planar biped of seed 000 ("Design and Control of a 6 DOF Biped Robot").

The public entry of the robot (its kinematics, :mod:`biped.robots.planar6.kinematics`); the
rest of its stack lives beside it in this package: parameters (``params``), walking pattern
(``pattern``, ``gait``), MuJoCo model (``model``) and experiments (``free_walk``, ``hung``,
``hip_choice``), plots and animation, and its hardware stack (leg-board ``protocol``,
``firmware`` and ``c_firmware``, the PC ``program`` over ``board_link``, ``latency``).
"""

from __future__ import annotations

from biped.robots.planar6.kinematics import (
    JOINTS,
    Planar6Frames,
    Planar6Params,
    Planar6Pose,
    check_joint_limits,
    forward_kinematics,
    inverse_kinematics,
    joint_accelerations,
    joint_velocities,
    leg_jacobian,
    thesis_angles,
)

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
