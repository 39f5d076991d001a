"""spatial10 on a stand in MuJoCo, for the emulated master and slaves (``--plant mujoco``)."""

from __future__ import annotations

from biped.actuation.sensors import Potentiometer
from biped.params import ParameterSet
from biped.robots.spatial10.model import spatial10_mjcf, spatial10_motors
from biped.robots.spatial10.params import JOINTS, shipped_parameters
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.stand_plant import on_stand

__all__ = ["spatial10_mujoco_plant"]


def spatial10_mujoco_plant(dt_s: float = 1e-3, params: ParameterSet | None = None) -> MujocoPlant:
    """spatial10 with its pelvis held on a stand, contacts off; volts in, ADC codes out.

    The legs hang from the fixed pelvis (:func:`biped.robots.spatial10.model.spatial10_mjcf` with
    ``stand=True``) and are driven through the 50:1 gearhead of [drive]; each joint is read
    through the potentiometer and 10-bit ADC of [potentiometer], as the slave boards read it.

    Args:
        dt_s: Control period in [s] (the slaves' sample time, 1 ms).
        params: spatial10's parameters; the shipped ones when None.
    """
    params = params or shipped_parameters()
    return MujocoPlant(
        on_stand(spatial10_mjcf(params, stand=True)),
        JOINTS,
        spatial10_motors(params),
        dt_s,
        "voltage",
        potentiometer=Potentiometer.from_section(params.section("potentiometer")),
    )
