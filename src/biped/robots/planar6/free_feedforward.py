"""Feed-forward of the free planar6: the joint torques of its planned motion on the floor.

The free model's inverse dynamics (contacts and the Coulomb constraint off: the voltage's
explicit friction term, :func:`biped.sim.mujoco_control.feedforward_voltage`, takes it) on the
planned motion gives the generalised force it needs; its three trunk components are carried
by the planned stance feet (:func:`biped.sim.planar_stance.stance_torques`, any planar
biped's), in double support split by where the planned ZMP lies between the ankles, and the
joints supply the rest. :func:`flat_feet` says where the plan has each foot flat and at
rest (for the slip).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.robots.planar6.gait import Planar6Walk
from biped.robots.planar6.hip_choice import Planar6Zmp, free_coordinates
from biped.robots.planar6.model import planar6_names
from biped.sim.planar_stance import stance_torques

__all__ = ["feedforward_torques", "flat_feet"]

Array = NDArray[np.float64]


def feedforward_torques(
    walk: Planar6Walk, model: mujoco.MjModel, planned: Planar6Zmp, dofs: NDArray[np.intp]
) -> Array:
    """Joint torques of the planned motion with the trunk carried by the feet (module notes).

    Args:
        walk: The planned walk.
        model: The free planar6 model the walk runs on (compiled once; not changed).
        planned: The plan's ZMP and the feet it has down.
        dofs: ``qvel`` address of each joint, shape (6,).

    Returns:
        Joint torques in [N·m], shape (n, 6).
    """
    model = copy.copy(model)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    model.dof_frictionloss[:] = 0.0  # the explicit Coulomb term of feedforward_voltage
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f) for f in planar6_names(True).feet]
    ankles = (walk.pattern.pose.right_ankle_xz[:, 0], walk.pattern.pose.left_ankle_xz[:, 0])
    return stance_torques(
        model, free_coordinates(walk, model), feet, planned.feet_down, planned.zmp_x_m, ankles, dofs
    )


def flat_feet(walk: Planar6Walk) -> NDArray[np.bool_]:
    """Whether the plan has the right, left foot flat on the floor at rest, shape (n, 2).

    Args:
        walk: The planned walk.
    """
    pose, l_an = walk.pattern.pose, walk.robot.l_an
    return np.column_stack(
        [
            (np.abs(pitch) < 1e-9) & (np.abs(ankle[:, 1] - l_an) < 1e-9)
            for ankle, pitch in (
                (pose.right_ankle_xz, pose.right_foot_pitch),
                (pose.left_ankle_xz, pose.left_foot_pitch),
            )
        ]
    )
