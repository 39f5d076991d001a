"""ZMP reference trajectories from a footstep plan (seed 001, Figs. 3.3-3.4 and 4.8-4.9).

The timeline, for footprints 0 … F-1 (:class:`~biped.gait.footsteps.FootstepPlan`)::

    hold | DS 0→1 | SS 1 | DS 1→2 | SS 2 | … | SS F-2 | DS F-2→end | hold

with double support (DS) lasting ``share · T_w`` and single support (SS) ``(1 - share) · T_w``
for the step period T_w. The holds stand still on both feet, the ZMP midway between
footprints 0 and 1 at the start and between F-2 and F-1 at the end.

Two patterns, both piecewise linear in time:

- ``"rectangular"`` (Figs. 3.3-3.4): in single support on foot k the ZMP moves along x only,
  from midway between footprints k-1 and k to midway between k and k+1; in double support it
  moves along y only, to the next foot. With Table 3.1's 0.2 m steps on 0.25 m feet the ZMP
  travels ±0.1 m about the foot centre, 2.5 cm inside the toe and heel (the "2.5 cm for x"
  of §3.2, read as that margin).
- ``"zigzag"`` (§4.3, Figs. 4.8-4.9): in single support the ZMP stays at the centre of the
  standing foot; in double support it moves straight to the centre of the next one.

A double-support share of 0 makes the ZMP jump between footprints.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.gait.footsteps import FootstepPlan, signed_distance_to_polygon

__all__ = ["SupportPhase", "ZmpReference", "stability_margin", "zmp_reference"]

Array = NDArray[np.float64]

Pattern = Literal["rectangular", "zigzag"]
PATTERNS: tuple[str, ...] = ("rectangular", "zigzag")


@dataclass(frozen=True)
class SupportPhase:
    """An interval of the walk and the footprints on the ground during it.

    Attributes:
        start_s: Start time in [s].
        end_s: End time in [s].
        feet: Indices of the footprints on the ground (one: single, two: double support).
    """

    start_s: float
    end_s: float
    feet: tuple[int, ...]


@dataclass(frozen=True)
class ZmpReference:
    """A sampled ZMP reference and the support phases it was made for.

    Attributes:
        t: Sample times in [s], shape (n,), t = k · dt.
        zmp: Reference ZMP (x, y) in [m], shape (n, 2).
        knot_times_s: Times of the corners of the piecewise-linear reference in [s], (K,).
        knots_m: Reference ZMP (x, y) at the knots in [m], shape (K, 2).
        phases: Support phases covering [0, t_end].
        dt_s: Sample period in [s].
    """

    t: Array
    zmp: Array
    knot_times_s: Array
    knots_m: Array
    phases: tuple[SupportPhase, ...]
    dt_s: float

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        if self.zmp.shape != (n, 2):
            raise ValidationError("zmp", self.zmp.shape, f"shape ({n}, 2)")
        if self.knots_m.shape != (self.knot_times_s.shape[0], 2):
            raise ValidationError("knots_m", self.knots_m.shape, "one (x, y) per knot time")

    def phase_index(self) -> NDArray[np.intp]:
        """Index into :attr:`phases` of every sample, shape (n,)."""
        starts = np.array([phase.start_s for phase in self.phases])
        index: NDArray[np.intp] = np.clip(
            np.searchsorted(starts, self.t + 1e-9 * self.dt_s, side="right") - 1,
            0,
            len(self.phases) - 1,
        )
        return index

    def corner_times_s(self, axis: int) -> Array:
        """Times in [s] where the reference along ``axis`` (0: x, 1: y) changes slope."""
        times, values = self.knot_times_s, self.knots_m[:, axis]
        span = np.diff(times)
        rise = np.diff(values)
        # Zero-length segments without a jump (the ends of an empty hold) are dropped.
        keep = (span > 0) | (np.abs(rise) > 1e-12)
        span, rise, starts = span[keep], rise[keep], times[:-1][keep]
        jump = span <= 0
        slope = rise / np.where(jump, 1.0, span)
        changed = ~np.isclose(slope[1:], slope[:-1], rtol=1e-9, atol=1e-12)
        # A jump is a corner too.
        changed |= jump[1:] | jump[:-1]
        corners: Array = np.unique(starts[1:][changed])
        return corners


def zmp_reference(
    plan: FootstepPlan,
    step_period_s: float,
    double_support_share: float,
    dt_s: float,
    pattern: Pattern = "rectangular",
    hold_s: float = 1.0,
) -> ZmpReference:
    """Sample the ZMP reference of a footstep plan (module docs).

    Args:
        plan: The footprints; F >= 3 (at least one step).
        step_period_s: Step period T_w = double + single support in [s], > 0.
        double_support_share: Share of T_w in double support, 0 <= share < 1.
        dt_s: Sample period in [s], > 0 and at most T_w.
        pattern: "rectangular" (Figs. 3.3-3.4) or "zigzag" (Figs. 4.8-4.9).
        hold_s: Standing time before the first and after the last step in [s], >= 0.

    Returns:
        The reference on t = 0, dt, … up to the end of the last hold.
    """
    if plan.count < 3:
        raise ValidationError(
            "footsteps", plan.count, "at least 3 footprints: the standing posture and one step"
        )
    if not np.isfinite(step_period_s) or step_period_s <= 0.0:
        raise ValidationError("step_period", step_period_s, "a step period T > 0 s")
    if not np.isfinite(double_support_share) or not 0.0 <= double_support_share < 1.0:
        raise ValidationError(
            "double_support", double_support_share, "a share of the step period in [0, 1)"
        )
    if not np.isfinite(dt_s) or dt_s <= 0.0 or dt_s > step_period_s:
        raise ValidationError("dt_s", dt_s, f"a sample period in (0, {step_period_s}] s")
    if not np.isfinite(hold_s) or hold_s < 0.0:
        raise ValidationError("hold_s", hold_s, "a standing time >= 0 s")
    if pattern not in PATTERNS:
        raise ValidationError("pattern", pattern, f"one of {PATTERNS}")
    t_ds = double_support_share * step_period_s
    t_ss = step_period_s - t_ds
    centres = plan.centres
    last = plan.count - 1
    start = 0.5 * (centres[0] + centres[1])
    finish = 0.5 * (centres[last - 1] + centres[last])
    # Midway points along x between successive footprints (rectangular pattern).
    mid_x = 0.5 * (plan.x_m[:-1] + plan.x_m[1:])

    times = [0.0, hold_s]
    knots = [start, start]
    phases = [SupportPhase(0.0, hold_s, (0, 1))]
    now = hold_s
    for support in range(1, last):
        # Double support onto footprint `support`, then single support on it.
        if pattern == "zigzag":
            arrive = centres[support]
            leave = centres[support]
        else:
            arrive = np.array([mid_x[support - 1], centres[support, 1]])
            leave = np.array([mid_x[support], centres[support, 1]])
        phases.append(SupportPhase(now, now + t_ds, (support - 1, support)))
        now += t_ds
        times.append(now)
        knots.append(arrive)
        phases.append(SupportPhase(now, now + t_ss, (support,)))
        now += t_ss
        times.append(now)
        knots.append(leave)
    phases.append(SupportPhase(now, now + t_ds, (last - 1, last)))
    now += t_ds
    times.append(now)
    knots.append(finish)
    phases.append(SupportPhase(now, now + hold_s, (last - 1, last)))
    now += hold_s
    times.append(now)
    knots.append(finish)

    knot_times = np.array(times)
    knot_values = np.array(knots)
    n = int(np.floor(now / dt_s + 1e-9)) + 1
    t = np.arange(n, dtype=np.float64) * dt_s
    zmp = _piecewise_linear(t, knot_times, knot_values)
    return ZmpReference(
        t=t,
        zmp=zmp,
        knot_times_s=knot_times,
        knots_m=knot_values,
        phases=tuple(phases),
        dt_s=float(dt_s),
    )


def stability_margin(plan: FootstepPlan, reference: ZmpReference, zmp_m: ArrayLike) -> Array:
    """Stability margin over time: signed distance of a ZMP to the support polygon (§3.1).

    Args:
        plan: The footprints the reference was made for.
        reference: Gives the support phase of every sample.
        zmp_m: ZMP (x, y) at the reference's samples in [m], shape (n, 2).

    Returns:
        Margins in [m], shape (n,); positive inside the polygon, negative outside.
    """
    zmp = np.asarray(zmp_m, dtype=float)
    if zmp.shape != reference.zmp.shape:
        raise ValidationError("zmp", zmp.shape, f"shape {reference.zmp.shape}")
    index = reference.phase_index()
    margin = np.empty(zmp.shape[0])
    # Each phase's samples, in time order, found once (a mask per phase would cost
    # samples x phases: quadratic in the walk's length).
    order = np.argsort(index, kind="stable")
    bounds = np.concatenate([[0], np.cumsum(np.bincount(index, minlength=len(reference.phases)))])
    for number, phase in enumerate(reference.phases):
        chosen = order[bounds[number] : bounds[number + 1]]
        if chosen.size:
            polygon = plan.support_polygon(phase.feet)
            margin[chosen] = signed_distance_to_polygon(zmp[chosen], polygon)
    return margin


def _piecewise_linear(t: Array, knot_times: Array, knot_values: Array) -> Array:
    """Linear interpolation between knots; at a jump (repeated time) the later value holds."""
    segment = np.clip(np.searchsorted(knot_times, t, side="right") - 1, 0, len(knot_times) - 2)
    t0, t1 = knot_times[segment], knot_times[segment + 1]
    span = np.where(t1 > t0, t1 - t0, 1.0)
    weight = np.clip((t - t0) / span, 0.0, 1.0)[:, None]
    values: Array = knot_values[segment] + weight * (
        knot_values[segment + 1] - knot_values[segment]
    )
    return values
