"""The MuJoCo model of a robot file: its URDF or MJCF, with what a walk needs added.

:func:`build_model` loads the model file into a ``mujoco.MjSpec`` and checks every name the
robot file gives against it (listing the names that exist when one is not there), then adds
what the file lacks, each addition recorded in :attr:`BuiltModel.added`:

- a base: a free joint on the trunk (3D), or slide x, slide z and a hinge about y (planar),
  unless the trunk already has joints to the world (Gymnasium's walker2d has the planar
  three);
- a sole box on a foot body where the robot file asks for one (``feet.<side>.box``);
- a floor plane where the model has none;
- a torque motor on each leg joint driven by a PD (``[drive]``), its range the torque limit
  (the robot file's, or else the model's effort limit), replacing any actuator the model had
  on that joint; joints driven by ``actuators = "model"`` keep theirs. The joint's own
  actuator force range (a URDF's effort, which MuJoCo clamps at too) is set to the same
  limit: a file's ``torque_limit`` replaces the model's effort, above it or below, since the
  robot file's job is to state the drive (the replacement is listed in ``added``);
- the physics timestep of the robot's parameters.

The legs must be chains: each joint's body a descendant of the previous joint's, the hip's
a descendant of the trunk, every joint a hinge with limits. The trunk is placed so that, at
zero joint angles and the posture of the other joints, the lower sole touches the floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from biped.errors import ValidationError
from biped.robots.model_file.description import RobotDescription
from biped.robots.robot import ModelNames

__all__ = ["BASE_JOINTS", "FLOOR", "BuiltModel", "build_model", "compile_spec"]

FLOOR = "floor"
"""The floor geom the loader adds when the model has no plane."""

BASE_JOINTS: tuple[str, str, str] = ("base_x", "base_z", "base_pitch")
"""The planar base the loader adds: slide x [m], slide z [m], hinge about +y [rad]."""


@dataclass(frozen=True)
class BuiltModel:
    """A robot file's model, ready to compile.

    The model's form is its MJCF text (``MjSpec.to_xml``, which writes 6 significant
    digits): the kinematics, the runs and ``biped model`` all compile that text, so they agree
    to the last digit.

    Attributes:
        xml: The edited model as MJCF text.
        names: The names a run needs.
        added: What the loader added or chose, one line each (shown in summaries).
    """

    xml: str
    names: ModelNames
    added: tuple[str, ...]

    @property
    def spec(self) -> mujoco.MjSpec:
        """A fresh spec parsed from :attr:`xml`, to edit."""
        return mujoco.MjSpec.from_string(self.xml)


def compile_spec(spec: mujoco.MjSpec, where: str) -> mujoco.MjModel:
    """Compile a spec, passing MuJoCo's own message on as a one-line error.

    Args:
        spec: The spec.
        where: The file the model comes from, for the message.

    Raises:
        ValidationError: MuJoCo refuses the model.
    """
    try:
        return spec.compile()
    except Exception as error:  # MuJoCo raises ValueError; its text says what is wrong
        message = " ".join(str(error).split())
        raise ValidationError(
            "robot.model", where, f"a model MuJoCo compiles ({message})"
        ) from None


def _load(desc: RobotDescription) -> mujoco.MjSpec:
    try:
        spec = mujoco.MjSpec.from_file(str(desc.model_path))
    except Exception as error:
        message = " ".join(str(error).split())
        raise ValidationError(
            "robot.model", str(desc.model_path), f"a URDF or MJCF MuJoCo reads ({message})"
        ) from None
    # Asset folders made absolute, so the model's MJCF text compiles from anywhere.
    folder = desc.model_path.parent
    spec.meshdir = str((folder / spec.meshdir).resolve())
    spec.texturedir = str((folder / spec.texturedir).resolve())
    return spec


def _names_of(elements: list[mujoco.MjsElement]) -> list[str]:
    return sorted(e.name for e in elements if e.name)


def _check_body(spec: mujoco.MjSpec, name: str, field: str) -> mujoco.MjsBody:
    body = spec.body(name)
    if body is None:
        known = _names_of(spec.bodies)
        raise ValidationError(field, name, f"a body of the model: {', '.join(known)}")
    return body


def _ancestors(body: mujoco.MjsBody) -> list[str]:
    out = []
    parent = body.parent
    while parent is not None and parent.name != "world":
        out.append(parent.name)
        parent = parent.parent
    return out


def _check_legs(spec: mujoco.MjSpec, desc: RobotDescription) -> None:
    joints = _names_of(spec.joints)
    for side, leg in zip(("right", "left"), desc.legs, strict=True):
        previous = desc.trunk
        for joint_name in leg:
            joint = spec.joint(joint_name)
            if joint is None:
                raise ValidationError(
                    f"legs.{side}", joint_name, f"a joint of the model: {', '.join(joints)}"
                )
            if joint.type != mujoco.mjtJoint.mjJNT_HINGE:
                raise ValidationError(f"legs.{side}", joint_name, "a hinge joint")
            body = joint.parent
            if previous not in _ancestors(body):
                raise ValidationError(
                    f"legs.{side}",
                    list(leg),
                    f"a chain from the trunk down: {joint_name}'s body {body.name} is not "
                    f"below {previous}",
                )
            previous = body.name


def _add_base(
    spec: mujoco.MjSpec, desc: RobotDescription, trunk: mujoco.MjsBody
) -> tuple[str, ...]:
    if trunk.joints:
        return tuple(j.name for j in trunk.joints)
    if trunk.parent.name != "world":
        raise ValidationError("trunk.body", desc.trunk, "a body attached to the world")
    if not desc.planar:
        trunk.add_freejoint(name="base")
        return ("base",)
    for name, kind, axis in zip(
        BASE_JOINTS,
        (mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_HINGE),
        ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
        strict=True,
    ):
        trunk.add_joint(name=name, type=kind, axis=axis)
    return BASE_JOINTS


def _soles(
    spec: mujoco.MjSpec, desc: RobotDescription, added: list[str]
) -> tuple[list[str], list[str]]:
    soles, feet = [], []
    for side, foot in zip(("right", "left"), desc.feet, strict=True):
        if foot.geom is not None:
            geom = spec.geom(foot.geom)
            if geom is None:
                known = _names_of(spec.geoms)
                raise ValidationError(
                    f"feet.{side}.geom", foot.geom, f"a geom of the model: {', '.join(known)}"
                )
            soles.append(foot.geom)
            feet.append(geom.parent.name)
            continue
        assert foot.body is not None and foot.size_m is not None
        body = _check_body(spec, foot.body, f"feet.{side}.box.body")
        name = f"{side}_sole"
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[s / 2.0 for s in foot.size_m],
            pos=list(foot.pos_m),
            rgba=[0.2, 0.2, 0.2, 1.0],
        )
        added.append(f"sole box {name} on {foot.body}: {foot.size_m} m at {foot.pos_m} m")
        soles.append(name)
        feet.append(foot.body)
    return soles, feet


def _actuators(spec: mujoco.MjSpec, desc: RobotDescription, added: list[str]) -> list[str]:
    names = []
    for joint_name in desc.joints:
        drive = desc.drives[joint_name]
        existing = [a for a in spec.actuators if a.target == joint_name]
        if drive.model_actuator:
            if not existing:
                raise ValidationError(
                    f"drive.{joint_name}.actuators", "model", "a joint the model has an actuator on"
                )
            names.append(existing[0].name or joint_name)
            continue
        for actuator in existing:
            spec.delete(actuator)
        joint = spec.joint(joint_name)
        effort = _effort_limit_nm(joint)
        limit = drive.torque_limit_nm
        if limit is None:
            if effort is None:
                raise ValidationError(
                    f"drive.{joint_name}.torque_limit",
                    None,
                    "a torque (the model has no effort limit)",
                )
            limit = effort
            added.append(f"{joint_name}: torque limit {limit:g} N*m from the model's effort limit")
        elif effort is not None and effort != limit:
            added.append(
                f"{joint_name}: torque limit {limit:g} N*m from the robot file, in place of the "
                f"model's effort limit {effort:g} N*m"
            )
        name = f"{joint_name}_motor"
        actuator = spec.add_actuator(
            name=name, target=joint_name, trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        actuator.set_to_motor()
        actuator.ctrlrange = [-limit, limit]
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        # MuJoCo also clamps the joint's total actuator force at its own range (a URDF's
        # effort): the drive's limit is the one in force, above the model's effort or below.
        joint.actfrcrange = [-limit, limit]
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        names.append(name)
    return names


def _effort_limit_nm(joint: mujoco.MjsJoint) -> float | None:
    """The model's effort limit of a joint (its actuator force range) in [N·m]; None without."""
    if joint.actfrclimited == mujoco.mjtLimited.mjLIMITED_FALSE:
        return None
    upper = float(joint.actfrcrange[1])
    return upper if upper > 0.0 else None


