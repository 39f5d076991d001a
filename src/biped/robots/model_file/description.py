"""A robot described by a TOML file that names a URDF or MJCF model and its parts.

The TOML says which model file to load and what in it is what: the trunk, each leg's joints
from hip to ankle, each foot's sole, how the leg joints are driven, the posture of every
other joint, and the walk. Numbers are written as in the parameter files (``{ value = 0.8,
unit = "m" }``) or as a bare number in the unit the field names (SI); units must be of the
field's kind (:mod:`biped.units`). ``README.md`` ("Walk your own biped") describes the format
field by field; ``examples/robots/`` has complete files.

:func:`load_description` reads and checks everything that can be checked without the model
(required fields, types, units, ranges); names are checked against the model by
:mod:`biped.robots.model_file.model`. Every error names the field as the file spells it.
"""

from __future__ import annotations

import importlib.util
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from biped.errors import ValidationError
from biped.param_file import load_toml
from biped.units import UNIT_KINDS, UnitKind, to_si

__all__ = [
    "DriveSpec",
    "FootSpec",
    "RobotDescription",
    "WalkSpec",
    "load_description",
]

_KIND = {kind.name: kind for kind in UNIT_KINDS}
_NAME = re.compile(r"[a-z][a-z0-9_]{0,39}")
_SECTIONS = ("robot", "trunk", "legs", "feet", "drive", "posture", "walk", "stabilizer")
# The [stabilizer] entries (biped.control.stabilizer) and the kind of each.
_STABILIZER_KINDS = {
    "dcm_time_constant": "time",
    "zmp_shift_limit": "length",
    "ankle_joints": "count",
    "com_gain": "ratio",
    "com_integral_time": "time",
    "com_shift_limit": "length",
    "load_length": "length",
    "load_time": "time",
    "load_decay": "time",
    "velocity_filter": "time",
}
_DRIVE_FIELDS = ("actuators", "torque_limit", "kp", "kd")


@dataclass(frozen=True)
class FootSpec:
    """One foot's sole: a geom of the model, or a box the loader adds to a body.

    Attributes:
        geom: An existing geom of the model (its box, or the box around it, is the sole);
            None when the loader adds a box.
        body: The body the added box is fixed to (the foot link).
        size_m: Full lengths of the added box along the body's x, y, z in [m].
        pos_m: Centre of the added box in the body's frame in [m].
    """

    geom: str | None = None
    body: str | None = None
    size_m: tuple[float, float, float] | None = None
    pos_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class DriveSpec:
    """How one leg joint is driven: a torque-limited PD, or the model's own actuator.

    Attributes:
        model_actuator: Use the model's actuator on this joint as it is.
        torque_limit_nm: Largest torque magnitude in [N·m]; None: the model's effort limit.
        kp_nm_rad: Proportional gain in [N·m/rad].
        kd_nms_rad: Derivative gain in [N·m·s/rad].
    """

    model_actuator: bool = False
    torque_limit_nm: float | None = None
    kp_nm_rad: float = 0.0
    kd_nms_rad: float = 0.0


@dataclass(frozen=True)
class WalkSpec:
    """The walk a model-file robot plans by default.

    Attributes:
        com_height_m: Height of the centre of mass (3D) or of the hip (planar) above the
            floor in [m].
        step_length_m: Distance between successive footprints in [m].
        step_period_s: Time of one step in [s].
        double_support_s: Time both feet are down in each step in [s].
        foot_lift_m: Height of the swing foot's apex in [m].
        zmp_inset_m: How far inside each ankle, towards the other foot, a 3D walk's ZMP
            reference runs in single support in [m] (optional, 0 by default).
        trunk_pitch_rad: A planar walk's constant trunk pitch in [rad] (optional, 0: upright;
            > 0 leans forward).
        foot_angles_rad: A planar walk's toe-off and heel-strike angles in [rad] (optional:
            None takes the defaults', seed 000's 15 deg).
    """

    com_height_m: float
    step_length_m: float
    step_period_s: float
    double_support_s: float
    foot_lift_m: float
    zmp_inset_m: float = 0.0
    trunk_pitch_rad: float = 0.0
    foot_angles_rad: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if not self.double_support_s < self.step_period_s:
            raise ValidationError(
                "walk.double_support",
                self.double_support_s,
                f"shorter than walk.step_period ({self.step_period_s} s)",
                "s",
            )


