"""MuJoCo models (MJCF) of planar6 and spatial10, generated from the parameter files.

Nothing here is a number of its own: link lengths and feet come from ``planar6.toml`` and
``spatial10.toml``, planar6's link masses from ``motors.toml`` [planar6_links], spatial10's
point masses from ``spatial10.toml`` [mass], the motors from ``motors.toml``, and what the
theses leave open (inertias, sole shapes, contact, the spatial10 gearhead) from
``physics.toml``, each entry marked "assumed" with its reason.

Joints
------
Every joint's MuJoCo axis is chosen so that its ``qpos`` *is* the robot's own joint angle:

- planar6: every hinge turns about world +y, distal link relative to proximal (the module
  notes of :mod:`biped.robots.planar6`), in the order of :data:`biped.robots.planar6.JOINTS`;
- spatial10: hinge axis = sign · world axis of :data:`biped.robots.spatial10.JOINT_SIGNS` and
  :data:`~biped.robots.spatial10.JOINT_AXES`, hip roll before hip pitch and ankle pitch before
  ankle roll going down the leg, as in :func:`biped.robots.spatial10.forward_kinematics`; the
  ``qpos`` of joint i is the thesis' θ(i+1).

All joint angles are zero with straight legs, flat feet and an upright trunk.

Motors
------
Each joint carries its gear-motor's mechanics as MuJoCo joint properties, integrated by the
physics engine: ``armature`` = reflected rotor inertia N²(J + J_g), ``damping`` = reflected
viscous friction N² b, ``frictionloss`` = Coulomb friction N τ_c (a dry-friction constraint,
which sticks at rest instead of chattering). The joint torque of the armature current comes
from a ``motor`` actuator (gear 1, control = joint torque in [N·m]) that
:class:`biped.sim.mujoco_plant.MujocoPlant` feeds from the electrical model.

Contact
-------
Only the soles, shanks and trunk collide, and only with the floor (the legs never touch each
other in these gaits). Soles are boxes (four corner contacts when flat), with elliptic
friction cones, torsional friction, a stiff critically damped contact (``solref``) and a hard
impedance (``solimp``), and ``impratio`` > 1 so that static friction holds: ``physics.toml``
[contact] gives the values and why.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass

from biped.actuation.motor import Gearhead, GearMotor, load_gear_motor
from biped.params import Section, load_data_file
from biped.robots.planar6 import JOINTS as PLANAR6_JOINTS
from biped.robots.planar6 import Planar6Params
from biped.robots.spatial10 import JOINT_AXES, JOINT_SIGNS, Spatial10Params
from biped.robots.spatial10 import JOINTS as SPATIAL10_JOINTS

__all__ = [
    "FLOOR_GEOM",
    "PLANAR6_FREE_BASE",
    "PhysicsParams",
    "planar6_mjcf",
    "planar6_motors",
    "single_joint_mjcf",
    "spatial10_floor_z_m",
    "spatial10_mjcf",
    "spatial10_motors",
]

FLOOR_GEOM = "floor"
"""Name of the floor geom in both models."""

PLANAR6_FREE_BASE: tuple[str, str, str] = ("trunk_x", "trunk_z", "trunk_pitch")
"""The free planar6's trunk joints: slide x [m], slide z [m] (0 at hip height), pitch [rad]."""


@dataclass(frozen=True)
class PhysicsParams:
    """The sections of ``physics.toml``, in SI.

    Attributes:
        sections: Parsed sections (see the file for every key and its source).
    """

    sections: dict[str, Section]

    @classmethod
    def load(cls) -> PhysicsParams:
        """Load the shipped ``physics.toml``."""
        return cls(load_data_file("physics.toml"))

    def value(self, section: str, key: str) -> float:
        """One value in SI.

        Args:
            section: Section name, e.g. ``"contact"``.
            key: Key in the section, e.g. ``"friction"``.
        """
        return self.sections[section][key].value

    @property
    def timestep_s(self) -> float:
        """Physics timestep in [s]."""
        return self.value("simulation", "timestep")


def _f(*values: float) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def _rod_inertia(mass_kg: float, length_m: float, radius_m: float) -> tuple[float, float, float]:
    """Diagonal inertia about the COM of a solid rod along z, in [kg·m²]."""
    across = mass_kg * (3.0 * radius_m**2 + length_m**2) / 12.0
    return across, across, 0.5 * mass_kg * radius_m**2


