"""planar6 as MJCF: hung from its track (seed 000, Fig. 6.1) or free in the sagittal plane.

See :mod:`biped.sim.mjcf` for the conventions of the models.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence

from biped.actuation.motor import GearMotor, gear_motor_from_section
from biped.params import ParameterSet
from biped.robots.planar6 import JOINTS as PLANAR6_JOINTS
from biped.robots.planar6.params import Planar6Params, shipped_parameters
from biped.robots.robot import ModelNames
from biped.sim.mjcf_parts import (
    fmt,
    hinge,
    inertial,
    model_root,
    motor_actuators,
    rod_inertia,
)

__all__ = ["PLANAR6_FREE_BASE", "planar6_mjcf", "planar6_motors", "planar6_names"]

PLANAR6_FREE_BASE: tuple[str, str, str] = ("trunk_x", "trunk_z", "trunk_pitch")
"""The free planar6's trunk joints: slide x [m], slide z [m] (0 at hip height), pitch [rad]."""


def planar6_names(free: bool) -> ModelNames:
    """The names a run needs in :func:`planar6_mjcf`'s model, free or hung.

    Args:
        free: The free model (planar base joints) instead of the hung one (the track).
    """
    return ModelNames(
        trunk="trunk",
        base_joints=PLANAR6_FREE_BASE if free else ("track",),
        legs=(("r_hip", "r_knee", "r_ankle"), ("l_hip", "l_knee", "l_ankle")),
        feet=("r_foot", "l_foot"),
        soles=("r_sole", "l_sole"),
        actuators=PLANAR6_JOINTS,
    )


def planar6_motors(params: ParameterSet | None = None) -> tuple[GearMotor, ...]:
    """The gear-motor of each planar6 joint, order :data:`biped.robots.planar6.JOINTS`.

    Hips: ``[hip_motor]``; knees and ankles: ``[knee_ankle_motor]`` (seed 000 section 2.2).

    Args:
        params: planar6's parameters; the shipped ones when None.
    """
    params = params or shipped_parameters()
    hip = gear_motor_from_section(params.section("hip_motor"), "planar6_hip_motor")
    leg = gear_motor_from_section(params.section("knee_ankle_motor"), "planar6_knee_ankle_motor")
    return tuple(hip if name.endswith("hip") else leg for name in PLANAR6_JOINTS)


