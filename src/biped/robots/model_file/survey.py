"""What a URDF or MJCF model says about its biped, read without a robot file.

:func:`survey_model` finds, from the model alone, what ``biped robot init`` writes into a robot
file: the trunk (the world's child with the most bodies below it), its base (joints the model
gives it, or a free joint the loader will add), the two legs as chains of hinges from the
trunk to the feet (the bodies of the two lowest collision geoms on separate branches), each
leg joint's role from its axis and place, and each foot's footprint: the bounds of its
collision geometry seen from above (mesh bounds included), in the foot body's frame.

Roles: an axis nearest the trunk's x is a roll, y a pitch, z a yaw, if it is within
:data:`AXIS_TOLERANCE_RAD` of it (a hip pitch tilted 30 deg, as some humanoids have, is a
pitch). Of a leg's pitch hinges the highest is the hip's, the lowest the ankle's, the one
between the knee; a roll or yaw hinge above the knee is the hip's, below it the ankle's. A
joint whose role cannot be decided is a :class:`SurveyError` naming it and the line to write
by hand.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError

__all__ = [
    "AXIS_TOLERANCE_RAD",
    "Footprint",
    "LegJoint",
    "LegSurvey",
    "ModelSurvey",
    "SurveyError",
    "survey_model",
]

Array = NDArray[np.float64]

AXIS_TOLERANCE_RAD = math.radians(35.0)
"""Largest angle between a hinge's axis and the trunk's x, y or z for a roll, pitch or yaw."""

ROLES = ("hip_roll", "hip_yaw", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
"""The roles of a leg joint, as the robot file's comments name them."""


class SurveyError(BipedError):
    """The model does not say something a robot file needs; the message names it and the
    entry to write by hand.

    Attributes:
        what: What could not be decided (``"the role of joint knee_r"``).
        fix: The robot file's line to write by hand.
    """

    def __init__(self, what: str, why: str, fix: str) -> None:
        self.what = what
        self.fix = fix
        super().__init__(f"cannot decide {what}: {why}; write it by hand: {fix}")


@dataclass(frozen=True)
class LegJoint:
    """One leg hinge as the model places it at its reference pose.

    Attributes:
        name: The joint's name.
        role: One of :data:`ROLES`.
        axis: Unit axis in the trunk's frame (which is the world's at the reference pose).
        anchor_m: Anchor in the world at the reference pose, soles on the floor, in [m].
        range_rad: Lower and upper limit in [rad].
        effort_nm: The model's effort limit (actuator force range) in [N·m]; None without.
        gear_nm: The largest torque of the model's own actuator on the joint in [N·m] (gear
            times control range, MJCF motors); None without one.
    """

    name: str
    role: str
    axis: tuple[float, float, float]
    anchor_m: tuple[float, float, float]
    range_rad: tuple[float, float]
    effort_nm: float | None
    gear_nm: float | None


@dataclass(frozen=True)
class Footprint:
    """A foot's collision geometry seen from above, in the foot body's frame.

    Attributes:
        body: The foot body (holding the lowest collision geom of its leg).
        geoms: The collision geoms of that body.
        lower_m: The footprint's corner of least x, y and its underside's z, in [m].
        upper_m: The corner of largest x, y (z: the underside again), in [m].
        level: Whether the body's frame is level at the reference pose (its z the world's).
        ankle_m: The leg's last hinge's anchor in the body's frame in [m].
    """

    body: str
    geoms: tuple[str, ...]
    lower_m: tuple[float, float, float]
    upper_m: tuple[float, float, float]
    level: bool
    ankle_m: tuple[float, float, float]


@dataclass(frozen=True)
class LegSurvey:
    """One leg: its hinges from hip to ankle and its foot.

    Attributes:
        side: ``"right"`` or ``"left"``.
        joints: Hinges from the trunk down to the foot.
        foot: The foot's footprint.
        ankle_m: The last hinge's anchor at the reference pose in [m] (world).
        sole_z_m: Height of the footprint's underside at the reference pose in [m].
    """

    side: str
    joints: tuple[LegJoint, ...]
    foot: Footprint
    ankle_m: tuple[float, float, float]
    sole_z_m: float

    @property
    def names(self) -> tuple[str, ...]:
        """The joints' names, hip to ankle."""
        return tuple(joint.name for joint in self.joints)

    def role(self, role: str) -> LegJoint | None:
        """The joint of a role, None where the leg has none."""
        return next((joint for joint in self.joints if joint.role == role), None)


