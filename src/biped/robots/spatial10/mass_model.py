"""Where the MuJoCo model of spatial10 carries its mass, as point masses on the planned motion.

Seed 001 plans with massless legs; the MuJoCo model (:mod:`biped.robots.spatial10.model`) gives
each link a mass. This module reads the seven bodies' masses and centres of mass from the
compiled model and places them on a motion given by joint angles, through our forward
kinematics (:func:`biped.robots.spatial10.forward_kinematics`):

- pelvis: its body COM, the pelvis kept upright as the plan keeps it;
- thigh and shank: on the line between their joints, at the fraction of the link length
  where the body's COM sits (each body's COM lies on its link axis);
- foot: straight below the ankle by the body's COM depth (the feet stay parallel to the
  ground, seed 001's assumptions (4.1)-(4.2)).

That is exact for the COM positions (tested against MuJoCo's own ``xipos``); the ZMP then
follows from :func:`biped.gait.multibody_zmp.point_mass_zmp`, which leaves out each body's
rotational inertia (the links are thin rods: their angular momentum is small against that of
their masses about the ZMP).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.gait.multibody_zmp import point_mass_zmp
from biped.robots import spatial10
from biped.robots.spatial10 import Spatial10Params
from biped.sim.mjcf_parts import FLOOR_GEOM

__all__ = ["BODIES", "Spatial10MassModel"]

Array = NDArray[np.float64]

BODIES: tuple[str, ...] = (
    "pelvis",
    "r_thigh",
    "r_shank",
    "r_foot",
    "l_thigh",
    "l_shank",
    "l_foot",
)
"""The model's bodies, in the order of :attr:`Spatial10MassModel.masses_kg`."""

# Indices into spatial10's forward-kinematics points (MASS_POINTS order).
_R_ANKLE, _R_KNEE, _R_HIP, _PELVIS, _L_HIP, _L_KNEE, _L_ANKLE = range(7)


@dataclass(frozen=True)
class Spatial10MassModel:
    """The bodies' masses and where their COMs sit along the legs.

    Attributes:
        robot: Robot parameters (the kinematics the motion is given in).
        masses_kg: Body masses in [kg], :data:`BODIES` order, shape (7,).
        pelvis_offset_m: Pelvis COM relative to the pelvis centre in [m], shape (3,).
        thigh_fraction: Thigh COM from the hip towards the knee, as a fraction of the thigh.
        shank_fraction: Shank COM from the knee towards the ankle, as a fraction of the shank.
        foot_depth_m: Foot COM below the ankle joint in [m].
        floor_z_m: Height of the floor in the ankles' frame in [m] (ankles at z = 0 stand).
        g: Gravitational acceleration in [m/s²] of the model.
    """

    robot: Spatial10Params
    masses_kg: Array
    pelvis_offset_m: Array
    thigh_fraction: float
    shank_fraction: float
    foot_depth_m: float
    floor_z_m: float
    g: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel, robot: Spatial10Params) -> Spatial10MassModel:
        """Read the bodies of a compiled spatial10 model.

        Args:
            model: The MuJoCo model (:func:`biped.sim.mjcf.spatial10_mjcf`).
            robot: The parameters it was generated from.

        Raises:
            ValidationError: A body is missing, or a link's COM lies off its axis.
        """
        ids = []
        for name in BODIES:
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            if body < 0:
                raise ValidationError("model", f"no body {name!r}", f"a model with {BODIES}")
            ids.append(body)
        ipos = np.array([model.body_ipos[i] for i in ids])
        for row, name in zip(ipos[1:], BODIES[1:], strict=True):
            if np.abs(row[:2]).max() > 1e-12:
                raise ValidationError(f"{name} COM", row.tolist(), "a COM on the link's axis")
        floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
        if floor < 0:
            raise ValidationError("model", f"no geom {FLOOR_GEOM!r}", "a model with a floor")
        thigh = model.body_pos[ids[2]]  # the shank's frame sits at the knee, a thigh below
        shank = model.body_pos[ids[3]]  # the foot's frame sits at the ankle, a shank below
        return cls(
            robot=robot,
            masses_kg=np.array([model.body_mass[i] for i in ids]),
            pelvis_offset_m=ipos[0].copy(),
            thigh_fraction=float(ipos[1, 2] / thigh[2]),
            shank_fraction=float(ipos[2, 2] / shank[2]),
            foot_depth_m=float(-ipos[3, 2]),
            floor_z_m=float(model.geom_pos[floor][2]),
            g=float(-model.opt.gravity[2]),
        )

    def points_m(self, q_rad: ArrayLike, r_ankle_m: ArrayLike) -> Array:
        """Body COMs over a motion in [m], shape (n, 7, 3), :data:`BODIES` order.

        Args:
            q_rad: Joint angles θ1…θ10 in [rad], shape (n, 10).
            r_ankle_m: Right ankle position in [m], shape (n, 3).
        """
        p = spatial10.forward_kinematics(self.robot, q_rad, r_ankle_m).points_m
        down = np.array([0.0, 0.0, -self.foot_depth_m])

        def along(start: int, end: int, fraction: float) -> Array:
            result: Array = p[:, start] + fraction * (p[:, end] - p[:, start])
            return result

        return np.stack(
            [
                p[:, _PELVIS] + self.pelvis_offset_m,
                along(_R_HIP, _R_KNEE, self.thigh_fraction),
                along(_R_KNEE, _R_ANKLE, self.shank_fraction),
                p[:, _R_ANKLE] + down,
                along(_L_HIP, _L_KNEE, self.thigh_fraction),
                along(_L_KNEE, _L_ANKLE, self.shank_fraction),
                p[:, _L_ANKLE] + down,
            ],
            axis=1,
        )

    def zmp_m(self, dt_s: float, q_rad: ArrayLike, r_ankle_m: ArrayLike) -> Array:
        """ZMP on the floor of the bodies over a motion sampled every ``dt_s``, (n, 2) [m].

        Heights are taken from the floor (``floor_z_m``), on which the ZMP lies.

        Args:
            dt_s: Sample period in [s].
            q_rad: Joint angles θ1…θ10 in [rad], shape (n, 10).
            r_ankle_m: Right ankle position in [m], shape (n, 3).
        """
        points = self.points_m(q_rad, r_ankle_m)
        points[:, :, 2] -= self.floor_z_m
        return point_mass_zmp(points, self.masses_kg, dt_s, self.g)
