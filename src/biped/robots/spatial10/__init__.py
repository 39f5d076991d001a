"""spatial10: the 10-DOF 3D biped of seed 001 ("Stable Walking Control of Biped Robot", 2008).

The public entry of the robot; the parts live in their own modules:

- :mod:`biped.robots.spatial10.params`: Table 4.1 (``spatial10.toml``), the joint order
  θ1…θ10 → :data:`JOINTS`, the axes and the sign map to our world frame (x forward, y left,
  z up), joint ranges;
- :mod:`biped.robots.spatial10.fk`: forward kinematics (2.1)-(2.18) and the COM (2.19)-(2.23);
- :mod:`biped.robots.spatial10.ik`: solid-geometry inverse kinematics (4.1)-(4.29) and joint
  rates from the analytic leg Jacobians.

Example:
    >>> import numpy as np
    >>> from biped.robots import spatial10
    >>> params = spatial10.Spatial10Params.load()
    >>> q = spatial10.inverse_kinematics(
    ...     params, [0.0], (0.0, 0.0, 0.5), (0.0, -0.1, 0.0), (0.0, 0.1, 0.0)
    ... )
    >>> np.round(np.degrees(q[0, :5]), 2).tolist()
    [26.77, 0.0, 53.53, -0.0, 26.77]
"""

from __future__ import annotations

from biped.robots.spatial10.fk import Spatial10Pose, center_of_mass, forward_kinematics
from biped.robots.spatial10.ik import (
    inverse_kinematics,
    joint_velocities,
    support_leg_ik,
    swing_leg_ik,
)
from biped.robots.spatial10.params import (
    JOINT_AXES,
    JOINT_SIGNS,
    JOINTS,
    LEFT_LEG,
    MASS_POINTS,
    RIGHT_LEG,
    Leg,
    Spatial10Params,
    check_joint_limits,
)

__all__ = [
    "JOINTS",
    "JOINT_AXES",
    "JOINT_SIGNS",
    "LEFT_LEG",
    "MASS_POINTS",
    "RIGHT_LEG",
    "Leg",
    "Spatial10Params",
    "Spatial10Pose",
    "center_of_mass",
    "check_joint_limits",
    "forward_kinematics",
    "inverse_kinematics",
    "joint_velocities",
    "support_leg_ik",
    "swing_leg_ik",
]