@dataclass(frozen=True)
class RobotDescription:
    """Everything a robot file says, checked, numbers in SI.

    Attributes:
        path: The robot file.
        name: The robot's name (``--robot``), lower case, digits and ``_``.
        title: One line saying what it is.
        source: Where the model comes from.
        model_path: The URDF or MJCF file, resolved.
        planar: A sagittal-plane biped (walked by seed 000's method) instead of a 3D one.
        trunk: The trunk (pelvis) body.
        legs: Right leg's joints then left leg's, each from hip to ankle.
        feet: Right foot's sole, then left's.
        drives: Leg joint → how it is driven.
        posture_rad: Every other joint held at this angle [rad] (or position [m]).
        walk: The default walk.
        stabilizer: The ``[stabilizer]`` entries the file gives: key → (value in SI, its
            source); ``enabled`` is 1.0 or 0.0.
    """

    path: Path
    name: str
    title: str
    source: str
    model_path: Path
    planar: bool
    trunk: str
    legs: tuple[tuple[str, ...], tuple[str, ...]]
    feet: tuple[FootSpec, FootSpec]
    drives: Mapping[str, DriveSpec]
    posture_rad: Mapping[str, float]
    walk: WalkSpec
    stabilizer: Mapping[str, tuple[float, str]] = field(default_factory=dict)

    @property
    def joints(self) -> tuple[str, ...]:
        """The leg joints, right leg hip to ankle, then left."""
        return (*self.legs[0], *self.legs[1])


def load_description(path: str | Path) -> RobotDescription:
    """Read and check a robot file.

    Args:
        path: The TOML file (``--robot-file``).

    Raises:
        ValidationError: The file cannot be read, a field is missing, of the wrong type or
            unit, or out of range; the model file does not exist. The error names the field.
    """
    path = Path(path)
    try:
        raw = load_toml(path)
    except ValidationError as error:  # named as what it is here
        raise ValidationError("robot file", error.value, error.valid) from None
    unknown = sorted(set(raw) - set(_SECTIONS))
    if unknown:
        raise ValidationError(f"{path.name} section", unknown[0], f"one of {list(_SECTIONS)}")
    robot = _table(raw, "robot")
    name = _string(robot, "robot.name")
    if not _NAME.fullmatch(name):
        raise ValidationError("robot.name", name, "lower case letters, digits and _, up to 40")
    legs_table = _table(raw, "legs")
    legs = (_names(legs_table, "legs.right"), _names(legs_table, "legs.left"))
    joints = (*legs[0], *legs[1])
    if len(set(joints)) != len(joints):
        raise ValidationError("legs", joints, "each joint in one leg only, once")
    if len(legs[0]) != len(legs[1]):
        raise ValidationError("legs.left", list(legs[1]), f"{len(legs[0])} joints, as legs.right")
    feet_table = _table(raw, "feet")
    feet = (_foot(feet_table, "right"), _foot(feet_table, "left"))
    posture = _table(raw, "posture", required=False)
    held = {key: _quantity(posture, f"posture.{key}", "angle") for key in posture}
    overlap = sorted(set(held) & set(joints))
    if overlap:
        raise ValidationError(f"posture.{overlap[0]}", overlap[0], "a joint that is not a leg's")
    return RobotDescription(
        path=path,
        name=name,
        title=_string(robot, "robot.title", required=False) or name,
        source=_string(robot, "robot.source", required=False) or str(path.name),
        model_path=_model_path(robot.get("model"), path),
        planar=_bool(robot, "robot.planar"),
        trunk=_string(_table(raw, "trunk"), "trunk.body"),
        legs=legs,
        feet=feet,
        drives=_drives(_table(raw, "drive"), joints),
        posture_rad=held,
        walk=_walk(_table(raw, "walk"), _bool(robot, "robot.planar")),
        stabilizer=_stabilizer(_table(raw, "stabilizer", required=False), path.name),
    )


def _table(raw: Mapping[str, Any], key: str, required: bool = True) -> Mapping[str, Any]:
    value = raw.get(key)
    if value is None and not required:
        return {}
    if not isinstance(value, Mapping):
        raise ValidationError(f"[{key}]", value, "a table (see examples/robots/)")
    return value