def planar6_mjcf(
    params: ParameterSet | None = None,
    free: bool = False,
    motors: Sequence[GearMotor] | None = None,
) -> str:
    """planar6 of seed 000 as MJCF: hung from its track (Fig. 6.1) or free in the plane.

    Hung (default): the trunk rides a track, a slide joint ``track`` along x at the hip
    height of the gait ([gait] hip_height), its pitch and height held by the
    track, which a stiff trolley servo moves along the planned hip path.

    Free: the trunk has the three planar joints of the sagittal plane instead,
    :data:`PLANAR6_FREE_BASE` = slide ``trunk_x`` along x, slide ``trunk_z`` along z (0 at
    the gait's hip height) and hinge ``trunk_pitch`` about +y at the hip axis; no trolley.
    Only the feet on the floor hold it up.

    Args:
        params: planar6's parameters (geometry, limits, [gait] hip_height, [links],
            [body], [track], [contact], [simulation]); the shipped ones when None.
        free: The free model instead of the hung one.
        motors: One gear-motor per joint (order :data:`biped.robots.planar6.JOINTS`);
            :func:`planar6_motors` of ``params`` when None.

    Returns:
        The MJCF text.
    """
    physics = params or shipped_parameters()
    robot = Planar6Params.from_parameters(physics)
    links = physics.section("links")
    body = physics.section("body")
    hip_z = physics.value("gait", "hip_height")
    radius = body["link_radius"].value
    motor_of = dict(zip(PLANAR6_JOINTS, motors or planar6_motors(physics), strict=True))
    signs = (1.0, robot.knee_sign, 1.0, 1.0, robot.knee_sign, 1.0)
    limits = {
        name: tuple(sorted((sign * low, sign * high)))
        for name, sign, low, high in zip(
            PLANAR6_JOINTS, signs, robot.lower, robot.upper, strict=True
        )
    }
    root, world = model_root("planar6_free" if free else "planar6_hung", physics, 0.0)
    trunk = ET.SubElement(world, "body", name="trunk", pos=fmt(0.0, 0.0, hip_z))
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
    inertial(
        trunk,
        trunk_mass,
        (0.0, 0.0, trunk_h / 2.0),
        tuple(trunk_mass * (box[i] ** 2 + box[j] ** 2) / 3.0 for i, j in ((1, 2), (0, 2), (0, 1))),
    )
    ET.SubElement(
        trunk, "geom", name="trunk", type="box", size=fmt(*box), pos=fmt(0, 0, trunk_h / 2.0)
    )
    thigh_m, shank_m = links["thigh_mass"].value, links["shank_mass"].value
    foot_m = links["foot_mass"].value
    sole_t = body["sole_thickness"].value
    for side, y, thigh_l, shank_l in (
        ("r", -0.5, robot.l2, robot.l1),
        ("l", 0.5, robot.l4, robot.l5),
    ):
        thigh = ET.SubElement(trunk, "body", name=f"{side}_thigh", pos=fmt(0.0, y * robot.l3, 0.0))
        hinge(thigh, f"{side}_hip", (0.0, 1.0, 0.0), motor_of[f"{side}_hip"], limits[f"{side}_hip"])
        inertial(
            thigh,
            thigh_m,
            (0, 0, -links["thigh_com"].value),
            rod_inertia(thigh_m, thigh_l, radius),
        )
        ET.SubElement(
            thigh,
            "geom",
            type="capsule",
            size=fmt(radius),
            fromto=fmt(0, 0, 0, 0, 0, -thigh_l),
            contype="0",
        )
        shank = ET.SubElement(thigh, "body", name=f"{side}_shank", pos=fmt(0, 0, -thigh_l))
        hinge(
            shank, f"{side}_knee", (0.0, 1.0, 0.0), motor_of[f"{side}_knee"], limits[f"{side}_knee"]
        )
        inertial(
            shank,
            shank_m,
            (0, 0, -links["shank_com"].value),
            rod_inertia(shank_m, shank_l, radius),
        )
        ET.SubElement(
            shank,
            "geom",
            name=f"{side}_shank",
            type="capsule",
            size=fmt(radius),
            fromto=fmt(0, 0, 0, 0, 0, -shank_l),
        )
        foot = ET.SubElement(shank, "body", name=f"{side}_foot", pos=fmt(0, 0, -shank_l))
        hinge(
            foot,
            f"{side}_ankle",
            (0.0, 1.0, 0.0),
            motor_of[f"{side}_ankle"],
            limits[f"{side}_ankle"],
        )
        sole_l = robot.l_af + robot.l_ab
        inertial(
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
            size=fmt(sole_l / 2.0, body["foot_width"].value / 2.0, sole_t / 2.0),
            pos=fmt((robot.l_af - robot.l_ab) / 2.0, 0.0, -robot.l_an + sole_t / 2.0),
            rgba="0.2 0.2 0.2 1",
        )
    actuators = motor_actuators(root, PLANAR6_JOINTS)
    if free:
        return ET.tostring(root, encoding="unicode")
    # The trolley follows the gait's hip: a stiff servo on the track, position and speed.
    trolley = physics.section("track")
    ET.SubElement(
        actuators,
        "position",
        name="track_position",
        joint="track",
        kp=fmt(trolley["stiffness"].value),
    )
    ET.SubElement(
        actuators,
        "velocity",
        name="track_velocity",
        joint="track",
        kv=fmt(trolley["damping"].value),
    )
    return ET.tostring(root, encoding="unicode")