def _with_point(
    mass_kg: float,
    com_z_m: float,
    inertia: tuple[float, float, float],
    point_kg: float,
    point_z_m: float,
) -> tuple[float, float, tuple[float, float, float]]:
    """Add a point mass on the body's z axis: total mass, COM z and diagonal inertia."""
    total = mass_kg + point_kg
    com = (mass_kg * com_z_m + point_kg * point_z_m) / total
    shift = mass_kg * (com_z_m - com) ** 2 + point_kg * (point_z_m - com) ** 2
    return total, com, (inertia[0] + shift, inertia[1] + shift, inertia[2])


def _inertial(
    body: ET.Element, mass_kg: float, pos: tuple[float, ...], diag: tuple[float, ...]
) -> None:
    ET.SubElement(body, "inertial", pos=_f(*pos), mass=_f(mass_kg), diaginertia=_f(*diag))


def _joint(
    body: ET.Element,
    name: str,
    axis: tuple[float, float, float],
    motor: GearMotor,
    limits: tuple[float, ...],
) -> None:
    ET.SubElement(
        body,
        "joint",
        name=name,
        type="hinge",
        axis=_f(*axis),
        armature=_f(motor.reflected_inertia_kgm2),
        damping=_f(motor.reflected_viscous_nms),
        frictionloss=_f(motor.coulomb_friction_nm),
        limited="true",
        range=_f(*limits),
    )


def _root(
    model_name: str, physics: PhysicsParams, floor_z_m: float
) -> tuple[ET.Element, ET.Element]:
    c = physics.sections["contact"]
    root = ET.Element("mujoco", model=model_name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=_f(physics.timestep_s),
        integrator="implicitfast",
        cone="elliptic",
        impratio=_f(c["impratio"].value),
    )
    default = ET.SubElement(root, "default")
    ET.SubElement(
        default,
        "geom",
        contype="1",
        conaffinity="0",
        condim="4",
        friction=_f(c["friction"].value, c["torsional_friction"].value, 0.0001),
        solref=_f(c["solref_timeconst"].value, c["solref_dampratio"].value),
        solimp=_f(c["solimp_dmin"].value, c["solimp_dmax"].value, c["solimp_width"].value),
        rgba="0.7 0.7 0.75 1",
    )
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="640", offheight="480")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(
        asset,
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        width="256",
        height="256",
        rgb1="0.85 0.85 0.85",
        rgb2="0.7 0.7 0.7",
    )
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="8 8")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 -1 3", dir="0 0.3 -1", directional="true")
    ET.SubElement(
        world,
        "geom",
        name=FLOOR_GEOM,
        type="plane",
        size="0 0 0.05",
        pos=_f(0.0, 0.0, floor_z_m),
        contype="0",
        conaffinity="1",
        material="grid",
    )
    return root, world


def _actuators(root: ET.Element, joints: tuple[str, ...]) -> ET.Element:
    actuator = ET.SubElement(root, "actuator")
    for name in joints:
        ET.SubElement(actuator, "motor", name=name, joint=name, gear="1")
    return actuator


def planar6_motors() -> tuple[GearMotor, ...]:
    """The gear-motor of each planar6 joint, order :data:`biped.robots.planar6.JOINTS`.

    Hips: ``planar6_hip_motor``; knees and ankles: ``planar6_knee_ankle_motor`` (motors.toml,
    seed 000 section 2.2).
    """
    hip = load_gear_motor("planar6_hip_motor")
    leg = load_gear_motor("planar6_knee_ankle_motor")
    return tuple(hip if name.endswith("hip") else leg for name in PLANAR6_JOINTS)