@dataclass(frozen=True)
class ModelSurvey:
    """What a model says about its biped.

    Attributes:
        path: The model file.
        trunk: The trunk body.
        base_joints: The joints the model gives the trunk to the world (none: the loader adds
            a free joint, or the planar three).
        planar: Every leg hinge is a pitch and the base (if any) has no free joint: a
            sagittal-plane biped.
        legs: Right leg, then left.
        held: Every other hinge or slide (arms, waist, head) and its reference angle [rad].
        mass_kg: The whole model's mass in [kg].
        com_m: The whole model's centre of mass at the reference pose in [m] (world).
    """

    path: Path
    trunk: str
    base_joints: tuple[str, ...]
    planar: bool
    legs: tuple[LegSurvey, LegSurvey]
    held: tuple[tuple[str, float, float], ...]
    mass_kg: float
    com_m: tuple[float, float, float]


def _children(body: mujoco.MjsBody) -> list[mujoco.MjsBody]:
    out: list[mujoco.MjsBody] = []
    child = body.first_body()
    while child is not None:
        out.append(child)
        child = body.next_body(child)
    return out


def _count(body: mujoco.MjsBody) -> int:
    return 1 + sum(_count(child) for child in _children(body))


def load_spec(path: Path) -> mujoco.MjSpec:
    """The model file as a spec, asset folders absolute.

    Raises:
        SurveyError: MuJoCo cannot read it (its message passed on).
    """
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as error:  # MuJoCo raises ValueError with a message that says why
        message = " ".join(str(error).split())
        raise SurveyError("anything", f"MuJoCo cannot read {path.name} ({message})", "") from None
    spec.meshdir = str((path.parent / spec.meshdir).resolve())
    spec.texturedir = str((path.parent / spec.texturedir).resolve())
    return spec


def find_trunk(spec: mujoco.MjSpec) -> mujoco.MjsBody:
    """The world's child with the most bodies below it."""
    tops = _children(spec.worldbody)
    if not tops:
        raise SurveyError("the trunk", "the model has no bodies", '[trunk] body = "NAME"')
    return max(tops, key=_count)


def _is_collision(model: mujoco.MjModel, geom: int) -> bool:
    return bool(model.geom_contype[geom] or model.geom_conaffinity[geom])


def _role_axis(axis: Array) -> int | None:
    """0, 1 or 2 (x roll, y pitch, z yaw) for an axis near one of them, else None."""
    cosines = np.abs(axis)
    best = int(np.argmax(cosines))
    return best if math.acos(min(1.0, float(cosines[best]))) <= AXIS_TOLERANCE_RAD else None


def _chain(model: mujoco.MjModel, trunk: int, body: int) -> list[int]:
    """The joints from below the trunk down to ``body``, top first."""
    bodies = []
    while body not in (trunk, 0):
        bodies.append(body)
        body = int(model.body_parentid[body])
    if body != trunk:
        return []
    joints: list[int] = []
    for b in reversed(bodies):
        start, n = int(model.body_jntadr[b]), int(model.body_jntnum[b])
        joints.extend(range(start, start + n) if start >= 0 else [])
    return joints


def _gear_torque(model: mujoco.MjModel, joint: int) -> float | None:
    torques = [
        float(abs(model.actuator_gear[a, 0]) * np.abs(model.actuator_ctrlrange[a]).max())
        for a in range(model.nu)
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
        and model.actuator_trnid[a, 0] == joint
        and model.actuator_ctrllimited[a]
    ]
    return max(torques) if torques else None


def _footprint(model: mujoco.MjModel, data: mujoco.MjData, body: int, ankle: int) -> Footprint:
    """The bounds of a body's collision geoms in its own frame (x, y), underside z."""
    geoms = [
        g for g in range(model.ngeom) if model.geom_bodyid[g] == body and _is_collision(model, g)
    ]
    rotation_body = data.xmat[body].reshape(3, 3)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    points = []
    for g in geoms:
        rotation_geom = data.geom_xmat[g].reshape(3, 3)
        box = model.geom_aabb[g]
        # The geom's own bounding box (a mesh's bounds), its corners in the body's frame.
        local = box[:3] + corners * box[3:]
        world = data.geom_xpos[g] + local @ rotation_geom.T
        points.append((world - data.xpos[body]) @ rotation_body)
    every = np.concatenate(points)
    level = bool(rotation_body[2, 2] > math.cos(math.radians(2.0)))
    low, high = every.min(axis=0), every.max(axis=0)
    anchor = (data.xanchor[ankle] - data.xpos[body]) @ rotation_body
    return Footprint(
        body=model.body(body).name,
        geoms=tuple(model.geom(g).name or f"geom {g}" for g in geoms),
        lower_m=(float(low[0]), float(low[1]), float(low[2])),
        upper_m=(float(high[0]), float(high[1]), float(low[2])),
        level=level,
        ankle_m=(float(anchor[0]), float(anchor[1]), float(anchor[2])),
    )


