"""planar6 on its track in MuJoCo, for the emulated leg boards (``--plant mujoco``)."""

from __future__ import annotations

from biped.actuation.drive import HBridge
from biped.actuation.sensors import QuadratureEncoder
from biped.params import ParameterSet
from biped.robots.planar6.model import planar6_mjcf, planar6_motors
from biped.robots.planar6.params import JOINTS, shipped_parameters
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.stand_plant import on_stand

__all__ = ["planar6_mujoco_plant"]


def planar6_mujoco_plant(dt_s: float = 0.01, params: ParameterSet | None = None) -> MujocoPlant:
    """planar6 hung on its track, held at x = 0, contacts off; duty in, encoder counts out.

    Args:
        dt_s: Control period in [s] (the boards' PWM update, seed 000: 10 ms).
        params: planar6's parameters; the shipped ones when None.
    """
    params = params or shipped_parameters()
    motors = planar6_motors(params)
    encoder = params.section("encoder")
    encoders = [QuadratureEncoder.from_section(encoder, m.gear.ratio) for m in motors]
    return MujocoPlant(
        on_stand(planar6_mjcf(params)),
        JOINTS,
        motors,
        dt_s,
        "duty",
        HBridge.from_section(params.section("h_bridge")),
        encoders,
    )
