"""spatial10 forward kinematics (eqs. 2.1-2.18 of seed 001) and its COM model (2.19-2.23).

The chain starts at the right ankle B2 with the right foot flat on the floor and pointing
along x, as the thesis' equations do, and runs through the right leg, the pelvis and the left
leg to the left ankle E. It is a rigid chain of rotations (see
:mod:`biped.robots.spatial10.params` for the axes and signs), so it holds for any angles, not
only for those that keep the trunk upright and the feet flat.

With the trunk upright and the feet flat ((4.1)-(4.2)) it reduces to the thesis' closed forms,
read as follows where the OCR text and the geometry disagree:

- (2.1)-(2.3), the right knee: ``y1 = yb + l1 cos θ1 sin θ2`` (printed ``l1 sin θ2``), so that
  the shank keeps its length l1; the thigh terms are used as printed.
- (2.4)-(2.6), the left leg: the thigh's lateral term is ``-l4 cos θ7 sin θ6`` (printed
  ``+l4 sin θ6``), matching the shank's ``-l5 cos(θ8 - θ7) sin θ6`` and the sign of (4.13); in
  (2.6) the right thigh's ``sin θ2`` is read ``cos θ2`` as in (2.3).
- (2.13)-(2.15): Σh has the world's axes, so the ankle of a hanging leg has z_eh < 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.robots.spatial10.params import (
    JOINT_AXES,
    JOINT_SIGNS,
    JOINTS,
    MASS_POINTS,
    Spatial10Params,
)

__all__ = ["Spatial10Pose", "center_of_mass", "forward_kinematics"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Spatial10Pose:
    """Joint positions of spatial10 over n samples, world frame, in [m].

    Attributes:
        r_ankle_m: Right ankle B2 (x_b, y_b, z_b), shape (n, 3).
        r_knee_m: Right knee B1 (x_1, y_1, z_1), shape (n, 3).
        r_hip_m: Right hip B (x_2, y_2, z_2), shape (n, 3).
        pelvis_m: Pelvis centre C (x_c, y_c, z_c), shape (n, 3).
        l_hip_m: Left hip K (x_3, y_3, z_3), shape (n, 3).
        l_knee_m: Left knee K1 (x_4, y_4, z_4), shape (n, 3).
        l_ankle_m: Left ankle E (x_e, y_e, z_e), shape (n, 3).
        rotation_world_pelvis: Orientation of the pelvis, shape (n, 3, 3); the identity when
            the trunk is upright (4.1)-(4.2).
        rotation_world_l_foot: Orientation of the left foot, shape (n, 3, 3); the identity
            when it is flat and points along x.
    """

    r_ankle_m: Array
    r_knee_m: Array
    r_hip_m: Array
    pelvis_m: Array
    l_hip_m: Array
    l_knee_m: Array
    l_ankle_m: Array
    rotation_world_pelvis: Array
    rotation_world_l_foot: Array

    def __post_init__(self) -> None:
        n = self.pelvis_m.shape[0]
        for name in MASS_POINTS:
            shape = getattr(self, f"{name}_m").shape
            if shape != (n, 3):
                raise ValidationError(f"{name}_m", shape, f"shape ({n}, 3)")
        for name in ("rotation_world_pelvis", "rotation_world_l_foot"):
            shape = getattr(self, name).shape
            if shape != (n, 3, 3):
                raise ValidationError(name, shape, f"shape ({n}, 3, 3)")

    def __len__(self) -> int:
        return int(self.pelvis_m.shape[0])

    @property
    def points_m(self) -> Array:
        """The seven points of :data:`MASS_POINTS` stacked, shape (n, 7, 3) in [m]."""
        return np.stack([getattr(self, f"{name}_m") for name in MASS_POINTS], axis=1)


def _rotation(axis: str, angle_rad: Array) -> Array:
    """Right-hand rotations about a world axis, shape (n, 3, 3)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    out = np.zeros((*angle_rad.shape, 3, 3))
    i, j = (1, 2) if axis == "x" else (2, 0)  # the plane the rotation turns
    k = 3 - i - j
    out[..., k, k] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


