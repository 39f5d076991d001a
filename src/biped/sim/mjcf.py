"""MuJoCo models (MJCF) of planar6 and spatial10, generated from the parameter files.

Nothing here is a number of its own: every number comes from the robot's parameter file
(``planar6.toml``, ``spatial10.toml``): link lengths and feet, masses, the motors, and what
the theses leave open (inertias, sole shapes, contact, the spatial10 gearhead), each entry
marked "assumed" with its reason.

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
impedance (``solimp``), and ``impratio`` > 1 so that static friction holds: each robot's
[contact] gives the values and why.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from biped.actuation.motor import GearMotor
from biped.sim.mjcf_parts import FLOOR_GEOM, fmt, hinge, inertial, motor_actuators

__all__ = [
    "FLOOR_GEOM",
    "single_joint_mjcf",
]


def single_joint_mjcf(
    motor: GearMotor,
    mass_kg: float,
    com_m: float,
    inertia_kgm2: float,
    timestep_s: float = 1e-3,
) -> str:
    """One motor-driven hinge about world y carrying a hanging link, as MJCF.

    The reference case for comparing the MuJoCo back end with the joint-level plant: the
    link's COM hangs ``com_m`` below the axis at zero angle.

    Args:
        motor: The gear-motor at the joint.
        mass_kg: Link mass in [kg], > 0.
        com_m: Distance from the axis to the link's COM in [m], >= 0.
        inertia_kgm2: Link inertia about its COM and the joint axis in [kg·m²], > 0.
        timestep_s: Physics timestep in [s] (1 ms, as both robots' files have it).
    """
    root = ET.Element("mujoco", model="single_joint")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=fmt(timestep_s), integrator="implicitfast")
    world = ET.SubElement(root, "worldbody")
    link = ET.SubElement(world, "body", name="link")
    hinge(link, "joint", (0.0, 1.0, 0.0), motor, (-4.0, 4.0))
    inertial(link, mass_kg, (0.0, 0.0, -com_m), (inertia_kgm2, inertia_kgm2, inertia_kgm2))
    motor_actuators(root, ("joint",))
    return ET.tostring(root, encoding="unicode")