def planar6_mjcf(
    robot: Planar6Params | None = None,
    physics: PhysicsParams | None = None,
    free: bool = False,
    motors: Sequence[GearMotor] | None = None,
) -> str:
    """planar6 of seed 000 as MJCF: hung from its track (Fig. 6.1) or free in the plane.

    Hung (default): the trunk rides a track, a slide joint ``track`` along x at the hip
    height of the gait (``planar6.toml`` [gait] hip_height), its pitch and height held by the
    track, which a stiff trolley servo moves along the planned hip path.

    Free: the trunk has the three planar joints of the sagittal plane instead,
    :data:`PLANAR6_FREE_BASE` = slide ``trunk_x`` along x, slide ``trunk_z`` along z (0 at
    the gait's hip height) and hinge ``trunk_pitch`` about +y at the hip axis; no trolley.
    Only the feet on the floor hold it up.

    Args:
        robot: Robot parameters; the shipped ``planar6.toml`` when None.
        physics: Physical properties; the shipped ``physics.toml`` when None.
        free: The free model instead of the hung one.
        motors: One gear-motor per joint (order :data:`biped.robots.planar6.JOINTS`);
            :func:`planar6_motors` when None.

    Returns:
        The MJCF text.
    """
    robot = robot or Planar6Params.load()
    physics = physics or PhysicsParams.load()
    files = load_data_file("planar6.toml")
    links = load_data_file("motors.toml")["planar6_links"]
    body = physics.sections["planar6_body"]
    hip_z = files["gait"]["hip_height"].value
    radius = body["link_radius"].value
    motor_of = dict(zip(PLANAR6_JOINTS, motors or planar6_motors(), strict=True))
    signs = (1.0, robot.knee_sign, 1.0, 1.0, robot.knee_sign, 1.0)
    limits = {
        name: tuple(sorted((sign * low, sign * high)))
        for name, sign, low, high in zip(
            PLANAR6_JOINTS, signs, robot.lower, robot.upper, strict=True
        )
    }
    root, world = _root("planar6_free" if free else "planar6_hung", physics, 0.0)
    trunk = ET.SubElement(world, "body", name="trunk", pos=_f(0.0, 0.0, hip_z))
    if free:
        for name, kind, axis in zip(
            PLANAR6_FREE_BASE, ("slide", "slide", "hinge"), ("1 0 0", "0 0 1", "0 1 0"), strict=True
        ):
            ET.SubElement(trunk, "joint", name=name, type=kind, axis=axis)
    else:
        ET.SubElement(trunk, "joint", name="track", type="slide", axis="1 0 0")
    trunk_h = body["trunk_height"].value
    trunk_mass = body["trunk_mass"].value
    box = (0.1, robot.l3 / 2.0, trunk_h / 2.0)
    _inertial(
        trunk,
        trunk_mass,
        (0.0, 0.0, trunk_h / 2.0),
        tuple(trunk_mass * (box[i] ** 2 + box[j] ** 2) / 3.0 for i, j in ((1, 2), (0, 2), (0, 1))),
    )
    ET.SubElement(
        trunk, "geom", name="trunk", type="box", size=_f(*box), pos=_f(0, 0, trunk_h / 2.0)
    )
    thigh_m, shank_m = links["thigh_mass"].value, links["shank_mass"].value
    foot_m = links["foot_mass"].value
    sole_t = body["sole_thickness"].value
    for side, y, thigh_l, shank_l in (
        ("r", -0.5, robot.l2, robot.l1),
        ("l", 0.5, robot.l4, robot.l5),
    ):
        thigh = ET.SubElement(trunk, "body", name=f"{side}_thigh", pos=_f(0.0, y * robot.l3, 0.0))
        _joint(
            thigh, f"{side}_hip", (0.0, 1.0, 0.0), motor_of[f"{side}_hip"], limits[f"{side}_hip"]
        )
        _inertial(
            thigh,
            thigh_m,
            (0, 0, -links["thigh_com"].value),
            _rod_inertia(thigh_m, thigh_l, radius),
        )
        ET.SubElement(
            thigh,
            "geom",
            type="capsule",
            size=_f(radius),
            fromto=_f(0, 0, 0, 0, 0, -thigh_l),
            contype="0",
        )
        shank = ET.SubElement(thigh, "body", name=f"{side}_shank", pos=_f(0, 0, -thigh_l))
        _joint(
            shank, f"{side}_knee", (0.0, 1.0, 0.0), motor_of[f"{side}_knee"], limits[f"{side}_knee"]
        )
        _inertial(
            shank,
            shank_m,
            (0, 0, -links["shank_com"].value),
            _rod_inertia(shank_m, shank_l, radius),
        )
        ET.SubElement(
            shank,
            "geom",
            name=f"{side}_shank",
            type="capsule",
            size=_f(radius),
            fromto=_f(0, 0, 0, 0, 0, -shank_l),
        )
        foot = ET.SubElement(shank, "body", name=f"{side}_foot", pos=_f(0, 0, -shank_l))
        _joint(
            foot,
            f"{side}_ankle",
            (0.0, 1.0, 0.0),
            motor_of[f"{side}_ankle"],
            limits[f"{side}_ankle"],
        )
        sole_l = robot.l_af + robot.l_ab
        _inertial(
            foot,
            foot_m,
            (links["foot_com_forward"].value, 0.0, -links["foot_com_down"].value),
            tuple(
                foot_m * d / 12.0
                for d in (
                    body["foot_width"].value ** 2 + robot.l_an**2,
                    sole_l**2 + robot.l_an**2,
                    sole_l**2 + body["foot_width"].value ** 2,
                )
            ),
        )
        ET.SubElement(
            foot,
            "geom",
            name=f"{side}_sole",
            type="box",
            size=_f(sole_l / 2.0, body["foot_width"].value / 2.0, sole_t / 2.0),
            pos=_f((robot.l_af - robot.l_ab) / 2.0, 0.0, -robot.l_an + sole_t / 2.0),
            rgba="0.2 0.2 0.2 1",
        )
    actuators = _actuators(root, PLANAR6_JOINTS)
    if free:
        return ET.tostring(root, encoding="unicode")
    # The trolley follows the gait's hip: a stiff servo on the track, position and speed.
    trolley = physics.sections["planar6_track"]
    ET.SubElement(
        actuators,
        "position",
        name="track_position",
        joint="track",
        kp=_f(trolley["stiffness"].value),
    )
    ET.SubElement(
        actuators, "velocity", name="track_velocity", joint="track", kv=_f(trolley["damping"].value)
    )
    return ET.tostring(root, encoding="unicode")