def forward_kinematics(
    params: Spatial10Params, q_rad: ArrayLike, r_ankle_m: ArrayLike = (0.0, 0.0, 0.0)
) -> Spatial10Pose:
    """Joint positions from joint angles, the right foot flat on the floor along x.

    Args:
        params: Robot parameters.
        q_rad: Thesis angles θ1…θ10 in [rad], shape (n, 10) (or (10,)), order :data:`JOINTS`.
        r_ankle_m: Right ankle position in [m], shape (3,) or (n, 3).

    Returns:
        The pose over the n samples.

    Raises:
        ValidationError: ``q_rad`` or ``r_ankle_m`` has the wrong shape.
    """
    q = np.atleast_2d(np.asarray(q_rad, dtype=float))
    if q.ndim != 2 or q.shape[1] != len(JOINTS):
        raise ValidationError("q_rad", q.shape, "shape (n, 10)")
    n = q.shape[0]
    try:
        ankle = np.broadcast_to(np.asarray(r_ankle_m, dtype=float), (n, 3))
    except ValueError:
        raise ValidationError("r_ankle_m", np.shape(r_ankle_m), f"shape (3,) or ({n}, 3)") from None
    # Rotation of each joint (distal link relative to proximal, pelvis-to-foot direction).
    joint = {
        name: _rotation(axis, sign * q[:, column])
        for column, (name, axis, sign) in enumerate(
            zip(JOINTS, JOINT_AXES, JOINT_SIGNS, strict=True)
        )
    }

    def inverse(rotation: Array) -> Array:
        return np.swapaxes(rotation, -1, -2)

    # Up the right leg the joints turn the other way: foot -> roll θ2 -> pitch θ1 -> shank.
    r_shank = inverse(joint["r_ankle_pitch"] @ joint["r_ankle_roll"])
    r_thigh = r_shank @ inverse(joint["r_knee"])
    pelvis = r_thigh @ inverse(joint["r_hip_roll"] @ joint["r_hip_pitch"])
    l_thigh = pelvis @ joint["l_hip_roll"] @ joint["l_hip_pitch"]
    l_shank = l_thigh @ joint["l_knee"]
    l_foot = l_shank @ joint["l_ankle_pitch"] @ joint["l_ankle_roll"]

    half_pelvis_m = 0.5 * params.l3_m * pelvis[..., 1]  # C is midway along BK, the pelvis y axis
    r_knee = ankle + params.l1_m * r_shank[..., 2]  # links run along their frame's z axis
    r_hip = r_knee + params.l2_m * r_thigh[..., 2]
    centre = r_hip + half_pelvis_m
    l_hip = centre + half_pelvis_m
    l_knee = l_hip - params.l4_m * l_thigh[..., 2]
    l_ankle = l_knee - params.l5_m * l_shank[..., 2]
    return Spatial10Pose(
        r_ankle_m=np.array(ankle),
        r_knee_m=r_knee,
        r_hip_m=r_hip,
        pelvis_m=centre,
        l_hip_m=l_hip,
        l_knee_m=l_knee,
        l_ankle_m=l_ankle,
        rotation_world_pelvis=pelvis,
        rotation_world_l_foot=l_foot,
    )


def center_of_mass(params: Spatial10Params, pose: Spatial10Pose) -> Array:
    """Centre of mass of the seven point masses, eqs. (2.19)-(2.21), in [m].

    With the shipped parameters (leg masses negligible, text before eq. 2.22) this is the
    pelvis centre, eqs. (2.22)-(2.23).

    Args:
        params: Robot parameters (``masses_kg`` at :data:`MASS_POINTS`).
        pose: Joint positions from :func:`forward_kinematics`.

    Returns:
        (x_com, y_com, z_com), shape (n, 3).
    """
    masses_kg = np.asarray(params.masses_kg)
    com_m: Array = np.einsum("k,nkj->nj", masses_kg, pose.points_m) / params.total_mass_kg
    return com_m