def _has_plane(spec: mujoco.MjSpec) -> bool:
    return any(g.type == mujoco.mjtGeom.mjGEOM_PLANE for g in spec.geoms)


def build_model(desc: RobotDescription, timestep_s: float) -> BuiltModel:
    """The robot file's model with its base, soles, floor and motors.

    Args:
        desc: The robot file.
        timestep_s: Physics timestep in [s].

    Raises:
        ValidationError: The model cannot be read or compiled, a name is not in it (the
            message lists those that are), or the legs are not chains from the trunk down.
    """
    spec = _load(desc)
    where = str(desc.model_path)
    trunk = _check_body(spec, desc.trunk, "trunk.body")
    _check_legs(spec, desc)
    for joint_name in desc.posture_rad:
        if spec.joint(joint_name) is None:
            known = _names_of(spec.joints)
            raise ValidationError(
                f"posture.{joint_name}", joint_name, f"a joint of the model: {', '.join(known)}"
            )
    added: list[str] = []
    had_base = bool(trunk.joints)
    base = _add_base(spec, desc, trunk)
    if not had_base:
        added.append(f"base joints {', '.join(base)} on {desc.trunk}")
    soles, feet = _soles(spec, desc, added)
    if not _has_plane(spec):
        spec.worldbody.add_geom(name=FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05])
        added.append(f"floor plane {FLOOR}")
    actuators = _actuators(spec, desc, added)
    spec.option.timestep = timestep_s
    names = ModelNames(
        trunk=desc.trunk,
        base_joints=base,
        legs=desc.legs,
        feet=(feet[0], feet[1]),
        soles=(soles[0], soles[1]),
        actuators=tuple(actuators),
    )
    if not had_base:
        _stand_on_floor(spec, names, desc, where, added)
    compile_spec(spec, where)
    xml = spec.to_xml()
    compile_spec(mujoco.MjSpec.from_string(xml), where)
    return BuiltModel(xml, names, tuple(added))


