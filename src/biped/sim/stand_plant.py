"""MuJoCo plants for the emulated microcontrollers: planar6 and spatial10 on test stands.

The emulators of :mod:`biped.hw` stand in for the boards of seed 000 §2.3.1 and seed 001
§5.2, and need a plant whose sensors read like the boards' and that goes on running whatever
the PC sends. These plants put the robot on a stand with contacts switched off, so the joint
loops see the coupled multi-body dynamics of both legs, gravity and the motor models, but
nothing can fall over. Walking on the ground is :mod:`biped.jobs.walk` (``biped walk``).

- planar6: the trunk held on its track (the trolley servo holds x = 0); duty in, encoder
  counts out.
- spatial10: the pelvis welded to the world at z_cd (the model without its free joint), the
  legs hanging from it; volts in, potentiometer ADC codes out. Its legs (0.1 kg links,
  assumed) are driven through the 50:1 gearhead of ``physics.toml``, so the slave boards
  need the servo designed for that joint (:mod:`biped.robots.spatial10.servo`, ``"geared"``):
  seed 001's own design, made for massless legs on a direct drive, is unstable there and
  stops on a 45° error 1.3 s into the standing hold. With the geared design the boards track
  Table 4.1's walk within 0.54° and the brisk walk within 2.2° (docs/physics.md).
"""

from __future__ import annotations

import mujoco

from biped.actuation.drive import HBridge
from biped.actuation.sensors import Potentiometer, QuadratureEncoder
from biped.robots import planar6, spatial10
from biped.sim.mjcf import planar6_mjcf, planar6_motors, spatial10_mjcf, spatial10_motors
from biped.sim.mujoco_plant import MujocoPlant

__all__ = ["planar6_mujoco_plant", "spatial10_mujoco_plant"]


def _on_stand(xml: str) -> mujoco.MjModel:
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return model


def planar6_mujoco_plant(dt_s: float = 0.01) -> MujocoPlant:
    """planar6 hung on its track, held at x = 0, contacts off; duty in, encoder counts out.

    Args:
        dt_s: Control period in [s] (the boards' PWM update, seed 000: 10 ms).
    """
    motors = planar6_motors()
    encoders = [QuadratureEncoder.load(m.gear.ratio) for m in motors]
    return MujocoPlant(
        _on_stand(planar6_mjcf()),
        planar6.JOINTS,
        motors,
        dt_s,
        "duty",
        HBridge.load(),
        encoders,
    )


def spatial10_mujoco_plant(dt_s: float = 1e-3) -> MujocoPlant:
    """spatial10 with its pelvis held on a stand, contacts off; volts in, ADC codes out.

    The legs hang from the fixed pelvis (:func:`biped.sim.mjcf.spatial10_mjcf` with
    ``stand=True``) and are driven through the 50:1 gearhead of ``physics.toml``
    [spatial10_drive]; each joint is read through the potentiometer and 10-bit ADC of
    ``motors.toml`` [potentiometer], as the slave boards read it.

    Args:
        dt_s: Control period in [s] (the slaves' sample time, 1 ms).
    """
    return MujocoPlant(
        _on_stand(spatial10_mjcf(stand=True)),
        spatial10.JOINTS,
        spatial10_motors(),
        dt_s,
        "voltage",
        potentiometer=Potentiometer.load(),
    )
