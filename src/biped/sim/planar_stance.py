"""Joint torques of a planar biped's planned motion once its stance feet carry the trunk.

The inverse dynamics of the planned motion (``mj_inverse`` on a model whose contacts the
caller has switched off) gives the generalised force it needs; its three base components
(slide x, slide z, pitch: the first three dofs) are carried by the planned stance feet
(:func:`biped.sim.free_support.joint_torques_on_stance`, each foot's F_x, F_z and M_y at
its body origin). In double support the load is split by where the planned ZMP lies between
the ankles, in proportion, each foot carrying at least 2 %; the joints supply the rest.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.sim.free_support import joint_torques_on_stance

__all__ = ["stance_torques"]

Array = NDArray[np.float64]


def stance_torques(
    model: mujoco.MjModel,
    rows: tuple[Array, Array, Array],
    feet: list[int],
    feet_down: NDArray[np.bool_],
    zmp_x_m: Array,
    ankles_x_m: tuple[Array, Array],
    dofs: NDArray[np.intp],
) -> Array:
    """Joint torques of the planned motion with the trunk carried by the feet (module notes).

    Args:
        model: The planar model, contacts off (it is not changed).
        rows: ``qpos``, ``qvel``, ``qacc`` of the planned motion, each (n, nv).
        feet: Body ids of the right and left foot.
        feet_down: Whether the plan has the right, left foot down, shape (n, 2).
        zmp_x_m: The planned ZMP x in [m], shape (n,).
        ankles_x_m: The planned right and left ankle x in [m], each (n,).
        dofs: ``qvel`` address of each driven joint, shape (k,).

    Returns:
        Joint torques in [N·m], shape (n, k).
    """
    data = mujoco.MjData(model)
    qpos, qvel, qacc = rows
    ankles = ankles_x_m
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    n = qpos.shape[0]
    tau = np.empty((n, dofs.shape[0]))
    for k in range(n):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(model, data)
        down = feet_down[k]
        if down.all():
            # Share of the front foot from where the planned ZMP lies between the ankles.
            rear, front = sorted((0, 1), key=lambda f: ankles[f][k])
            span = ankles[front][k] - ankles[rear][k]
            along = (zmp_x_m[k] - ankles[rear][k]) / span if span > 1e-6 else 0.5
            share = [0.0, 0.0]
            share[front] = float(np.clip(along, 0.02, 0.98))
            share[rear] = 1.0 - share[front]
        else:
            share = [1.0 if d else 0.0 for d in down]
        blocks, weights = [], []
        for foot, body in enumerate(feet):
            if share[foot] > 0.0:
                mujoco.mj_jacBody(model, data, jacp, jacr, body)
                blocks.append(np.vstack([jacp[[0, 2]], jacr[[1]]]))  # F_x, F_z, M_y at the ankle
                weights.append(share[foot])
        tau[k] = joint_torques_on_stance(np.array(data.qfrc_inverse), blocks, weights, 3)[dofs]
    return tau
