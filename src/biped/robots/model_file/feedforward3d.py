"""Feed-forward joint torques of a planned 3D walk on its floating base (seed 001's scheme).

The inverse dynamics of the planned motion (``mj_inverse`` on a contact-free copy of the walk
model, :class:`biped.sim.mujoco_control.InverseDynamics`) gives the generalised force the
motion needs; its six base components must come from the floor through the soles the plan
has down (:func:`biped.sim.free_support.joint_torques_on_stance`, each sole's wrench at its
centre). In single support the stance sole's wrench is fixed by those six equations; in
double support the load is split in proportion to where the planned ZMP lies between the
soles, and the joint torques are what remains, ``τ = f_joints - J_jointsᵀ F``.

The inverse dynamics runs every :data:`FF_PERIOD` samples; the torques between are
interpolated linearly. :func:`check_standing_torques` refuses a robot whose leg drives
cannot hold it standing, before anything is simulated.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError
from biped.robots.model_file.walk3d_plan import Walk3dPlan
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.free_support import joint_torques_on_stance
from biped.sim.mujoco_control import InverseDynamics

__all__ = [
    "FF_PERIOD",
    "DriveTooWeakError",
    "check_standing_torques",
    "feedforward_torques",
    "support_share",
]

Array = NDArray[np.float64]

FF_PERIOD = 10
"""The inverse dynamics runs every this many samples (10 ms at 1 kHz); linear between."""


class DriveTooWeakError(BipedError):
    """A leg joint's drive cannot give the torque the robot needs to stand.

    Attributes:
        joint: The joint.
        needed_nm: Torque it needs standing in [N·m].
        available_nm: Its torque limit in [N·m].
    """

    def __init__(self, joint: str, needed_nm: float, available_nm: float) -> None:
        self.joint = joint
        self.needed_nm = needed_nm
        self.available_nm = available_nm
        super().__init__(
            f"{joint} needs {needed_nm:.1f} N*m to hold the robot standing, its drive gives "
            f"{available_nm:.1f} N*m; raise its torque_limit ([drive]) or lower the robot's "
            "weight"
        )


def support_share(plan: Walk3dPlan) -> Array:
    """Share of the weight each planned stance sole carries, (n, 2) right first.

    Args:
        plan: The planned walk (its ZMP, soles and stance).
    """
    right, left = plan.sole_m[:, 0, :2], plan.sole_m[:, 1, :2]
    line = left - right
    along = np.einsum("ni,ni->n", plan.com.zmp - right, line) / np.maximum(
        np.einsum("ni,ni->n", line, line), 1e-12
    )
    left_share = np.clip(along, 0.02, 0.98)
    share = np.where(plan.stance, np.column_stack([1.0 - left_share, left_share]), 0.0)
    result: Array = share / np.maximum(share.sum(axis=1, keepdims=True), 1e-12)
    return result


def _torques_at(
    dynamics: InverseDynamics,
    soles: list[int],
    qpos: Array,
    qvel: Array,
    qacc: Array,
    share: Array,
) -> Array:
    """Joint torques (nv,) of one sample once the stance soles carry the base."""
    model, data = dynamics.model, dynamics.data
    data.qpos[:], data.qvel[:], data.qacc[:] = qpos, qvel, qacc
    mujoco.mj_inverse(model, data)
    needed = np.array(data.qfrc_inverse)
    blocks, weights = [], []
    for side, geom in enumerate(soles):
        if share[side] > 0.0:
            jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
            mujoco.mj_jacGeom(model, data, jacp, jacr, geom)
            blocks.append(np.vstack([jacp, jacr]))
            weights.append(float(share[side]))
    result: Array = joint_torques_on_stance(needed, blocks, weights, 6)
    return result


def feedforward_torques(plan: Walk3dPlan, walk: WalkModel, dof_index: NDArray[np.intp]) -> Array:
    """Feed-forward torques of the planned motion, (n, k) in [N·m] (module notes).

    Args:
        plan: The planned walk.
        walk: Its walk model.
        dof_index: ``qvel`` address of each driven joint, shape (k,).
    """
    dynamics = InverseDynamics(walk.model, [], [])
    soles = [walk.model.geom(s).id for s in walk.names.soles]
    share = support_share(plan)
    n = plan.t.shape[0]
    rows = np.unique(np.append(np.arange(0, n, FF_PERIOD), n - 1))
    tau = np.empty((rows.shape[0], dof_index.shape[0]))
    for out, k in enumerate(rows):
        full = _torques_at(dynamics, soles, plan.qpos[k], plan.qvel[k], plan.qacc[k], share[k])
        tau[out] = full[dof_index]
    result = np.empty((n, dof_index.shape[0]))
    for j in range(dof_index.shape[0]):
        result[:, j] = np.interp(np.arange(n), rows, tau[:, j])
    return result


def check_standing_torques(
    walk: WalkModel,
    stand_qpos: Array,
    joints: tuple[str, ...],
    dof_index: NDArray[np.intp],
    limit_nm: Array,
) -> Array:
    """The static torques of the standing pose on both soles; refuse a drive too weak.

    Args:
        walk: The walk model.
        stand_qpos: The standing pose, shape (nq,).
        joints: The driven joints.
        dof_index: Their ``qvel`` addresses, shape (k,).
        limit_nm: Their torque limits in [N·m], shape (k,).

    Returns:
        The torques in [N·m], shape (k,).

    Raises:
        DriveTooWeakError: A joint needs more than its limit (the one most over it).
    """
    dynamics = InverseDynamics(walk.model, [], [])
    soles = [walk.model.geom(s).id for s in walk.names.soles]
    nv = walk.model.nv
    full = _torques_at(
        dynamics, soles, stand_qpos, np.zeros(nv), np.zeros(nv), np.array([0.5, 0.5])
    )
    torque: Array = full[dof_index]
    over = np.abs(torque) / limit_nm
    worst = int(np.argmax(over))
    if over[worst] > 1.0:
        raise DriveTooWeakError(joints[worst], float(abs(torque[worst])), float(limit_nm[worst]))
    return torque
