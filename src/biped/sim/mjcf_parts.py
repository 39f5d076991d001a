"""Shared pieces of the MJCF generators: physical properties, inertias, joints, the scene.

See :mod:`biped.sim.mjcf` for the conventions of the models.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from biped.actuation.motor import GearMotor
from biped.params import ParameterSet

__all__ = [
    "FLOOR_GEOM",
    "fmt",
    "hinge",
    "inertial",
    "model_root",
    "motor_actuators",
    "rod_inertia",
    "with_point",
]

FLOOR_GEOM = "floor"
"""Name of the floor geom in both models."""


def fmt(*values: float) -> str:
    """Numbers as an MJCF attribute: space-separated, 10 significant digits.

    Args:
        values: The numbers.
    """
    return " ".join(f"{v:.10g}" for v in values)


def rod_inertia(mass_kg: float, length_m: float, radius_m: float) -> tuple[float, float, float]:
    """Diagonal inertia about the COM of a solid rod along z, in [kg·m²].

    Args:
        mass_kg: Rod mass in [kg].
        length_m: Rod length in [m].
        radius_m: Rod radius in [m].
    """
    across = mass_kg * (3.0 * radius_m**2 + length_m**2) / 12.0
    return across, across, 0.5 * mass_kg * radius_m**2


def with_point(
    mass_kg: float,
    com_z_m: float,
    inertia: tuple[float, float, float],
    point_kg: float,
    point_z_m: float,
) -> tuple[float, float, tuple[float, float, float]]:
    """Add a point mass on the body's z axis: total mass, COM z and diagonal inertia.

    Args:
        mass_kg: Body mass in [kg].
        com_z_m: Body COM height in its frame in [m].
        inertia: Body diagonal inertia about its COM in [kg·m²].
        point_kg: Point mass in [kg].
        point_z_m: Point mass height in the body frame in [m].
    """
    total = mass_kg + point_kg
    com = (mass_kg * com_z_m + point_kg * point_z_m) / total
    shift = mass_kg * (com_z_m - com) ** 2 + point_kg * (point_z_m - com) ** 2
    return total, com, (inertia[0] + shift, inertia[1] + shift, inertia[2])


def inertial(
    body: ET.Element, mass_kg: float, pos: tuple[float, ...], diag: tuple[float, ...]
) -> None:
    """Add an ``inertial`` element to a body.

    Args:
        body: The body element.
        mass_kg: Mass in [kg].
        pos: COM position in the body frame in [m].
        diag: Diagonal inertia about the COM in [kg·m²].
    """
    ET.SubElement(body, "inertial", pos=fmt(*pos), mass=fmt(mass_kg), diaginertia=fmt(*diag))


def hinge(
    body: ET.Element,
    name: str,
    axis: tuple[float, float, float],
    motor: GearMotor,
    limits: tuple[float, ...],
) -> None:
    """Add a hinge joint carrying a gear-motor's reflected mechanics (module notes).

    Args:
        body: The body the joint moves.
        name: Joint name.
        axis: Hinge axis in the parent frame.
        motor: The gear-motor: armature, damping and friction loss come from it.
        limits: Joint range (lower, upper) in [rad].
    """
    ET.SubElement(
        body,
        "joint",
        name=name,
        type="hinge",
        axis=fmt(*axis),
        armature=fmt(motor.reflected_inertia_kgm2),
        damping=fmt(motor.reflected_viscous_nms),
        frictionloss=fmt(motor.coulomb_friction_nm),
        limited="true",
        range=fmt(*limits),
    )


def model_root(
    model_name: str, physics: ParameterSet, floor_z_m: float
) -> tuple[ET.Element, ET.Element]:
    """The model's root with options, contact defaults, visuals, light and floor.

    Args:
        model_name: MJCF model name.
        physics: Physical properties (time step, contact).
        floor_z_m: Height of the floor plane in [m].

    Returns:
        The ``mujoco`` element and its ``worldbody``.
    """
    c = physics.sections["contact"]
    root = ET.Element("mujoco", model=model_name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=fmt(physics.timestep_s),
        integrator="implicitfast",
        cone="elliptic",
        impratio=fmt(c["impratio"].value),
    )
    default = ET.SubElement(root, "default")
    ET.SubElement(
        default,
        "geom",
        contype="1",
        conaffinity="0",
        condim="4",
        friction=fmt(c["friction"].value, c["torsional_friction"].value, 0.0001),
        solref=fmt(c["solref_timeconst"].value, c["solref_dampratio"].value),
        solimp=fmt(c["solimp_dmin"].value, c["solimp_dmax"].value, c["solimp_width"].value),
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
        pos=fmt(0.0, 0.0, floor_z_m),
        contype="0",
        conaffinity="1",
        material="grid",
    )
    return root, world


def motor_actuators(root: ET.Element, joints: tuple[str, ...]) -> ET.Element:
    """Add one torque ``motor`` actuator (gear 1) per joint.

    Args:
        root: The ``mujoco`` element.
        joints: Joint names, in control order.
    """
    actuator = ET.SubElement(root, "actuator")
    for name in joints:
        ET.SubElement(actuator, "motor", name=name, joint=name, gear="1")
    return actuator