def spatial10_motors(physics: PhysicsParams | None = None) -> tuple[GearMotor, ...]:
    """The gear-motor of each spatial10 joint: Table 5.1's motor behind the assumed gearhead.

    Args:
        physics: Physical properties (``[spatial10_drive]``); the shipped file when None.
    """
    physics = physics or PhysicsParams.load()
    base = load_gear_motor("spatial10_motor")
    drive = physics.sections["spatial10_drive"]
    geared = GearMotor(
        base.motor,
        Gearhead(drive["gear_ratio"].value, drive["gear_efficiency"].value),
        "spatial10_geared_motor",
    )
    return (geared,) * len(SPATIAL10_JOINTS)


def spatial10_floor_z_m(physics: PhysicsParams | None = None) -> float:
    """Height of the floor in the spatial10 model in [m]: minus the ankle height.

    Args:
        physics: Physical properties; the shipped file when None.
    """
    physics = physics or PhysicsParams.load()
    return -physics.value("spatial10_body", "ankle_height")


def spatial10_mjcf(
    robot: Spatial10Params | None = None, physics: PhysicsParams | None = None
) -> str:
    """spatial10 of seed 001 free on flat ground, as MJCF.

    The pelvis has a free joint; heights are measured from the ankle joints as the thesis
    does, so the floor lies ``ankle_height`` below z = 0 and a foot flat on it has its ankle
    at z = 0.

    Args:
        robot: Robot parameters; the shipped ``spatial10.toml`` when None.
        physics: Physical properties; the shipped ``physics.toml`` when None.

    Returns:
        The MJCF text.
    """
    robot = robot or Spatial10Params.load()
    physics = physics or PhysicsParams.load()
    body = physics.sections["spatial10_body"]
    motors = spatial10_motors(physics)
    radius = body["link_radius"].value
    ankle_h, sole_t = body["ankle_height"].value, body["sole_thickness"].value
    m_b, m_1, m_2, m_c, m_3, m_4, m_e = robot.masses_kg
    root, world = _root("spatial10", physics, spatial10_floor_z_m(physics))
    pelvis = ET.SubElement(world, "body", name="pelvis", pos=_f(0.0, 0.0, robot.z_cd_m))
    ET.SubElement(pelvis, "freejoint", name="root")
    depth, height = body["pelvis_depth"].value, body["pelvis_height"].value
    half_l3 = robot.l3_m / 2.0
    pelvis_kg = m_c + m_2 + m_3
    com_y = (m_3 - m_2) * half_l3 / pelvis_kg
    box_i = [
        m_c * (robot.l3_m**2 + height**2) / 12.0,
        m_c * (depth**2 + height**2) / 12.0,
        m_c * (depth**2 + robot.l3_m**2) / 12.0,
    ]
    hips_i = m_2 * (half_l3 + com_y) ** 2 + m_3 * (half_l3 - com_y) ** 2 + m_c * com_y**2
    _inertial(
        pelvis, pelvis_kg, (0.0, com_y, 0.0), (box_i[0] + hips_i, box_i[1], box_i[2] + hips_i)
    )
    ET.SubElement(
        pelvis, "geom", name="pelvis", type="box", size=_f(depth / 2, half_l3, height / 2)
    )
    axis_of = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0)}
    spec = {
        name: (tuple(sign * a for a in axis_of[axis]), (low, high))
        for name, axis, sign, low, high in zip(
            SPATIAL10_JOINTS, JOINT_AXES, JOINT_SIGNS, robot.lower_rad, robot.upper_rad, strict=True
        )
    }
    motor_of = dict(zip(SPATIAL10_JOINTS, motors, strict=True))

    def joint(parent: ET.Element, name: str) -> None:
        axis, limits = spec[name]
        _joint(parent, name, axis, motor_of[name], limits)  # type: ignore[arg-type]

    thigh_kg, shank_kg = body["thigh_mass"].value, body["shank_mass"].value
    foot_kg = body["foot_mass"].value
    legs = (
        ("r", -1.0, robot.l2_m, robot.l1_m, m_1, m_b),
        ("l", 1.0, robot.l4_m, robot.l5_m, m_4, m_e),
    )
    for side, y, thigh_l, shank_l, knee_kg, ankle_kg in legs:
        thigh = ET.SubElement(pelvis, "body", name=f"{side}_thigh", pos=_f(0.0, y * half_l3, 0.0))
        joint(thigh, f"{side}_hip_roll")
        joint(thigh, f"{side}_hip_pitch")
        _inertial(thigh, thigh_kg, (0, 0, -thigh_l / 2), _rod_inertia(thigh_kg, thigh_l, radius))
        ET.SubElement(
            thigh,
            "geom",
            type="capsule",
            size=_f(radius),
            fromto=_f(0, 0, 0, 0, 0, -thigh_l),
            contype="0",
        )
        shank = ET.SubElement(thigh, "body", name=f"{side}_shank", pos=_f(0, 0, -thigh_l))
        joint(shank, f"{side}_knee")
        mass, com_z, inertia = _with_point(
            shank_kg, -shank_l / 2, _rod_inertia(shank_kg, shank_l, radius), knee_kg, 0.0
        )
        _inertial(shank, mass, (0, 0, com_z), inertia)
        ET.SubElement(
            shank,
            "geom",
            name=f"{side}_shank",
            type="capsule",
            size=_f(radius),
            fromto=_f(0, 0, 0, 0, 0, -shank_l),
        )
        foot = ET.SubElement(shank, "body", name=f"{side}_foot", pos=_f(0, 0, -shank_l))
        joint(foot, f"{side}_ankle_pitch")
        joint(foot, f"{side}_ankle_roll")
        b, a = robot.foot_length_m, robot.foot_width_m
        sole_z = -ankle_h + sole_t / 2.0
        foot_i = tuple(
            foot_kg * d / 12.0 for d in (a * a + sole_t**2, b * b + sole_t**2, a * a + b * b)
        )
        mass, com_z, inertia = _with_point(foot_kg, sole_z, foot_i, ankle_kg, 0.0)  # type: ignore[arg-type]
        _inertial(foot, mass, (0, 0, com_z), inertia)
        ET.SubElement(
            foot,
            "geom",
            name=f"{side}_sole",
            type="box",
            size=_f(b / 2, a / 2, sole_t / 2),
            pos=_f(0, 0, sole_z),
            rgba="0.2 0.2 0.2 1",
        )
        ET.SubElement(foot, "site", name=f"{side}_ankle", pos="0 0 0", size="0.01")
    _actuators(root, SPATIAL10_JOINTS)
    return ET.tostring(root, encoding="unicode")