def _lowest(model: mujoco.MjModel, data: mujoco.MjData, geom: int) -> float:
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    box = model.geom_aabb[geom]
    world = (
        data.geom_xpos[geom] + (box[:3] + corners * box[3:]) @ data.geom_xmat[geom].reshape(3, 3).T
    )
    return float(world[:, 2].min())


def _side_of(name: str) -> str | None:
    lower = name.lower()
    for side, marks in (("left", ("left", "_l_", "l_")), ("right", ("right", "_r_", "r_"))):
        if any(mark in lower for mark in marks[:1]) or lower.startswith(marks[2]):
            return side
        if lower.endswith(("_l", "_left") if side == "left" else ("_r", "_right")):
            return side
    return None


def _roles(
    model: mujoco.MjModel, data: mujoco.MjData, joints: Sequence[int], side: str
) -> list[str]:
    axes = [_role_axis(data.xaxis[j]) for j in joints]
    names = [model.joint(j).name for j in joints]
    listed = ", ".join(f'"{n}"' for n in names)
    fix = f"[legs] {side} = [{listed}] and the roles in its comment"
    for name, axis, j in zip(names, axes, joints, strict=True):
        if axis is None:
            raw = np.round(data.xaxis[j], 3).tolist()
            raise SurveyError(
                f"the role of joint {name}",
                f"its axis {raw} is more than {math.degrees(AXIS_TOLERANCE_RAD):.0f} deg from "
                "the trunk's x, y and z",
                fix,
            )
    pitches = [k for k, axis in enumerate(axes) if axis == 1]
    if len(pitches) < 2:
        raise SurveyError(
            f"the {side} leg's hip, knee and ankle",
            f"its hinges {names} have {len(pitches)} about the trunk's y (a leg needs a hip "
            "and a knee pitch)",
            fix,
        )
    height = [float(data.xanchor[j][2]) for j in joints]
    order = sorted(pitches, key=lambda k: -height[k])
    roles = [""] * len(joints)
    if len(order) == 2:
        roles[order[0]], roles[order[1]] = "hip_pitch", "knee"
    elif len(order) == 3:
        roles[order[0]], roles[order[1]], roles[order[2]] = "hip_pitch", "knee", "ankle_pitch"
    else:
        raise SurveyError(
            f"the {side} leg's knee",
            f"{len(order)} hinges about y ({', '.join(names[k] for k in order)}): which "
            "is the knee?",
            fix,
        )
    knee_z = height[order[1]]
    for k, axis in enumerate(axes):
        if roles[k]:
            continue
        place = "hip" if height[k] > knee_z else "ankle"
        roles[k] = f"{place}_{'roll' if axis == 0 else 'yaw'}"
    taken = [r for r in roles]
    for role in set(taken):
        if taken.count(role) > 1:
            twice = [names[k] for k, r in enumerate(roles) if r == role]
            raise SurveyError(
                f"the {side} leg's {role.replace('_', ' ')}",
                f"two hinges have that axis and place ({', '.join(twice)})",
                fix,
            )
    return roles


