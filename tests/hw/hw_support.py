"""Helpers of the hardware-link tests."""

from __future__ import annotations

import numpy as np

from biped.gait.planar6_pattern import Planar6GaitParams
from biped.gait.planar6_walk import plan_walk
from biped.gait.trajectory import JointTrajectory
from biped.robots.planar6 import Planar6Params


def planar6_walk(steps: int) -> JointTrajectory:
    """The planar6 walk of ``steps`` steps at 100 Hz."""
    return plan_walk(Planar6Params.load(), Planar6GaitParams(steps=steps)).joints


def max_error_deg(q_ref: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Largest |error| of each joint in [deg]."""
    return np.degrees(np.nanmax(np.abs(q_ref - q), axis=0))
