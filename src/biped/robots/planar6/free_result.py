"""One free planar6 walk's result: the log at :data:`LOG_PERIOD_S` and its figures of merit.

The walk itself is :func:`biped.robots.planar6.free_walk.run_planar6_free`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.robots.planar6 import JOINTS
from biped.robots.planar6.gait import Planar6Walk
from biped.robots.planar6.hip_choice import Planar6Zmp
from biped.sim.free_walk_metrics import LOG_PERIOD_S, FreeWalkMetrics

__all__ = ["CONTROLLER", "LOG_PERIOD_S", "Planar6FreeResult"]

Array = NDArray[np.float64]

CONTROLLER = "computed_torque"
"""The free planar6's controller: computed-torque feed-forward plus a voltage PD."""


@dataclass(frozen=True)
class Planar6FreeResult(FreeWalkMetrics):
    """One free planar6 walk: the log at :data:`LOG_PERIOD_S` and its figures of merit.

    Attributes:
        drive: Drive name (:data:`DRIVES`).
        walk: The planned walk.
        planned: ZMP and support interval of the plan at every sample of the walk.
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, 6).
        q: Joint angles in [rad], shape (m, 6).
        trunk: Trunk x [m], height of the hip [m] and pitch [rad], shape (m, 3).
        zmp_m: Measured ZMP (centre of pressure) x in [m], shape (m,); NaN in the air.
        zmp_plan_m: Planned ZMP x in [m], shape (m,).
        margin_m: Margin of the measured ZMP in the planned support in [m], shape (m,).
        margin_plan_m: Margin of the planned ZMP in [m], shape (m,).
        support_margin_m: Stability margin of the measured ZMP in the actual contact polygon
            (the soles' contacts' x range) in [m], shape (m,); NaN in the air.
        bodies_m: World positions of every body (for drawing) in [m], shape (m, nbody, 3).
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        steps_planned: Steps in the plan.
        steps_completed: Steps whose moving foot was down and flat again before a fall.
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        slip_m: Largest horizontal drift of an ankle while the plan has its foot flat and at
            rest in [m].
        saturated_pct: Share of the periods each joint was saturated in [%], shape (6,)
            (the rule of :mod:`biped.sim.measures`).
        qpos: The full ``qpos`` at the log times (for the video), shape (m, nq); None when
            not kept.
        mjcf: The MJCF text of the model (for the video); empty when not kept.
    """

    joint_names = JOINTS

    drive: str
    walk: Planar6Walk
    planned: Planar6Zmp
    t: Array
    q_ref: Array
    q: Array
    trunk: Array
    zmp_m: Array
    zmp_plan_m: Array
    margin_m: Array
    margin_plan_m: Array
    support_margin_m: Array
    bodies_m: Array
    fell: bool
    fall_time_s: float | None
    fall_reason: str
    steps_planned: int
    steps_completed: int
    sim_time_s: float
    wall_s: float
    slip_m: float
    saturated_pct: Array
    qpos: Array | None = None
    mjcf: str = ""

    @property
    def trunk_x_m(self) -> Array:
        """The trunk's x (its slide joint) at the log times in [m], shape (m,)."""
        x: Array = self.trunk[:, 0]
        return x

    @property
    def planned_distance_m(self) -> float:
        """How far the plan takes the hip forward in [m]."""
        return self.walk.summary.distance_m

    @property
    def zmp_error_m(self) -> Array:
        """Distance of the measured from the planned ZMP in x in [m], shape (m,)."""
        error: Array = np.abs(self.zmp_m - self.zmp_plan_m)
        return error

    def summary(self) -> dict[str, object]:
        """A JSON-ready mapping of the figures of merit."""
        gait = self.walk.pattern.gait
        return {
            "robot": "planar6",
            "hung": False,
            "controller": CONTROLLER,
            "drive": self.drive,
            **self._fall_entries(),
            **self._distance_entries(),
            "x_sd_ratio": gait.x_sd_ratio,
            "x_ed_ratio": gait.x_ed_ratio,
            "x_sd_m": gait.x_sd_ratio * gait.step_length_m,
            "x_ed_m": gait.x_ed_ratio * gait.step_length_m,
            **self._tracking_entries(),
            "min_planned_margin_m": self.planned.min_margin_m,
            "foot_slip_m": self.slip_m,
            **self._saturation_entries(),
        }
