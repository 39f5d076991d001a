"""The model a 3D model-file robot walks on: its MuJoCo model with the held joints welded.

A robot file drives its leg joints and holds every other joint (arms, waist, head) at its
``[posture]`` angle (0 when not given). The walk model makes "held" rigid: each held joint is
removed from the model and its angle folded into its body's pose, as if its motor held it
perfectly (assumed: a held joint's motor is stiff against what a walk asks of it). The
planner and the simulation then see the same rigid upper body, and every body's mass stays
where it is.

Contacts: only the floor touches the robot. Self-collisions are switched off (the legs of a
walk planned with the feet apart do not meet; a model's meshes that overlap at rest would
otherwise push each other), and on each foot body only its sole touches the floor (the sole
replaces the foot's own collision shapes, which the robot file says it covers). Every other
geom of the robot still touches the floor, so the fall detector sees a knee or a hand land.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np

from biped.errors import ValidationError
from biped.params import ParameterSet
from biped.robots.model_file.description import RobotDescription
from biped.robots.model_file.model import BuiltModel, compile_spec
from biped.robots.robot import ModelNames, RobotModel

__all__ = ["WalkModel", "WalkingFile", "build_walk_model"]


class WalkingFile(Protocol):
    """What a model file's walk experiments need of its robot
    (:class:`biped.robots.model_file.file_robot.FileRobot` is one): they are made by it, so
    they name it by this and do not import it.
    """

    @property
    def name(self) -> str:
        """The robot's name."""
        ...

    @property
    def description(self) -> RobotDescription:
        """The checked robot file."""
        ...

    def built(self, timestep_s: float | None = None) -> BuiltModel:
        """The robot file's model at a physics timestep (what the loader added in it).

        Args:
            timestep_s: Physics timestep in [s]; the defaults' when None.
        """
        ...

    def model(self, variant: str | None = None, params: ParameterSet | None = None) -> RobotModel:
        """The model with these parameters.

        Args:
            variant: The model variant; the default one when None.
            params: The robot's parameters; the shipped ones when None.
        """
        ...


@dataclass(frozen=True)
class WalkModel:
    """A 3D robot file's walk model.

    Attributes:
        model: The compiled model.
        xml: Its MJCF text.
        names: The names a run needs.
        floor: The floor geom.
        held: The joints welded at their posture angle.
    """

    model: mujoco.MjModel
    xml: str
    names: ModelNames
    floor: str
    held: tuple[str, ...]


def build_walk_model(xml: str, names: ModelNames, desc: RobotDescription) -> WalkModel:
    """The walk model of a robot file's model (module notes).

    Args:
        xml: The robot's model (:meth:`FileRobot.model`'s text: its friction applied).
        names: Its names.
        desc: The robot file (leg joints and the posture of the held ones).

    Raises:
        ValidationError: The model has no plane to walk on, or MuJoCo refuses the edit.
    """
    spec = mujoco.MjSpec.from_string(xml)
    legs = set(desc.joints)
    held = []
    for joint in list(spec.joints):
        if joint.name in legs or joint.name in names.base_joints:
            continue
        if joint.type not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            continue
        _weld(joint, desc.posture_rad.get(joint.name, 0.0))
        held.append(joint.name)
        spec.delete(joint)
    floor = ""
    feet = set(names.feet)
    for geom in spec.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_PLANE:
            floor = floor or geom.name
            continue
        if not (geom.contype or geom.conaffinity):
            continue  # a visual geom
        if geom.parent.name in feet and geom.name not in names.soles:
            geom.contype, geom.conaffinity = 0, 0
        else:
            geom.contype, geom.conaffinity = 1, 0  # touches the floor, never the robot
    if not floor:
        raise ValidationError("model", "floor", "a named plane geom (the loader adds one)")
    model = compile_spec(spec, str(desc.model_path))
    return WalkModel(model, spec.to_xml(), names, floor, tuple(held))


def _weld(joint: mujoco.MjsJoint, value: float) -> None:
    """Fold a held joint at ``value`` [rad] or [m] into its body's pose."""
    if value == 0.0:
        return
    body = joint.parent
    quat = np.array(body.quat, dtype=float)
    pos = np.array(body.pos, dtype=float)
    axis = np.array(joint.axis, dtype=float)
    axis /= np.linalg.norm(axis)
    offset = np.zeros(3)
    if joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
        offset = axis * value
        turn = np.array([1.0, 0.0, 0.0, 0.0])
    else:
        turn = np.zeros(4)
        mujoco.mju_axisAngle2Quat(turn, axis, value)
        anchor = np.array(joint.pos, dtype=float)
        turned = np.zeros(3)
        mujoco.mju_rotVecQuat(turned, anchor, turn)
        offset = anchor - turned  # the body turns about the joint's anchor, not its origin
    moved = np.zeros(3)
    mujoco.mju_rotVecQuat(moved, offset, quat)
    new_quat = np.zeros(4)
    mujoco.mju_mulQuat(new_quat, quat, turn)
    body.pos = pos + moved
    body.quat = new_quat