def _string(table: Mapping[str, Any], field: str, required: bool = True) -> str:
    value = table.get(field.rpartition(".")[2])
    if value is None and not required:
        return ""
    if not isinstance(value, str) or not value:
        raise ValidationError(field, value, "a non-empty string")
    return value


def _bool(table: Mapping[str, Any], field: str) -> bool:
    value = table.get(field.rpartition(".")[2])
    if not isinstance(value, bool):
        raise ValidationError(field, value, "true or false")
    return value


def _names(table: Mapping[str, Any], field: str) -> tuple[str, ...]:
    value = table.get(field.rpartition(".")[2])
    if not isinstance(value, list) or not 2 <= len(value) <= 8:
        raise ValidationError(field, value, "a list of 2 to 8 joint names, hip to ankle")
    if not all(isinstance(item, str) and item for item in value):
        raise ValidationError(field, value, "joint names (strings)")
    return tuple(value)


def _quantity(table: Mapping[str, Any], field: str, kind: str) -> float:
    """A number written bare (in SI) or as ``{ value, unit }`` of the field's kind."""
    value = table.get(field.rpartition(".")[2])
    unit_kind = _KIND[kind]
    if isinstance(value, Mapping):
        if "value" not in value or not set(value) <= {"value", "unit", "source"}:
            raise ValidationError(field, value, "a number or a table of value, unit, source")
        return to_si(field, value["value"], value.get("unit", _si(unit_kind)), unit_kind)
    if value is None:
        raise ValidationError(field, None, f"a {kind} ({', '.join(unit_kind.unit_names)})")
    return to_si(field, value, _si(unit_kind), unit_kind)


def _si(kind: UnitKind) -> str:
    return next(unit for unit, factor in kind.units if factor == 1.0)


def _vector(value: object, field: str) -> tuple[float, float, float]:
    if (
        not isinstance(value, list)
        or len(value) != 3
        or not all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        )
    ):
        raise ValidationError(field, value, "three finite numbers [m]")
    return (float(value[0]), float(value[1]), float(value[2]))


def _foot(table: Mapping[str, Any], side: str) -> FootSpec:
    foot = _table(table, side)
    where = f"feet.{side}"
    if ("geom" in foot) == ("box" in foot):
        raise ValidationError(where, dict(foot), "either geom = NAME or box = { body, size }")
    if "geom" in foot:
        return FootSpec(geom=_string(foot, f"{where}.geom"))
    box = _table(foot, "box")
    size = _vector(box.get("size"), f"{where}.box.size")
    if not all(0.0 < s <= 2.0 for s in size):
        raise ValidationError(f"{where}.box.size", list(size), "lengths in (0, 2] m")
    pos = _vector(box.get("pos", [0.0, 0.0, 0.0]), f"{where}.box.pos")
    return FootSpec(body=_string(box, f"{where}.box.body"), size_m=size, pos_m=pos)


def _drive(table: Mapping[str, Any], where: str, base: DriveSpec) -> DriveSpec:
    if table.get("actuators") == "model":
        return DriveSpec(model_actuator=True)
    if "actuators" in table:
        raise ValidationError(f"{where}.actuators", table["actuators"], '"model" or left out')
    limit = (
        _quantity(table, f"{where}.torque_limit", "torque")
        if "torque_limit" in table
        else base.torque_limit_nm
    )
    if limit is not None and limit <= 0.0:
        raise ValidationError(f"{where}.torque_limit", limit, "a torque > 0", "N*m")
    kp = _quantity(table, f"{where}.kp", "rotary stiffness") if "kp" in table else base.kp_nm_rad
    kd = _quantity(table, f"{where}.kd", "rotary damping") if "kd" in table else base.kd_nms_rad
    return DriveSpec(False, limit, kp, kd)


def _drives(table: Mapping[str, Any], joints: tuple[str, ...]) -> dict[str, DriveSpec]:
    per_joint = {key: value for key, value in table.items() if key not in _DRIVE_FIELDS}
    unknown = sorted(set(per_joint) - set(joints))
    if not all(isinstance(value, Mapping) for value in per_joint.values()):
        raise ValidationError("drive", sorted(per_joint), f"fields {_DRIVE_FIELDS} or joint tables")
    if unknown:
        raise ValidationError(f"drive.{unknown[0]}", unknown[0], f"a leg joint: {list(joints)}")
    base = _drive({k: v for k, v in table.items() if k not in per_joint}, "drive", DriveSpec())
    drives = {
        j: _drive(per_joint[j], f"drive.{j}", base) if j in per_joint else base for j in joints
    }
    for joint, drive in drives.items():
        if not drive.model_actuator and drive.kp_nm_rad <= 0.0:
            raise ValidationError(f"drive.{joint}.kp", drive.kp_nm_rad, "a gain > 0", "N*m/rad")
    return drives


