"""spatial10 as MJCF: free on flat ground (seed 001), or with its pelvis held on a stand.

See :mod:`biped.sim.mjcf` for the conventions of the models.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from biped.actuation.motor import Gearhead, GearMotor, gear_motor_from_section
from biped.params import ParameterSet
from biped.robots.robot import ModelNames
from biped.robots.spatial10 import JOINT_AXES, JOINT_SIGNS, Spatial10Params
from biped.robots.spatial10 import JOINTS as SPATIAL10_JOINTS
from biped.robots.spatial10.params import shipped_parameters
from biped.sim.mjcf_parts import (
    fmt,
    hinge,
    inertial,
    model_root,
    motor_actuators,
    rod_inertia,
    with_point,
)

__all__ = ["spatial10_floor_z_m", "spatial10_mjcf", "spatial10_motors", "spatial10_names"]


def spatial10_names(stand: bool) -> ModelNames:
    """The names a run needs in :func:`spatial10_mjcf`'s model, free or on its stand.

    Args:
        stand: The model held on a stand (no base joint) instead of the free one.
    """
    return ModelNames(
        trunk="pelvis",
        base_joints=() if stand else ("root",),
        legs=(
            ("r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle_pitch", "r_ankle_roll"),
            ("l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll"),
        ),
        feet=("r_foot", "l_foot"),
        soles=("r_sole", "l_sole"),
        actuators=SPATIAL10_JOINTS,
        sites=("r_ankle", "l_ankle"),
    )


def spatial10_motors(params: ParameterSet | None = None) -> tuple[GearMotor, ...]:
    """The gear-motor of each spatial10 joint: Table 5.1's motor behind the assumed gearhead.

    Args:
        params: spatial10's parameters (``[motor]``, ``[drive]``); the shipped ones when
            None.
    """
    params = params or shipped_parameters()
    base = gear_motor_from_section(params.section("motor"), "spatial10_motor")
    drive = params.section("drive")
    geared = GearMotor(
        base.motor,
        Gearhead(drive["gear_ratio"].value, drive["gear_efficiency"].value),
        "spatial10_geared_motor",
    )
    return (geared,) * len(SPATIAL10_JOINTS)


def spatial10_floor_z_m(params: ParameterSet | None = None) -> float:
    """Height of the floor in the spatial10 model in [m]: minus the ankle height.

    Args:
        params: spatial10's parameters (``[body]``); the shipped ones when None.
    """
    return -(params or shipped_parameters()).value("body", "ankle_height")


def spatial10_mjcf(params: ParameterSet | None = None, stand: bool = False) -> str:
    """spatial10 of seed 001 free on flat ground, as MJCF.

    The pelvis has a free joint; heights are measured from the ankle joints as the thesis
    does, so the floor lies ``ankle_height`` below z = 0 and a foot flat on it has its ankle
    at z = 0.

    Args:
        params: spatial10's parameters (geometry, posture, mass, limits, [body], [motor],
            [drive], [contact], [simulation]); the shipped ones when None.
        stand: Hold the pelvis on a stand: no free joint, the pelvis is welded to the world
            at z_cd (upright, centred), and the legs hang from it.

    Returns:
        The MJCF text.
    """
    physics = params or shipped_parameters()
    robot = Spatial10Params.from_parameters(physics)
    body = physics.section("body")
    motors = spatial10_motors(physics)
    radius = body["link_radius"].value
    ankle_h, sole_t = body["ankle_height"].value, body["sole_thickness"].value
    m_b, m_1, m_2, m_c, m_3, m_4, m_e = robot.masses_kg
    root, world = model_root("spatial10", physics, spatial10_floor_z_m(physics))
    pelvis = ET.SubElement(world, "body", name="pelvis", pos=fmt(0.0, 0.0, robot.z_cd_m))
    if not stand:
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
    inertial(pelvis, pelvis_kg, (0.0, com_y, 0.0), (box_i[0] + hips_i, box_i[1], box_i[2] + hips_i))
    ET.SubElement(
        pelvis, "geom", name="pelvis", type="box", size=fmt(depth / 2, half_l3, height / 2)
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
        hinge(parent, name, axis, motor_of[name], limits)  # type: ignore[arg-type]

    thigh_kg, shank_kg = body["thigh_mass"].value, body["shank_mass"].value
    foot_kg = body["foot_mass"].value
    legs = (
        ("r", -1.0, robot.l2_m, robot.l1_m, m_1, m_b),
        ("l", 1.0, robot.l4_m, robot.l5_m, m_4, m_e),
    )
    for side, y, thigh_l, shank_l, knee_kg, ankle_kg in legs:
        thigh = ET.SubElement(pelvis, "body", name=f"{side}_thigh", pos=fmt(0.0, y * half_l3, 0.0))
        joint(thigh, f"{side}_hip_roll")
        joint(thigh, f"{side}_hip_pitch")
        inertial(thigh, thigh_kg, (0, 0, -thigh_l / 2), rod_inertia(thigh_kg, thigh_l, radius))
        ET.SubElement(
            thigh,
            "geom",
            type="capsule",
            size=fmt(radius),
            fromto=fmt(0, 0, 0, 0, 0, -thigh_l),
            contype="0",
        )
        shank = ET.SubElement(thigh, "body", name=f"{side}_shank", pos=fmt(0, 0, -thigh_l))
        joint(shank, f"{side}_knee")
        mass, com_z, inertia = with_point(
            shank_kg, -shank_l / 2, rod_inertia(shank_kg, shank_l, radius), knee_kg, 0.0
        )
        inertial(shank, mass, (0, 0, com_z), inertia)
        ET.SubElement(
            shank,
            "geom",
            name=f"{side}_shank",
            type="capsule",
            size=fmt(radius),
            fromto=fmt(0, 0, 0, 0, 0, -shank_l),
        )
        foot = ET.SubElement(shank, "body", name=f"{side}_foot", pos=fmt(0, 0, -shank_l))
        joint(foot, f"{side}_ankle_pitch")
        joint(foot, f"{side}_ankle_roll")
        b, a = robot.foot_length_m, robot.foot_width_m
        sole_z = -ankle_h + sole_t / 2.0
        foot_i = tuple(
            foot_kg * d / 12.0 for d in (a * a + sole_t**2, b * b + sole_t**2, a * a + b * b)
        )
        mass, com_z, inertia = with_point(foot_kg, sole_z, foot_i, ankle_kg, 0.0)  # type: ignore[arg-type]
        inertial(foot, mass, (0, 0, com_z), inertia)
        ET.SubElement(
            foot,
            "geom",
            name=f"{side}_sole",
            type="box",
            size=fmt(b / 2, a / 2, sole_t / 2),
            pos=fmt(0, 0, sole_z),
            rgba="0.2 0.2 0.2 1",
        )
        ET.SubElement(foot, "site", name=f"{side}_ankle", pos="0 0 0", size="0.01")
    motor_actuators(root, SPATIAL10_JOINTS)
    return ET.tostring(root, encoding="unicode")