def single_joint_mjcf(
    motor: GearMotor,
    mass_kg: float,
    com_m: float,
    inertia_kgm2: float,
    physics: PhysicsParams | None = None,
) -> str:
    """One motor-driven hinge about world y carrying a hanging link, as MJCF.

    The reference case for comparing the MuJoCo back end with the joint-level plant: the
    link's COM hangs ``com_m`` below the axis at zero angle.

    Args:
        motor: The gear-motor at the joint.
        mass_kg: Link mass in [kg], > 0.
        com_m: Distance from the axis to the link's COM in [m], >= 0.
        inertia_kgm2: Link inertia about its COM and the joint axis in [kg·m²], > 0.
        physics: Physical properties (timestep); the shipped file when None.
    """
    physics = physics or PhysicsParams.load()
    root = ET.Element("mujoco", model="single_joint")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=_f(physics.timestep_s), integrator="implicitfast")
    world = ET.SubElement(root, "worldbody")
    link = ET.SubElement(world, "body", name="link")
    _joint(link, "joint", (0.0, 1.0, 0.0), motor, (-4.0, 4.0))
    _inertial(link, mass_kg, (0.0, 0.0, -com_m), (inertia_kgm2, inertia_kgm2, inertia_kgm2))
    _actuators(root, ("joint",))
    return ET.tostring(root, encoding="unicode")
