"""The two spatial10 walks the free-walk job runs: Table 4.1's and a brisk one.

- :func:`table_4_1_gait`: the walk of seed 001, section 4.3 (10 s steps, 0.2 m);
- :func:`brisk_gait`: ``spatial10.toml`` [brisk_walk], 1 s per step or less, its swing on the
  ``arc_quintic`` profile.
"""

from __future__ import annotations

from biped.params import ParameterSet
from biped.robots.spatial10.gait import Spatial10GaitParams
from biped.robots.spatial10.params import shipped_parameters

__all__ = ["brisk_gait", "table_4_1_gait"]


def table_4_1_gait(steps: int = 10, params: ParameterSet | None = None) -> Spatial10GaitParams:
    """The walk of seed 001, section 4.3 (Table 4.1's robot): 10 s steps, 0.2 m.

    Args:
        steps: Number of steps (swings), >= 2.
        params: spatial10's parameters (its ``[gait]``); the shipped ones when None.
    """
    return Spatial10GaitParams.from_parameters(params or shipped_parameters(), steps=steps)


def brisk_gait(steps: int = 20, params: ParameterSet | None = None) -> Spatial10GaitParams:
    """A brisk walk of [brisk_walk]: 1 s per step or less.

    Args:
        steps: Number of steps (swings), >= 2.
        params: spatial10's parameters (``[gait]``, ``[brisk_walk]``); the shipped ones
            when None.
    """
    params = params or shipped_parameters()
    brisk = params.section("brisk_walk")
    return Spatial10GaitParams.from_parameters(
        params,
        steps=steps,
        step_period_s=brisk["step_period"].value,
        double_support_s=brisk["double_support"].value,
        step_length_m=brisk["step_length"].value,
        swing_height_m=brisk["swing_height"].value,
        swing_profile="arc_quintic",
    )
