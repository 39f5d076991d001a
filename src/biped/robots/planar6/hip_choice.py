"""ZMP of a planned planar6 walk and the hip's x_sd, x_ed chosen for stability margin.

ZMP of the planned motion
-------------------------
From the multi-body dynamics of the free planar6 model (:func:`biped.sim.mjcf.planar6_mjcf`
with ``free=True``): MuJoCo's inverse dynamics, contacts off, on the planned joint angles,
speeds and accelerations together with the trunk's planned motion (hip x, z and pitch and
their rates) gives the generalised force the motion needs. Its three trunk components are
what the floor must supply: the force (F_x, F_z) and the moment τ_y about +y through the hip
at (x_h, z_h). A force (F_x, F_z) acting at the floor point (p, 0) has that moment when
``τ_y = -z_h F_x - (p - x_h) F_z``, so the ZMP (the point of zero moment about y) is::

    p = x_h - (τ_y + z_h F_x) / F_z

Every link's mass and inertia, the swing leg's included, is in it; at rest it is the ground
projection of the whole-body COM (tested).

Support interval and choice of x_sd, x_ed
-----------------------------------------
Any planar biped's (:mod:`biped.gait.planar_hip`): the hull of the sole points the plan has
on the floor, and a grid search of (x_sd / D_s, x_ed / D_s) for the largest smallest margin
over the whole walk, skipping gaits the legs cannot reach or whose joints leave their ranges.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.gait.planar_hip import (
    CONTACT_TOLERANCE_M,
    THESIS_RATIOS,
    HipChoice,
    PlanarZmp,
    search_hip_ratios,
    support_interval,
    zmp_from_base_force,
)
from biped.params import ParameterSet
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.model import PLANAR6_FREE_BASE, planar6_mjcf
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.walk.planar import base_forces, contact_free, margin_or_nan, plan_zmp

__all__ = [
    "CONTACT_TOLERANCE_M",
    "THESIS_RATIOS",
    "HipChoice",
    "Planar6Zmp",
    "choose_hip_ratios",
    "free_coordinates",
    "planned_zmp",
    "support_interval",
    "zmp_from_base_force",
]

Array = NDArray[np.float64]

Planar6Zmp = PlanarZmp
"""ZMP of a planned planar6 walk and its support interval (a
:class:`biped.gait.planar_hip.PlanarZmp`)."""


def free_coordinates(walk: Planar6Walk, model: mujoco.MjModel) -> tuple[Array, Array, Array]:
    """``qpos``, ``qvel``, ``qacc`` rows of the free model for the planned motion.

    Args:
        walk: The planned walk.
        model: The free planar6 model (its trunk joints :data:`PLANAR6_FREE_BASE`).

    Returns:
        Three arrays of shape (n, nq) = (n, nv) = (n, 9).
    """
    pattern, joints = walk.pattern, walk.joints
    n = joints.t.shape[0]
    rows = [np.zeros((n, model.nq)) for _ in range(3)]
    rates = (pattern.pose, pattern.velocity, pattern.acceleration)
    joint_rates = (joints.q, joints.dq, joints.ddq)
    base = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in PLANAR6_FREE_BASE]
    legs = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in JOINTS]
    height = walk.pattern.gait.hip_height_m
    for nu, (row, pose, q) in enumerate(zip(rows, rates, joint_rates, strict=True)):
        x, z, pitch = (model.jnt_qposadr[i] for i in base)
        row[:, x] = pose.hip_xz[:, 0]
        row[:, z] = pose.hip_xz[:, 1] - (height if nu == 0 else 0.0)
        row[:, pitch] = pose.trunk_pitch
        row[:, [model.jnt_qposadr[i] for i in legs]] = q
    return rows[0], rows[1], rows[2]


def planned_zmp(walk: Planar6Walk, model: mujoco.MjModel) -> Planar6Zmp:
    """ZMP of a planned walk from the free model's inverse dynamics (module notes).

    Args:
        walk: The planned walk.
        model: The free planar6 model (:func:`planar6_mjcf` with ``free=True``), compiled
            once by the caller (not changed: its contacts are switched off on a copy).

    Returns:
        ZMP and support interval at every sample of the walk.
    """
    model = contact_free(model)
    dofs = [
        model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)]
        for j in PLANAR6_FREE_BASE
    ]
    needed = base_forces(model, free_coordinates(walk, model), dofs)
    return plan_zmp(walk.robot, walk.pattern, needed[:, 0], needed[:, 1], needed[:, 2])


def _min_margin(robot: Planar6Params, gait: Planar6GaitParams, model: mujoco.MjModel) -> float:
    """Smallest planned margin in [m], NaN for a gait the legs cannot follow."""
    return margin_or_nan(lambda: planned_zmp(plan_walk(robot, gait, explain_reach=False), model))


def choose_hip_ratios(
    params: ParameterSet,
    gait: Planar6GaitParams,
    grid_step: float = 0.05,
    refine_step: float = 0.01,
    search_rate_hz: float = 100.0,
) -> HipChoice:
    """Search x_sd / D_s and x_ed / D_s in [0, 1) for the largest smallest ZMP margin.

    A coarse grid of ``grid_step`` (which holds the thesis' 0.45 / 0.45 as well), then a
    grid of ``refine_step`` within one coarse step around the best point.

    Args:
        params: planar6's parameters (geometry and the free model).
        gait: The gait whose hip is chosen (every other parameter is kept).
        grid_step: Coarse grid spacing of the ratios, in (0, 0.5].
        refine_step: Fine grid spacing, in (0, grid_step]; equal to ``grid_step`` for no
            refinement.
        search_rate_hz: Sampling rate of the gaits planned in the search in [Hz].

    Returns:
        The choice and the coarse grid of margins.

    Raises:
        ValidationError: Bad grid steps, or no point of the grid gives a gait the legs can
            follow.
    """
    robot = Planar6Params.from_parameters(params)
    model = mujoco.MjModel.from_xml_string(planar6_mjcf(params, free=True))
    return search_hip_ratios(
        gait, lambda g: _min_margin(robot, g, model), grid_step, refine_step, search_rate_hz
    )
