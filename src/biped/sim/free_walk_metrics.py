"""Figures of merit every free walk reports, from its log (spatial10, planar6).

:class:`FreeWalkMetrics` is mixed into the result dataclasses of
:mod:`biped.robots.spatial10.free_walk` and :mod:`biped.robots.planar6.free_walk`: from the logged
joint
angles, ZMP, stability margin, saturation and fall it gives the real-time factor, the
tracking and ZMP errors, the most saturated joint and the summary entries these share. Each
result says how its ZMP error is measured (a distance in x-y, or in x alone) and places the
shared entries among its own in ``summary()``.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from biped.sim.measures import tracking_error_deg

__all__ = ["LOG_PERIOD_S", "SETTLE_S", "FreeWalkMetrics", "step_at_fall"]

Array = NDArray[np.float64]

LOG_PERIOD_S = 0.01
"""Period of the measurements logged in [s]."""

SETTLE_S = 0.1
"""The figures of merit skip this first stretch [s]: the contacts build up after the reset."""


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


class FreeWalkMetrics:
    """Figures of merit shared by the free walks' results (mixed into their dataclasses).

    The result supplies the log below, :attr:`joint_names`, :attr:`zmp_error_m`,
    :attr:`trunk_x_m` and :attr:`planned_distance_m`.

    Attributes:
        joint_names: Joint names, in the order of the logged columns.
        t: Log times in [s], shape (m,).
        q_ref: Planned joint angles in [rad], shape (m, k).
        q: Joint angles in [rad], shape (m, k).
        margin_m: Margin of the measured ZMP in the planned support in [m], shape (m,).
        support_margin_m: Stability margin of the measured ZMP in the actual contact polygon
            in [m], shape (m,).
        slip_m: Largest foot slip while planned down in [m].
        fell: Whether the robot fell.
        fall_time_s: When it fell in [s]; None when it did not.
        fall_reason: What the fall detector saw ("" when it did not fall).
        steps_planned: Steps in the plan.
        steps_completed: Steps finished before a fall.
        sim_time_s: Simulated time in [s].
        wall_s: Wall-clock time of the closed loop in [s].
        saturated_pct: Share of control periods each joint was saturated in [%], shape (k,)
            (the rule of :mod:`biped.sim.measures`).
    """

    joint_names: ClassVar[tuple[str, ...]]
    t: Array
    q_ref: Array
    q: Array
    margin_m: Array
    support_margin_m: Array
    slip_m: float
    fell: bool
    fall_time_s: float | None
    fall_reason: str
    steps_planned: int
    steps_completed: int
    sim_time_s: float
    wall_s: float
    saturated_pct: Array

    @property
    def zmp_error_m(self) -> Array:
        """Distance of the measured from the planned ZMP in [m], shape (m,); NaN in the air."""
        raise NotImplementedError

    @property
    def trunk_x_m(self) -> Array:
        """How far forward the trunk is at the log times in [m], shape (m,): the x of its
        base joint (a planar robot's slide, a 3D robot's free joint), from any origin."""
        raise NotImplementedError

    @property
    def planned_distance_m(self) -> float:
        """How far the plan takes the trunk forward in [m], over the whole plan."""
        raise NotImplementedError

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
        return self.joint_names[int(np.argmax(self.saturated_pct))]

    @property
    def most_saturated_pct(self) -> float:
        """The share of time the joint most often at its limit was there in [%]."""
        return float(self.saturated_pct.max()) if self.saturated_pct.size else 0.0

    def step_at_fall(self) -> tuple[int, str] | None:
        """The step under way when the robot fell (1-based) and the foot it moves; None
        when it did not fall, or the walk does not say (:func:`step_at_fall`)."""
        return None

    def _fall_entries(self) -> dict[str, object]:
        """Summary entries of the fall and the steps completed."""
        return {
            "fell": self.fell,
            "fall_time_s": self.fall_time_s,
            "fall_reason": self.fall_reason,
            "steps_planned": self.steps_planned,
            "steps_completed": self.steps_completed,
        }

    def _distance_entries(self) -> dict[str, object]:
        """Summary entries of the distance walked and the distance planned."""
        return {"distance_m": self.distance_m, "planned_distance_m": self.planned_distance_m}

    def _tracking_entries(self) -> dict[str, object]:
        """Summary entries of time, joint and ZMP tracking (after :data:`SETTLE_S`)."""
        settled = self.t >= SETTLE_S
        margin = self.margin_m[settled]
        finite = margin[np.isfinite(margin)]
        error = self.zmp_error_m[settled]
        return {
            "sim_time_s": self.sim_time_s,
            "wall_s": self.wall_s,
            "real_time_factor": self.real_time_factor,
            "max_tracking_error_deg": self.max_tracking_error_deg,
            "zmp_rms_error_m": self.zmp_rms_error_m,
            "zmp_max_error_m": float(np.nanmax(error)) if np.isfinite(error).any() else math.nan,
            "min_support_margin_m": self.min_support_margin_m,
            "min_margin_in_planned_support_m": float(finite.min()) if finite.size else math.nan,
        }

    def _saturation_entries(self) -> dict[str, object]:
        """Summary entries of the joints' saturation."""
        return {
            "most_saturated_joint": self.most_saturated_joint,
            "saturated_pct": dict(zip(self.joint_names, self.saturated_pct.tolist(), strict=True)),
        }