def _stand_on_floor(
    spec: mujoco.MjSpec, names: ModelNames, desc: RobotDescription, where: str, added: list[str]
) -> None:
    """Raise the trunk so that, at zero leg angles, the lower sole touches z = 0."""
    model = compile_spec(spec, where)
    data = mujoco.MjData(model)
    for joint_name, value in desc.posture_rad.items():
        data.qpos[model.jnt_qposadr[model.joint(joint_name).id]] = value
    mujoco.mj_kinematics(model, data)
    lowest = min(_lowest_point(model, data, model.geom(sole).id) for sole in names.soles)
    trunk = spec.body(desc.trunk)
    trunk.pos = [trunk.pos[0], trunk.pos[1], trunk.pos[2] - lowest]
    added.append(f"trunk raised by {-lowest:.4f} m so the soles touch the floor")


def _lowest_point(model: mujoco.MjModel, data: mujoco.MjData, geom: int) -> float:
    """Lowest z of a geom's bounding box corners in [m]."""
    centre = data.geom_xpos[geom]
    rotation = data.geom_xmat[geom].reshape(3, 3)
    half = model.geom_aabb[geom, 3:]
    offset = model.geom_aabb[geom, :3]
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    points = centre + (offset + corners * half) @ rotation.T
    return float(points[:, 2].min())
