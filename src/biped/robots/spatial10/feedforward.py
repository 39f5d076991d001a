"""Feed-forward joint torques of a planned spatial10 walk on its floating base.

The joint torques of a planned motion are not those of a fixed-base arm. The inverse
dynamics gives the generalised force the motion needs; its six base components must come
from the floor, through the feet the plan has on the ground
(:func:`biped.sim.free_support.joint_torques_on_stance`). In single support the stance
foot's wrench is fixed by those six equations; in double support the wrench is split between
the feet in proportion to where the planned ZMP lies between them (a weighted least norm),
and the joint torques are what remains: ``τ = f_joints - J_jointsᵀ F``.

The inverse dynamics runs every 10 samples; the torques between are interpolated linearly.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.robots.spatial10 import JOINTS
from biped.robots.spatial10.gait import Spatial10Walk
from biped.robots.spatial10.model import spatial10_names
from biped.sim.free_support import joint_torques_on_stance
from biped.sim.mujoco_control import InverseDynamics
from biped.sim.mujoco_plant import MujocoPlant

__all__ = ["feedforward_torques", "planned_stance", "support_share"]

Array = NDArray[np.float64]

_FF_PERIOD = 10  # the feed-forward is computed every 10 samples and interpolated


def planned_stance(walk: Spatial10Walk) -> Array:
    """Which foot the plan has on the ground (right, left) at every sample, (n, 2) bool."""
    plan, reference = walk.footsteps, walk.reference
    index = reference.phase_index()
    out = np.zeros((reference.t.shape[0], 2), dtype=bool)
    for number, phase in enumerate(reference.phases):
        chosen = index == number
        for foot in phase.feet:
            out[chosen, 0 if plan.foot[foot] == "right" else 1] = True
    return out


def support_share(walk: Spatial10Walk, stance: Array) -> Array:
    """Share of the weight each planned stance foot carries, (n, 2), from the planned ZMP.

    Args:
        walk: The planned walk.
        stance: Which foot the plan has on the ground, (n, 2) bool (:func:`planned_stance`).
    """
    zmp = walk.com.zmp
    right, left = walk.r_ankle_m[:, :2], walk.l_ankle_m[:, :2]
    line = left - right
    along = np.einsum("ni,ni->n", zmp - right, line) / np.maximum(
        np.einsum("ni,ni->n", line, line), 1e-12
    )
    left_share = np.clip(along, 0.02, 0.98)
    share = np.column_stack([1.0 - left_share, left_share])
    share = np.where(stance, share, 0.0)
    total = share.sum(axis=1, keepdims=True)
    result: Array = share / np.maximum(total, 1e-12)
    return result


def feedforward_torques(
    walk: Spatial10Walk,
    model: mujoco.MjModel,
    plant: MujocoPlant,
    stance: Array,
    dynamic: bool,
) -> Array:
    """Feed-forward joint torques of the planned motion, (n, 10) in [N·m] (module notes).

    Args:
        walk: The planned walk.
        model: The free robot's compiled model (not changed).
        plant: The plant whose joint coordinates (``qpos_index``, ``dof_index``) are used.
        stance: Which foot the plan has on the ground, (n, 2) bool (:func:`planned_stance`).
        dynamic: Include the planned velocities and accelerations (computed torque); the
            static torques of the planned posture when False.
    """
    dynamics = InverseDynamics(model, plant.qpos_index, plant.dof_index)
    model, data = dynamics.model, dynamics.data
    sites = [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in spatial10_names(False).sites
    ]
    share = support_share(walk, stance)
    n = walk.joints.t.shape[0]
    rows = np.unique(np.append(np.arange(0, n, _FF_PERIOD), n - 1))
    joints = walk.joints
    com = walk.com
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    tau = np.empty((rows.shape[0], len(JOINTS)))
    for out, k in enumerate(rows):
        data.qpos[:] = model.qpos0
        data.qpos[:3] = walk.pelvis_m[k]
        data.qpos[plant.qpos_index] = joints.q[k]
        data.qvel[:] = 0.0
        data.qacc[:] = 0.0
        if dynamic:
            data.qvel[:2] = com.com_velocity[k]
            data.qvel[plant.dof_index] = joints.dq[k]
            data.qacc[:2] = com.com_acceleration[k]
            data.qacc[plant.dof_index] = joints.ddq[k]
        mujoco.mj_inverse(model, data)
        needed = np.array(data.qfrc_inverse)
        blocks, weights = [], []
        for foot, site in enumerate(sites):
            if share[k, foot] > 0.0:
                mujoco.mj_jacSite(model, data, jacp, jacr, site)
                blocks.append(np.vstack([jacp, jacr]))  # the wrench of the foot at its ankle
                weights.append(float(share[k, foot]))
        tau[out] = joint_torques_on_stance(needed, blocks, weights, 6)[plant.dof_index]
    full = np.empty((n, len(JOINTS)))
    for j in range(len(JOINTS)):
        full[:, j] = np.interp(np.arange(n), rows, tau[:, j])
    return full