_PLANAR_WALK = ("trunk_pitch", "toe_off_angle", "heel_strike_angle")


def _walk(table: Mapping[str, Any], planar: bool) -> WalkSpec:
    for key in _PLANAR_WALK:
        if key in table and not planar:
            raise ValidationError(f"walk.{key}", table[key], "left out (a planar robot's only)")
    trunk = _quantity(table, "walk.trunk_pitch", "angle") if "trunk_pitch" in table else 0.0
    if not abs(trunk) < math.pi / 4:
        raise ValidationError("walk.trunk_pitch", trunk, "an angle within ±45 deg", "rad")
    angles = None
    if "toe_off_angle" in table or "heel_strike_angle" in table:
        angles = (
            _foot_angle(table, "walk.toe_off_angle"),
            _foot_angle(table, "walk.heel_strike_angle"),
        )
    return WalkSpec(
        com_height_m=_positive(table, "walk.com_height", "length"),
        step_length_m=_positive(table, "walk.step_length", "length"),
        step_period_s=_positive(table, "walk.step_period", "time"),
        double_support_s=_positive(table, "walk.double_support", "time"),
        foot_lift_m=_positive(table, "walk.foot_lift", "length"),
        zmp_inset_m=_quantity(table, "walk.zmp_inset", "length") if "zmp_inset" in table else 0.0,
        trunk_pitch_rad=trunk,
        foot_angles_rad=angles,
    )


def _foot_angle(table: Mapping[str, Any], field: str) -> float:
    value = _quantity(table, field, "angle")
    if not 0.0 < value < math.pi / 2:
        raise ValidationError(field, value, "an angle in (0, 90) deg", "rad")
    return value


def _stabilizer(table: Mapping[str, Any], file: str) -> dict[str, tuple[float, str]]:
    """The [stabilizer] entries: ``enabled`` (true or false) and the gains, each of its kind."""
    entries: dict[str, tuple[float, str]] = {}
    for key, value in table.items():
        where = f"stabilizer.{key}"
        if key == "enabled":
            entries[key] = (1.0 if _bool(table, where) else 0.0, f"robot file {file}")
            continue
        if key not in _STABILIZER_KINDS:
            valid = ["enabled", *_STABILIZER_KINDS]
            raise ValidationError(f"stabilizer.{key}", key, f"one of {valid}")
        source = value.get("source") if isinstance(value, Mapping) else None
        written = f"robot file {file}" + (f": {source}" if isinstance(source, str) else "")
        entries[key] = (_quantity(table, where, _STABILIZER_KINDS[key]), written)
    return entries


def _positive(table: Mapping[str, Any], field: str, kind: str) -> float:
    value = _quantity(table, field, kind)
    if value <= 0.0:
        raise ValidationError(field, value, f"a {kind} > 0", _si(_KIND[kind]))
    return value


def _model_path(value: object, robot_file: Path) -> Path:
    """The model file: relative to the robot file, or inside an installed package."""
    if isinstance(value, str) and value:
        path = (robot_file.parent / value).resolve()
    elif isinstance(value, Mapping) and set(value) == {"package", "path"}:
        package, inside = value["package"], value["path"]
        if not isinstance(package, str) or not isinstance(inside, str):
            raise ValidationError("robot.model", dict(value), "{ package = NAME, path = PATH }")
        spec = importlib.util.find_spec(package) if _NAME.fullmatch(package) else None
        if spec is None or spec.origin is None:
            raise ValidationError(
                "robot.model.package",
                package,
                "an installed package (pip install it; the examples' models come with "
                "pip install 'biped[models]')",
            )
        path = Path(spec.origin).parent / inside
    else:
        raise ValidationError(
            "robot.model", value, "a path relative to the robot file, or { package, path }"
        )
    if not path.is_file():
        raise ValidationError("robot.model", str(path), "an existing URDF or MJCF file")
    if path.suffix.lower() not in (".urdf", ".xml"):
        raise ValidationError("robot.model", str(path), "a .urdf or .xml (MJCF) file")
    return path
