"""planar6 on its track in MuJoCo, for the emulated leg boards (``--plant mujoco``)."""

from __future__ import annotations

from biped.actuation.drive import HBridge
from biped.actuation.sensors import QuadratureEncoder
from biped.robots.planar6.model import planar6_mjcf, planar6_motors
from biped.robots.planar6.params import JOINTS
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.stand_plant import on_stand

__all__ = ["planar6_mujoco_plant"]


def planar6_mujoco_plant(dt_s: float = 0.01) -> MujocoPlant:
    """planar6 hung on its track, held at x = 0, contacts off; duty in, encoder counts out.

    Args:
        dt_s: Control period in [s] (the boards' PWM update, seed 000: 10 ms).
    """
    motors = planar6_motors()
    encoders = [QuadratureEncoder.load(m.gear.ratio) for m in motors]
    return MujocoPlant(
        on_stand(planar6_mjcf()),
        JOINTS,
        motors,
        dt_s,
        "duty",
        HBridge.load(),
        encoders,
    )
