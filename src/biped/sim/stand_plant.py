"""A MuJoCo plant for the emulated microcontrollers: planar6 on a test stand.

The emulators of :mod:`biped.hw` stand in for the boards of seed 000 §2.3.1 and seed 001
§5.2, and need a plant whose sensors read like the boards' (encoder counts) and that goes on
running whatever the PC sends. This plant puts planar6 on a stand: the trunk held on its
track (the trolley servo holds x = 0) and contacts switched off, so the joint loops see the
coupled multi-body dynamics of both legs, gravity and the motor models, but nothing can fall
over. Walking on the ground is :mod:`biped.jobs.walk` (``biped walk``).

There is no spatial10 counterpart: seed 001's slave LQ servos are designed for massless legs
driven directly by Table 5.1's motor, while the MuJoCo model's legs (0.1 kg links, assumed)
need the 50:1 gearhead of ``physics.toml``; on a stand those servos stop on a 46° tracking
error within a second, with either motor.
"""

from __future__ import annotations

import mujoco

from biped.actuation.drive import HBridge
from biped.actuation.sensors import QuadratureEncoder
from biped.robots import planar6
from biped.sim.mjcf import planar6_mjcf, planar6_motors
from biped.sim.mujoco_plant import MujocoPlant

__all__ = ["planar6_mujoco_plant"]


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
