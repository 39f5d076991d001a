"""Feed-forward of the free planar6: the joint torques of its planned motion on the floor.

The free model's inverse dynamics (contacts and the Coulomb constraint off: the voltage's
explicit friction term, :func:`biped.sim.mujoco_control.feedforward_voltage`, takes it) on the
planned motion gives the generalised force it needs; its three trunk components are carried
by the planned stance feet (:func:`biped.walk.planar.stance_feedforward`, any planar
biped's), in double support split by where the planned ZMP lies between the ankles, and the
joints supply the rest. planar6 adds only its model's coordinates of the plan
(:func:`biped.robots.planar6.hip_choice.free_coordinates`) and its feet's names.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.robots.planar6.gait import Planar6Walk
from biped.robots.planar6.hip_choice import Planar6Zmp, free_coordinates
from biped.robots.planar6.model import planar6_names
from biped.walk.planar import contact_free, stance_feedforward

__all__ = ["feedforward_torques"]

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
    free = contact_free(model, frictionless=True)
    feet = [mujoco.mj_name2id(free, mujoco.mjtObj.mjOBJ_BODY, f) for f in planar6_names(True).feet]
    rows = free_coordinates(walk, free)
    return stance_feedforward(free, rows, feet, walk.pattern, planned, dofs)
