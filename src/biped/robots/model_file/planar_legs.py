"""A planar model-file biped's legs, read from its model: lengths, feet, joint and base maps.

Seed 000's planners (:mod:`biped.gait.planar_pattern`, :mod:`biped.gait.planar_ik`) take
pitches about +y, zero with the legs straight down, the feet flat and the trunk upright
(:mod:`biped.gait.planar_pose`). A model's joints have their own axes and zeros; this module
reads both from the model at its reference pose (``qpos0``), so nothing of a particular robot
is written here:

- each leg must be three hinges, hip, knee and ankle, whose axes are the world's y (+y or
  -y) at the reference pose, so the leg moves in the x-z plane; the base must be a slide
  along x, a slide along z and a hinge about y, the model's first three dofs;
- the thigh is the hip-knee distance and the shank the knee-ankle distance of the joints'
  anchors, seen from the side (x-z); the two hips must be one point seen from the side;
- a joint's sign is +1 about +y, -1 about -y; its offset is the planners' angle at the
  model's reference pose (the link pitches there): the model's angle is
  ``qpos0 + sign · (planner angle - offset)``;
- the knee's branch is the side of its range (in the planners' terms) the range lies on;
- the feet: the sole's lowest face seen from the ankle, with the foot turned flat: ankle
  height ``l_an``, ankle to toe ``l_af``, ankle to heel ``l_ab`` (the right foot's; the left
  must match within :data:`FOOT_MATCH_M`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import JointLimitError, ValidationError
from biped.robots.robot import ModelNames

__all__ = ["AXIS_TOLERANCE", "FOOT_MATCH_M", "PlanarFeet", "PlanarLegs", "planar_legs"]

Array = NDArray[np.float64]

AXIS_TOLERANCE = 1e-6
"""A joint axis is the world's y (or x, z for the base slides) when its other components are
below this [1]."""

FOOT_MATCH_M = 1e-3
"""The left sole must be the right's, seen from its ankle, within this [m]: the pattern
plans one foot geometry for both."""


@dataclass(frozen=True)
class PlanarFeet:
    """A flat foot seen from the side (a :class:`biped.gait.planar_pattern.FootGeometry`).

    Attributes:
        l_an: Ankle height above the sole in [m].
        l_af: Ankle to toe along the sole in [m].
        l_ab: Ankle to heel along the sole in [m].
    """

    l_an: float
    l_af: float
    l_ab: float


@dataclass(frozen=True)
class PlanarLegs:
    """A planar model's legs in the planners' terms (module notes).

    Attributes:
        joints: Leg joints, right hip, knee, ankle, then left.
        thigh_m: Hip to knee of the right and left leg in [m].
        shank_m: Knee to ankle of the right and left leg in [m].
        knee_sign: Knee branch of the right and left leg (+1: knee ahead of the hip-ankle
            line).
        feet: The feet.
        sign: Model angle per planner angle of each joint, shape (6,).
        offset_rad: Planner angle of each joint at the model's reference pose, shape (6,).
        qpos0_rad: Model angle of each joint at the reference pose, shape (6,).
        lower_rad: Model's lower limit of each joint, shape (6,).
        upper_rad: Model's upper limit of each joint, shape (6,).
        qpos_index: ``qpos`` address of each joint, shape (6,).
        dof_index: ``qvel`` address of each joint, shape (6,).
        base_qpos_index: ``qpos`` addresses of the base's two slides and its hinge, (3,).
        pitch_sign: The base hinge's axis along y (+1 or -1).
        hip_joint: The right hip joint (its anchor is the planners' hip).
    """

    joints: tuple[str, ...]
    thigh_m: tuple[float, float]
    shank_m: tuple[float, float]
    knee_sign: tuple[int, int]
    feet: PlanarFeet
    sign: Array
    offset_rad: Array
    qpos0_rad: Array
    lower_rad: Array
    upper_rad: Array
    qpos_index: NDArray[np.intp]
    dof_index: NDArray[np.intp]
    base_qpos_index: NDArray[np.intp]
    pitch_sign: float
    hip_joint: str

    def to_model(self, q: Array) -> Array:
        """Model joint angles of planner angles, both (n, 6) in [rad].

        Args:
            q: Planner angles (hip, knee, ankle of the right leg, then the left).
        """
        model: Array = self.qpos0_rad + self.sign * (q - self.offset_rad)
        return model

    def from_model(self, q_model: Array) -> Array:
        """Planner angles of model joint angles, both (n, 6) in [rad].

        Args:
            q_model: Model angles, order :attr:`joints`.
        """
        planner: Array = self.offset_rad + self.sign * (q_model - self.qpos0_rad)
        return planner

    def check_limits(self, q_model: Array, t_s: Array) -> None:
        """Raise :class:`JointLimitError` at the first sample outside a joint's range.

        Args:
            q_model: Model joint angles in [rad], shape (n, 6).
            t_s: Sample times in [s], shape (n,).
        """
        outside = (q_model < self.lower_rad) | (q_model > self.upper_rad)
        if outside.any():
            sample, joint = (int(v) for v in np.argwhere(outside)[0])
            raise JointLimitError(
                self.joints[joint],
                float(t_s[sample]),
                float(q_model[sample, joint]),
                float(self.lower_rad[joint]),
                float(self.upper_rad[joint]),
            )


def _axis_along(axis: Array, component: int) -> float:
    """+1 or -1 where a unit axis is the world's ``component`` axis, 0 where it is not."""
    others = [abs(float(axis[i])) for i in range(3) if i != component]
    if max(others) > AXIS_TOLERANCE:
        return 0.0
    return math.copysign(1.0, float(axis[component]))


def _pitch_down(vector_xz: Array) -> float:
    """Pitch of a downward link from its x-z vector (0 straight down, > 0 leaning back)."""
    return math.atan2(-float(vector_xz[0]), -float(vector_xz[1]))


def _base(model: mujoco.MjModel, data: mujoco.MjData, names: ModelNames) -> tuple[list[int], float]:
    """qpos addresses of the base's slide x, slide z, hinge; the hinge's sign about y."""
    field = "trunk.body"
    if len(names.base_joints) != 3:
        raise ValidationError(
            field, list(names.base_joints), "a planar base: slide x, slide z, hinge about y"
        )
    slides: dict[int, int] = {}
    hinge: tuple[int, float] | None = None
    for name in names.base_joints:
        joint = model.joint(name)
        axis = data.xaxis[joint.id]
        if int(model.jnt_type[joint.id]) == int(mujoco.mjtJoint.mjJNT_SLIDE):
            for component in (0, 2):
                if _axis_along(axis, component):
                    slides[component] = int(model.jnt_qposadr[joint.id])
        elif int(model.jnt_type[joint.id]) == int(mujoco.mjtJoint.mjJNT_HINGE) and _axis_along(
            axis, 1
        ):
            hinge = (int(model.jnt_qposadr[joint.id]), _axis_along(axis, 1))
    dofs = sorted(int(model.jnt_dofadr[model.joint(j).id]) for j in names.base_joints)
    if len(slides) != 2 or hinge is None or dofs != [0, 1, 2]:
        raise ValidationError(
            field,
            list(names.base_joints),
            "a planar base: slide x, slide z and a hinge about y, the model's first joints",
        )
    return [slides[0], slides[2], hinge[0]], hinge[1]


def _sole_extent(model: mujoco.MjModel, data: mujoco.MjData, geom: int, ankle: Array) -> Array:
    """The sole's bounding-box corners seen from the ankle, the foot turned flat, (8, 3)."""
    rotation = data.geom_xmat[geom].reshape(3, 3)
    half, offset = model.geom_aabb[geom, 3:], model.geom_aabb[geom, :3]
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = data.geom_xpos[geom] + (offset + signs * half) @ rotation.T - ankle
    x_axis = rotation[:, 0]
    pitch = math.atan2(-float(x_axis[2]), float(x_axis[0]))  # the sole's own pitch about +y
    cos, sin = math.cos(pitch), math.sin(pitch)
    # Turn by -pitch about +y (x' = x cos + z sin for a turn by +pitch undone).
    flat = np.column_stack(
        [
            corners[:, 0] * cos - corners[:, 2] * sin,
            corners[:, 1],
            corners[:, 0] * sin + corners[:, 2] * cos,
        ]
    )
    return flat


def _foot(
    model: mujoco.MjModel, data: mujoco.MjData, sole: str, ankle: Array, side: str
) -> PlanarFeet:
    flat = _sole_extent(model, data, model.geom(sole).id, ankle)
    feet = PlanarFeet(
        l_an=-float(flat[:, 2].min()), l_af=float(flat[:, 0].max()), l_ab=-float(flat[:, 0].min())
    )
    if not (feet.l_an > 0.0 and feet.l_af > 0.0 and feet.l_ab > 0.0):
        raise ValidationError(
            f"feet.{side}",
            f"toe {feet.l_af:.4f} m, heel {feet.l_ab:.4f} m, height {feet.l_an:.4f} m",
            "a sole below its ankle, reaching ahead of it and behind it",
        )
    return feet


def planar_legs(model: mujoco.MjModel, names: ModelNames) -> PlanarLegs:
    """The legs of a planar model in the planners' terms (module notes).

    Args:
        model: The compiled walk model.
        names: Its names (base joints, legs hip to ankle, soles).

    Raises:
        ValidationError: The base is not planar, a leg is not a hip, knee and ankle hinge
            about y, the hips are not one point seen from the side, or the feet differ.
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    base, pitch_sign = _base(model, data, names)
    lengths: list[tuple[float, float]] = []
    signs: list[float] = []
    offsets: list[float] = []
    knees: list[int] = []
    feet: list[PlanarFeet] = []
    hips: list[Array] = []
    for side, leg, sole in zip(("right", "left"), names.legs, names.soles, strict=True):
        if len(leg) != 3:
            raise ValidationError(
                f"legs.{side}", list(leg), "three hinges for a planar robot: hip, knee, ankle"
            )
        ids = [model.joint(j).id for j in leg]
        for name, joint in zip(leg, ids, strict=True):
            along = _axis_along(data.xaxis[joint], 1)
            if not along:
                axis = ", ".join(f"{v:.3g}" for v in data.xaxis[joint])
                raise ValidationError(
                    f"legs.{side}",
                    f"{name} (axis {axis})",
                    "hip, knee and ankle hinges about y, so the leg moves in the x-z plane",
                )
            signs.append(along)
        hip, knee, ankle = (data.xanchor[j][[0, 2]] for j in ids)
        hips.append(hip)
        lengths.append((float(np.hypot(*(knee - hip))), float(np.hypot(*(ankle - knee)))))
        thigh_pitch, shank_pitch = _pitch_down(knee - hip), _pitch_down(ankle - knee)
        ankle_3d = data.xanchor[ids[2]]
        rotation = data.geom_xmat[model.geom(sole).id].reshape(3, 3)
        foot_pitch = math.atan2(-float(rotation[2, 0]), float(rotation[0, 0]))
        # The trunk's pitch is 0 at the reference pose (the base hinge at its qpos0).
        offsets += [thigh_pitch, shank_pitch - thigh_pitch, foot_pitch - shank_pitch]
        feet.append(_foot(model, data, sole, ankle_3d, side))
        low, high = model.jnt_range[ids[1]]
        qpos0 = float(model.qpos0[model.jnt_qposadr[ids[1]]])
        middle = offsets[-2] + signs[-2] * (0.5 * (low + high) - qpos0)
        knees.append(1 if middle >= 0.0 else -1)
    if float(np.hypot(*(hips[1] - hips[0]))) > FOOT_MATCH_M:
        raise ValidationError(
            "legs",
            f"hips {np.round(hips[0], 4)} and {np.round(hips[1], 4)} m",
            "both hips at one point seen from the side",
        )
    right, left = feet
    if (
        max(abs(right.l_an - left.l_an), abs(right.l_af - left.l_af), abs(right.l_ab - left.l_ab))
        > FOOT_MATCH_M
    ):
        raise ValidationError("feet.left", left, f"the right sole seen from its ankle ({right})")
    joints = (*names.legs[0], *names.legs[1])
    ids = [model.joint(j).id for j in joints]
    ranges = np.array(
        [model.jnt_range[i] if model.jnt_limited[i] else (-np.inf, np.inf) for i in ids]
    )
    return PlanarLegs(
        joints=joints,
        thigh_m=(lengths[0][0], lengths[1][0]),
        shank_m=(lengths[0][1], lengths[1][1]),
        knee_sign=(knees[0], knees[1]),
        feet=right,
        sign=np.array(signs),
        offset_rad=np.array(offsets),
        qpos0_rad=np.array([model.qpos0[model.jnt_qposadr[i]] for i in ids]),
        lower_rad=ranges[:, 0].copy(),
        upper_rad=ranges[:, 1].copy(),
        qpos_index=np.array([model.jnt_qposadr[i] for i in ids], dtype=np.intp),
        dof_index=np.array([model.jnt_dofadr[i] for i in ids], dtype=np.intp),
        base_qpos_index=np.array(base, dtype=np.intp),
        pitch_sign=pitch_sign,
        hip_joint=names.legs[0][0],
    )
