"""The result of a free spatial10 walk: its log and figures of merit.

Measurements (every :data:`biped.sim.free_walk_metrics.LOG_PERIOD_S`):

- measured ZMP: the centre of pressure of the floor's normal forces on the soles
  (:func:`biped.sim.free_support.sole_contacts`), against the pattern's ZMP;
- stability margin: signed distance of the measured ZMP to the boundary of the actual contact
  polygon (the convex hull of the soles' contact points);
- planned-support margin: the same distance to the planned support polygon, a measure of how
  well the walk kept to its plan;
- COM tracking error: the model's whole-body COM against the planned COM in x-y;
- foot slip: horizontal drift of each sole while the plan has it on the ground;
- sinking: deepest penetration of a sole into the floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.robots.spatial10 import JOINTS
from biped.robots.spatial10.gait import Spatial10Walk
from biped.sim.free_walk_metrics import FreeWalkMetrics

__all__ = ["FreeWalkResult"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FreeWalkResult(FreeWalkMetrics):
    """One free walk: the log at :data:`~biped.sim.free_walk_metrics.LOG_PERIOD_S` and its figures.

    Attributes:
        controller: Controller name.
        walk: The planned walk.
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, 10).
        q: Joint angles in [rad], shape (m, 10).
        com_m: Whole-body COM of the model (x, y, z) in [m], shape (m, 3).
        com_plan_m: Planned COM (x, y) in [m], shape (m, 2).
        zmp_m: Measured ZMP (centre of pressure) (x, y) in [m], shape (m, 2); NaN in the air.
        zmp_plan_m: The pattern's ZMP (x, y) in [m], shape (m, 2).
        margin_m: Margin of the measured ZMP in the planned support polygon in [m], shape
            (m,): how far the walk kept to its plan's support, not a stability margin.
        margin_plan_m: Stability margin of the planned ZMP in [m], shape (m,).
        support_margin_m: Stability margin of the measured ZMP in the actual contact polygon
            in [m], shape (m,); NaN in the air.
        feet_m: Right and left ankle positions in [m], shape (m, 2, 3).
        bodies_m: World positions of every body (for drawing) in [m], shape (m, nbody, 3).
        voltage_v: Voltages in [V], shape (m, 10).
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        steps_planned: Swings in the plan.
        steps_completed: Swings finished (before a fall).
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        slip_m: Largest horizontal drift of a sole on the ground in [m].
        sinking_m: Deepest penetration of a sole into the floor in [m].
        saturated_pct: Share of the periods each joint was saturated in [%], (10,) (the rule
            of :mod:`biped.sim.measures`).
        model: The compiled model the walk stepped (for drawing); None when not kept.
        qpos: The full ``qpos`` at the log times (for the video), shape (m, nq); None when
            not kept.
        mjcf: The MJCF text of the model (for the video); empty when not kept.
    """

    joint_names = JOINTS

    controller: str
    walk: Spatial10Walk
    t: Array
    q_ref: Array
    q: Array
    com_m: Array
    com_plan_m: Array
    zmp_m: Array
    zmp_plan_m: Array
    margin_m: Array
    margin_plan_m: Array
    support_margin_m: Array
    feet_m: Array
    bodies_m: Array
    voltage_v: Array
    fell: bool
    fall_time_s: float | None
    fall_reason: str
    steps_planned: int
    steps_completed: int
    sim_time_s: float
    wall_s: float
    slip_m: float
    sinking_m: float
    saturated_pct: Array
    model: mujoco.MjModel | None = None
    qpos: Array | None = None
    mjcf: str = ""

    @property
    def zmp_error_m(self) -> Array:
        """Distance of the measured ZMP from the pattern's in x-y in [m], shape (m,)."""
        error: Array = np.linalg.norm(self.zmp_m - self.zmp_plan_m, axis=1)
        return error

    @property
    def trunk_x_m(self) -> Array:
        """The pelvis's x (its free joint's, the first of ``qpos``) at the log times in [m],
        shape (m,); NaN when ``qpos`` was not kept."""
        if self.qpos is None:
            return np.full(self.t.shape, np.nan)
        x: Array = self.qpos[:, 0]
        return x

    @property
    def planned_distance_m(self) -> float:
        """How far the plan takes the pelvis forward in [m]."""
        pelvis = self.walk.pelvis_m
        return float(pelvis[-1, 0] - pelvis[0, 0])

    @property
    def com_error_m(self) -> Array:
        """Horizontal COM tracking error over time in [m], shape (m,)."""
        error: Array = np.linalg.norm(self.com_m[:, :2] - self.com_plan_m, axis=1)
        return error

    def summary(self) -> dict[str, object]:
        """A JSON-ready mapping of the figures of merit (after the first ``SETTLE_S``)."""
        return {
            "robot": "spatial10",
            "controller": self.controller,
            **self._fall_entries(),
            **self._distance_entries(),
            **self._tracking_entries(),
            "min_planned_margin_m": float(self.margin_plan_m.min()),
            "com_max_error_m": float(self.com_error_m.max()),
            "com_rms_error_m": float(np.sqrt(np.mean(self.com_error_m**2))),
            "foot_slip_m": self.slip_m,
            "sinking_m": self.sinking_m,
            **self._saturation_entries(),
        }
