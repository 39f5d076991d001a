"""One walk's result, whatever the robot and the method: its log and figures of merit.

:class:`WalkResult` is the one record the runner (:mod:`biped.sim.walk_runner`) returns for
every free walk (spatial10, planar6, a model-file robot, planar or 3D), and
:meth:`WalkResult.summary` the one summary schema: the same entries for every robot (the
method's own, such as a planar walk's hip placement or a 3D walk's IK figures, follow in
:attr:`WalkResult.details`). Measured every :data:`LOG_PERIOD_S`:

- measured ZMP: the centre of pressure of the floor's normal forces on the soles, against
  the plan's ZMP (along x for a walk in the sagittal plane, in x-y for a 3D one);
- stability margin: signed distance of the measured ZMP to the boundary of the actual
  contact polygon (the convex hull of the soles' contact points);
- planned-support margin: the same distance to the planned support, a measure of how well
  the walk kept to its plan;
- the planned margin: the plan's own ZMP in its support, smallest over **every** sample of
  the plan (a property of the plan, whatever the log's period or a fall);
- COM tracking error (where the COM is logged), foot slip, sinking into the floor,
  saturation (:class:`biped.sim.measures.SaturationRule`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.sim.measures import tracking_error_deg

__all__ = [
    "LOG_PERIOD_S",
    "SETTLE_S",
    "SUMMARY_KEYS",
    "WalkResult",
    "schema_summary",
    "step_at_fall",
]

Array = NDArray[np.float64]
Plan = TypeVar("Plan")

LOG_PERIOD_S = 0.01
"""Period of the measurements logged in [s]."""

SETTLE_S = 0.1
"""The figures of merit skip this first stretch [s]: the contacts build up after the reset."""


SUMMARY_KEYS: tuple[str, ...] = (
    "robot",
    "controller",
    "fell",
    "fall_time_s",
    "fall_reason",
    "fall_step",
    "fall_foot",
    "steps_planned",
    "steps_completed",
    "distance_m",
    "planned_distance_m",
    "sim_time_s",
    "wall_s",
    "real_time_factor",
    "max_tracking_error_deg",
    "zmp_rms_error_m",
    "zmp_max_error_m",
    "min_support_margin_m",
    "min_margin_in_planned_support_m",
    "min_planned_margin_m",
    "com_max_error_m",
    "com_rms_error_m",
    "foot_slip_m",
    "sinking_m",
    "most_saturated_joint",
    "saturated_pct",
)
"""The one summary schema: the entries every free walk's summary has, whatever the robot
(``None`` where a walk does not measure one, e.g. the COM of a planar walk)."""


def schema_summary(measured: Mapping[str, object]) -> dict[str, object]:
    """The one summary schema filled with what a walk measures: every entry of
    :data:`SUMMARY_KEYS`, ``None`` where it measures none (a hung robot's ZMP, say).

    Args:
        measured: Entries of :data:`SUMMARY_KEYS` and their values.

    Raises:
        ValidationError: An entry the schema does not have.
    """
    unknown = sorted(set(measured) - set(SUMMARY_KEYS))
    if unknown:
        raise ValidationError("summary", unknown, f"entries of {list(SUMMARY_KEYS)}")
    return {key: measured.get(key) for key in SUMMARY_KEYS}


def step_at_fall(
    fell: bool, steps_completed: int, step_feet: tuple[str, ...]
) -> tuple[int, str] | None:
    """The step under way at a fall (1-based) and the foot it moves.

    The step under way is the one after the last finished, or the last when every step
    was finished (a fall in the closing double support).

    Args:
        fell: Whether the robot fell.
        steps_completed: Steps finished before the fall.
        step_feet: The foot each planned step moves (``"right"``, ``"left"``), in order.
    """
    if not fell or not step_feet:
        return None
    step = min(steps_completed + 1, len(step_feet))
    return step, step_feet[step - 1]


@dataclass(frozen=True)
class WalkResult(Generic[Plan]):
    """One free walk, logged every :data:`LOG_PERIOD_S` (module notes).

    Attributes:
        robot: The robot's name.
        controller: The controller's name.
        joints: The driven joints, in the order of the logged columns.
        plan: The method's plan (its own record: the report draws from it).
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, k).
        q: Joint angles in [rad], shape (m, k).
        trunk: The trunk's x [m] (its base joint's), its body's height [m] and its pitch
            [rad], shape (m, 3).
        zmp_m: Measured ZMP (centre of pressure) in [m]: x, shape (m,), for a walk in the
            sagittal plane, (x, y), shape (m, 2), for a 3D one; NaN in the air.
        zmp_plan_m: The plan's ZMP in [m], the shape of ``zmp_m``.
        margin_m: Margin of the measured ZMP in the planned support in [m], shape (m,).
        margin_plan_m: Margin of the plan's ZMP in its support in [m], shape (m,).
        support_margin_m: Margin of the measured ZMP in the actual contact polygon in [m],
            shape (m,); NaN in the air.
        min_planned_margin_m: The plan's smallest margin in [m], over every sample of the
            plan.
        planned_distance_m: How far the plan takes the trunk forward in [m].
        bodies_m: World positions of every body (for drawing) in [m], shape (m, nbody, 3).
        commands: The controller's commands at the log times, shape (m, k), in
            ``command_unit``.
        command_unit: ``"v"`` (volts to a motor drive) or ``"nm"`` (joint torques).
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        steps_planned: Steps in the plan.
        steps_completed: Steps finished before a fall.
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        slip_m: Largest horizontal drift of a foot while the plan has it down in [m].
        sinking_m: Deepest penetration of a sole into the floor in [m].
        saturated_pct: Share of the applied periods each joint was saturated in [%], shape
            (k,) (:class:`biped.sim.measures.SaturationRule`).
        com_m: Whole-body COM of the model in [m], shape (m, 3); None where not logged.
        com_plan_m: Planned COM (x, y) in [m], shape (m, 2); None where not planned.
        feet_m: Right and left foot positions in [m], shape (m, 2, 3).
        step_feet: The foot each planned step moves (``"right"``, ``"left"``), in order.
        step_starts_s: When each step's swing starts in [s] (the video counts them).
        body_parents: Each body's parent in the model (the video's fallback drawing joins
            them).
        details: The method's and the robot's own summary entries (after the shared ones).
        qpos: The full ``qpos`` at the log times (for the video), shape (m, nq); None when
            not kept.
        mjcf: The MJCF text of the model (for the video); empty when not kept.
    """

    robot: str
    controller: str
    joints: tuple[str, ...]
    plan: Plan
    t: Array
    q_ref: Array
    q: Array
    trunk: Array
    zmp_m: Array
    zmp_plan_m: Array
    margin_m: Array
    margin_plan_m: Array
    support_margin_m: Array
    min_planned_margin_m: float
    planned_distance_m: float
    bodies_m: Array
    commands: Array
    command_unit: str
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
    com_m: Array | None = None
    com_plan_m: Array | None = None
    feet_m: Array | None = None
    step_feet: tuple[str, ...] = ()
    step_starts_s: tuple[float, ...] = ()
    body_parents: tuple[int, ...] = ()
    details: Mapping[str, object] = field(default_factory=dict)
    qpos: Array | None = None
    mjcf: str = ""

    @property
    def trunk_x_m(self) -> Array:
        """How far forward the trunk is at the log times in [m], shape (m,): the x of its
        base joint (a planar robot's slide, a 3D robot's free joint), from any origin."""
        x: Array = self.trunk[:, 0]
        return x

    @property
    def zmp_error_m(self) -> Array:
        """Distance of the measured from the planned ZMP in [m], shape (m,): in x for a walk
        in the sagittal plane, in x-y for a 3D one; NaN in the air."""
        difference = self.zmp_m - self.zmp_plan_m
        if difference.ndim == 1:
            return np.abs(difference)
        error: Array = np.linalg.norm(difference, axis=1)
        return error

    @property
    def com_error_m(self) -> Array | None:
        """Horizontal COM tracking error in [m], shape (m,); None where no COM is logged."""
        if self.com_m is None or self.com_plan_m is None:
            return None
        error: Array = np.linalg.norm(self.com_m[:, :2] - self.com_plan_m, axis=1)
        return error

    @property
    def distance_m(self) -> float:
        """How far the trunk went forward in [m], from the first logged sample to the last
        (the end of the run, or the fall)."""
        return float(self.trunk_x_m[-1] - self.trunk_x_m[0])

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time of the closed loop."""
        return self.sim_time_s / max(self.wall_s, 1e-9)

    @property
    def max_tracking_error_deg(self) -> float:
        """Largest joint tracking error over the walk in [deg]."""
        return float(tracking_error_deg(self.q_ref, self.q).max())

    @property
    def zmp_rms_error_m(self) -> float:
        """RMS distance of the measured ZMP from the planned ZMP in [m] (on the ground)."""
        d = self.zmp_error_m[self.t >= SETTLE_S]
        d = d[np.isfinite(d)]
        return float(np.sqrt(np.mean(d**2))) if d.size else math.nan

    @property
    def min_support_margin_m(self) -> float:
        """Smallest stability margin of the measured ZMP in the actual contact polygon in [m]
        (after :data:`SETTLE_S`, on the ground); NaN when never on the ground."""
        support = self.support_margin_m[self.t >= SETTLE_S]
        support = support[np.isfinite(support)]
        return float(support.min()) if support.size else math.nan

    def longest_edge_time_s(self, within_m: float) -> float:
        """Longest stretch of time the measured ZMP stayed within ``within_m`` of the edge of
        the actual contact polygon (or outside it), in [s] (after :data:`SETTLE_S`).

        Args:
            within_m: How near the edge counts as on it, in [m].
        """
        margin = self.support_margin_m[self.t >= SETTLE_S]
        near = np.concatenate([[0], (np.isfinite(margin) & (margin < within_m)).astype(int), [0]])
        edges = np.flatnonzero(np.diff(near))
        longest = int((edges[1::2] - edges[::2]).max()) if edges.size else 0
        return longest * LOG_PERIOD_S

    @property
    def most_saturated_joint(self) -> str:
        """The joint most often at its limit."""
        return self.joints[int(np.argmax(self.saturated_pct))]

    @property
    def most_saturated_pct(self) -> float:
        """The share of time the joint most often at its limit was there in [%]."""
        return float(self.saturated_pct.max()) if self.saturated_pct.size else 0.0

    def step_at_fall(self) -> tuple[int, str] | None:
        """The step under way when the robot fell (1-based) and the foot it moves; None
        when it did not fall (:func:`step_at_fall`)."""
        return step_at_fall(self.fell, self.steps_completed, self.step_feet)

    def summary(self) -> dict[str, object]:
        """The one summary schema: a JSON-ready mapping of the figures of merit (after the
        first :data:`SETTLE_S`), then :attr:`details`."""
        settled = self.t >= SETTLE_S
        margin = self.margin_m[settled]
        finite = margin[np.isfinite(margin)]
        error = self.zmp_error_m[settled]
        com = self.com_error_m
        at_fall = self.step_at_fall()
        return {
            "robot": self.robot,
            "controller": self.controller,
            "fell": self.fell,
            "fall_time_s": self.fall_time_s,
            "fall_reason": self.fall_reason,
            "fall_step": at_fall[0] if at_fall else None,
            "fall_foot": at_fall[1] if at_fall else None,
            "steps_planned": self.steps_planned,
            "steps_completed": self.steps_completed,
            "distance_m": self.distance_m,
            "planned_distance_m": self.planned_distance_m,
            "sim_time_s": self.sim_time_s,
            "wall_s": self.wall_s,
            "real_time_factor": self.real_time_factor,
            "max_tracking_error_deg": self.max_tracking_error_deg,
            "zmp_rms_error_m": self.zmp_rms_error_m,
            "zmp_max_error_m": float(np.nanmax(error)) if np.isfinite(error).any() else math.nan,
            "min_support_margin_m": self.min_support_margin_m,
            "min_margin_in_planned_support_m": float(finite.min()) if finite.size else math.nan,
            "min_planned_margin_m": self.min_planned_margin_m,
            "com_max_error_m": None if com is None else float(np.nanmax(com)),
            "com_rms_error_m": None if com is None else float(np.sqrt(np.nanmean(com**2))),
            "foot_slip_m": self.slip_m,
            "sinking_m": self.sinking_m,
            "most_saturated_joint": self.most_saturated_joint,
            "saturated_pct": dict(zip(self.joints, self.saturated_pct.tolist(), strict=True)),
            **self.details,
        }