def survey_model(path: str | Path) -> ModelSurvey:
    """Read a URDF or MJCF and find its trunk, legs, roles and feet.

    Args:
        path: The model file.

    Raises:
        SurveyError: Something the model does not decide: the message names it and the robot
            file's line to write by hand.
    """
    path = Path(path)
    spec = load_spec(path)
    trunk_spec = find_trunk(spec)
    trunk_name = str(trunk_spec.name)
    base = tuple(str(j.name) for j in trunk_spec.joints)
    if not base:
        trunk_spec.add_freejoint(name="survey_base")
    try:
        model = spec.compile()
    except Exception as error:
        message = " ".join(str(error).split())
        raise SurveyError(
            "anything", f"MuJoCo cannot compile {path.name} ({message})", ""
        ) from None
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    trunk = int(model.body(trunk_name).id)
    # Collision geoms below the trunk, lowest first; the feet are the two lowest whose chains
    # from the trunk share no hinge.
    found: list[tuple[float, int, list[int]]] = []
    for g in range(model.ngeom):
        body = int(model.geom_bodyid[g])
        if body == trunk or not _is_collision(model, g):
            continue
        chain = [
            j
            for j in _chain(model, trunk, body)
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
        ]
        if chain:
            found.append((_lowest(model, data, g), body, chain))
    found.sort()
    if not found:
        raise SurveyError(
            "the legs", "no collision geometry hangs below the trunk on hinges", "[legs] and [feet]"
        )
    first = found[0]
    # The other foot: the lowest geom on another branch (its chain is not a part of the
    # first's, nor the first's of its). Joints the two chains share (a waist between the
    # pelvis and the hips) are not a leg's: they are held, as arms are.
    second = next(
        (f for f in found if f[2][-1] not in first[2] and first[2][-1] not in f[2]),
        None,
    )
    if second is None:
        raise SurveyError(
            "the second leg",
            "every collision geom below the trunk hangs on the same chain as "
            f"{model.body(first[1]).name}'s",
            "[legs] right = [...] and left = [...]",
        )
    shared = 0
    while shared < min(len(first[2]), len(second[2])) and first[2][shared] == second[2][shared]:
        shared += 1
    first = (first[0], first[1], first[2][shared:])
    second = (second[0], second[1], second[2][shared:])
    legs = [first, second]
    sides = _sides(model, data, legs)
    surveyed: list[LegSurvey] = []
    for side, (_, body, chain) in sorted(
        zip(sides, legs, strict=True), key=lambda p: p[0] != "right"
    ):
        roles = _roles(model, data, chain, side)
        joints = tuple(
            LegJoint(
                name=model.joint(j).name,
                role=role,
                axis=tuple(float(v) for v in data.xaxis[j]),  # type: ignore[arg-type]
                anchor_m=tuple(float(v) for v in data.xanchor[j]),  # type: ignore[arg-type]
                range_rad=(float(model.jnt_range[j, 0]), float(model.jnt_range[j, 1])),
                effort_nm=(
                    float(model.jnt_actfrcrange[j, 1])
                    if model.jnt_actfrclimited[j] and model.jnt_actfrcrange[j, 1] > 0
                    else None
                ),
                gear_nm=_gear_torque(model, j),
            )
            for j, role in zip(chain, roles, strict=True)
        )
        foot = _footprint(model, data, body, chain[-1])
        geoms = [
            g
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == body and _is_collision(model, g)
        ]
        surveyed.append(
            LegSurvey(
                side=side,
                joints=joints,
                foot=foot,
                ankle_m=joints[-1].anchor_m,
                sole_z_m=min(_lowest(model, data, g) for g in geoms),
            )
        )
    legs_names = {j.name for leg in surveyed for j in leg.joints}
    held = tuple(
        (str(model.joint(j).name), float(model.jnt_range[j, 0]), float(model.jnt_range[j, 1]))
        for j in range(model.njnt)
        if int(model.jnt_type[j])
        in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        and model.joint(j).name not in legs_names
        and model.joint(j).name not in base
        and int(model.jnt_bodyid[j]) != trunk
    )
    planar_base = bool(base) and not any(
        model.jnt_type[model.joint(name).id] == mujoco.mjtJoint.mjJNT_FREE for name in base
    )
    all_pitch = all(
        j.role in ("hip_pitch", "knee", "ankle_pitch") for leg in surveyed for j in leg.joints
    )
    return ModelSurvey(
        path=path,
        trunk=trunk_name,
        base_joints=base,
        planar=all_pitch and (planar_base or not base),
        legs=(surveyed[0], surveyed[1]),
        held=held,
        mass_kg=float(model.body_subtreemass[0]),
        com_m=(
            float(data.subtree_com[0][0]),
            float(data.subtree_com[0][1]),
            float(data.subtree_com[0][2]),
        ),
    )


def _sides(
    model: mujoco.MjModel, data: mujoco.MjData, legs: list[tuple[float, int, list[int]]]
) -> list[str]:
    """Right or left for each of two legs: by the hip's y (right is -y), or, for legs side by
    side in the sagittal plane, by their names."""
    hips = [float(data.xanchor[chain[0]][1]) for _, _, chain in legs]
    if abs(hips[0] - hips[1]) > 1e-3:
        return ["right", "left"] if hips[0] < hips[1] else ["left", "right"]
    named = [
        _side_of(model.joint(chain[0]).name) or _side_of(model.body(body).name)
        for _, body, chain in legs
    ]
    if named[0] is None and named[1] is not None:
        named[0] = "left" if named[1] == "right" else "right"
    if named[1] is None and named[0] is not None:
        named[1] = "left" if named[0] == "right" else "right"
    if named[0] is None or named[0] == named[1]:
        return ["right", "left"]  # the model's first leg is called the right one
    return [str(named[0]), str(named[1])]
