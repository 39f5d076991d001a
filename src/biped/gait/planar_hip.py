"""A planar biped's planned ZMP against its support, and the hip's x_sd, x_ed chosen for margin.

Support interval
----------------
In the sagittal plane the support polygon is an interval of x, the hull of the sole points
the plan has on the floor (:func:`support_interval`): of each foot that is not swinging
(between toe-off and heel strike), its toe and heel where they are within
:data:`CONTACT_TOLERANCE_M` of the floor (a flat foot from heel to toe, a foot rolling onto its
toe at the toe, a foot lowering from heel strike at the heel until its toe is nearly down).
The stability margin is the signed distance of the ZMP to the interval's nearer end (negative
outside).

ZMP from the base's needed force
--------------------------------
A planar robot's planned motion needs, from the floor, a force (F_x, F_z) and a moment τ_y
about +y through some point (x_a, z_a) of its trunk (the inverse dynamics of the motion gives
them on the trunk's base joints). A force acting at the floor point (p, 0) has that moment
when ``τ_y = -z_a F_x - (p - x_a) F_z``, so the ZMP (the point of zero moment about y) is::

    p = x_a - (τ_y + z_a F_x) / F_z

Choice of x_sd, x_ed
--------------------
As Huang et al. (reference [1] of seed 000) choose the hip's distances behind and ahead of the
stance ankle at the start and end of single support (seed 000, section 4.4, eq. 4.25),
:func:`search_hip_ratios` searches (x_sd / D_s, x_ed / D_s) on a grid, then on a finer grid
around the best point, for the largest smallest margin over the whole walk; gaits the legs
cannot follow (the margin function gives NaN) are skipped.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.planar_pattern import FootGeometry, PlanarGait, PlanarPattern, sole_points

__all__ = [
    "CONTACT_TOLERANCE_M",
    "THESIS_RATIOS",
    "HipChoice",
    "PlanarZmp",
    "search_hip_ratios",
    "support_interval",
    "zmp_from_base_force",
]

Array = NDArray[np.float64]

THESIS_RATIOS: tuple[float, float] = (0.45, 0.45)
"""x_sd / D_s and x_ed / D_s of seed 000, Table 4.1."""

CONTACT_TOLERANCE_M = 0.005
"""A toe or heel of a foot that is not swinging supports the robot up to this height [m]."""


@dataclass(frozen=True)
class PlanarZmp:
    """ZMP of a planned walk and its support interval.

    Attributes:
        t: Sample times in [s], shape (n,).
        zmp_x_m: ZMP x in [m], shape (n,).
        support_m: Support interval (rear end, front end) in x in [m], shape (n, 2).
        feet_down: Whether the plan has the right, left foot on the floor, shape (n, 2).
    """

    t: Array
    zmp_x_m: Array
    support_m: Array
    feet_down: NDArray[np.bool_]

    @property
    def margin_m(self) -> Array:
        """Signed distance of the ZMP to the nearer end of the support in [m], shape (n,)."""
        margin: Array = np.minimum(
            self.zmp_x_m - self.support_m[:, 0], self.support_m[:, 1] - self.zmp_x_m
        )
        return margin

    @property
    def min_margin_m(self) -> float:
        """Smallest stability margin over the walk in [m]."""
        return float(self.margin_m.min())


def support_interval(
    feet: FootGeometry, pattern: PlanarPattern, tolerance_m: float = CONTACT_TOLERANCE_M
) -> tuple[Array, NDArray[np.bool_]]:
    """Support interval in x and the feet on the floor at every sample (module notes).

    Args:
        feet: The feet's geometry.
        pattern: The planned pattern.
        tolerance_m: Height in [m] up to which a toe or heel of a foot that is not swinging
            counts as on the floor.

    Returns:
        (support (n, 2) rear and front end in [m], feet_down (n, 2) right and left).
    """
    t = pattern.t
    n = t.shape[0]
    pose = pattern.pose
    sides = (
        (pose.right_ankle_xz, pose.right_foot_pitch, "right"),
        (pose.left_ankle_xz, pose.left_foot_pitch, "left"),
    )
    low = np.full(n, np.inf)
    high = np.full(n, -np.inf)
    down = np.zeros((n, 2), dtype=bool)
    for column, (ankle, pitch, name) in enumerate(sides):
        toe, heel = sole_points(feet, ankle, pitch)
        air = np.zeros(n, dtype=bool)
        for knots in pattern.foot_knots:
            if knots.foot == name:  # from toe-off to heel strike the foot swings
                air |= (t >= knots.t_s[1]) & (t < knots.t_s[3])
        lowest = np.minimum(toe[:, 1], heel[:, 1])
        use_toe = ~air & ((toe[:, 1] <= tolerance_m) | (toe[:, 1] <= lowest))
        use_heel = ~air & ((heel[:, 1] <= tolerance_m) | (heel[:, 1] <= lowest))
        down[:, column] = ~air
        for used, point in ((use_toe, toe[:, 0]), (use_heel, heel[:, 0])):
            low = np.where(used, np.minimum(low, point), low)
            high = np.where(used, np.maximum(high, point), high)
    return np.column_stack([low, high]), down


def zmp_from_base_force(
    force_x_n: Array, force_z_n: Array, moment_y_nm: Array, point_xz: Array
) -> Array:
    """ZMP x from the trunk's needed force and moment about a point, in [m] (module notes).

    Args:
        force_x_n: Horizontal force the floor must supply in [N], shape (n,).
        force_z_n: Vertical force in [N], shape (n,), > 0.
        moment_y_nm: Moment about +y through the point in [N·m], shape (n,).
        point_xz: The point the moment is taken about in [m], shape (n, 2).
    """
    zmp: Array = point_xz[:, 0] - (moment_y_nm + point_xz[:, 1] * force_x_n) / force_z_n
    return zmp


@dataclass(frozen=True)
class HipChoice:
    """The hip's (x_sd, x_ed) chosen for the largest smallest ZMP stability margin.

    Attributes:
        x_sd_ratio: Chosen x_sd / D_s.
        x_ed_ratio: Chosen x_ed / D_s.
        min_margin_m: Smallest margin over the walk with the chosen values in [m].
        thesis_min_margin_m: The same with the thesis' 0.45 / 0.45 in [m].
        grid_x_sd: Coarse grid of x_sd / D_s, shape (a,).
        grid_x_ed: Coarse grid of x_ed / D_s, shape (b,).
        grid_margin_m: Smallest margin on the coarse grid in [m], shape (a, b); NaN where
            the legs cannot follow the pattern.
        evaluations: Number of gaits planned.
    """

    x_sd_ratio: float
    x_ed_ratio: float
    min_margin_m: float
    thesis_min_margin_m: float
    grid_x_sd: Array
    grid_x_ed: Array
    grid_margin_m: Array
    evaluations: int

    def gait(self, gait: Any) -> Any:
        """``gait`` (a :class:`~biped.gait.planar_pattern.PlanarGait`) with the chosen ratios.

        Args:
            gait: The gait.
        """
        low = min(gait.hip_ratio_min, self.x_sd_ratio, self.x_ed_ratio)
        return gait.with_options(
            x_sd_ratio=self.x_sd_ratio, x_ed_ratio=self.x_ed_ratio, hip_ratio_min=low
        )


def _what_would_reach(
    gait: PlanarGait,
    margin_at: Callable[[PlanarGait, float, float], float],
    grid_sd: Array,
    grid_ed: Array,
) -> str:
    """What a gait the legs cannot follow at any x_sd, x_ed would need instead, and how much.

    Each of the step length, the hip height, the swing apex and the period is changed alone
    (shorter, lower, lower, slower or faster) over a coarse part of the grid; the first change
    of each that gives a gait the legs follow is named, or that none helps.
    """
    sd, ed = grid_sd[::2], grid_ed[::2]

    def follows(changed: PlanarGait) -> bool:
        return any(math.isfinite(margin_at(changed, float(a), float(b))) for a in sd for b in ed)

    changes = (
        ("step length", "step_length_m", gait.step_length_m, (0.8, 0.6, 0.4, 0.2), "m"),
        ("hip height", "hip_height_m", gait.hip_height_m, (0.98, 0.96, 0.92, 0.85), "m"),
        ("swing apex (ankle)", "apex_height_m", gait.apex_height_m, (0.8,), "m"),
        ("step period", "period_s", gait.period_s, (1.25, 0.8), "s"),
    )
    fixes = []
    for what, option, now, factors, unit in changes:
        for factor in factors:
            value = now * factor
            if follows(gait.with_options(**{option: value})):
                fixes.append(f"{what} {value:.3g} {unit} (now {now:.3g} {unit})")
                break
    asked = (
        f"step length {gait.step_length_m:.3g} m, hip height {gait.hip_height_m:.3g} m, ankle at "
        f"the swing apex {gait.apex_height_m:.3g} m, period {gait.period_s:.3g} s"
    )
    if not fixes:
        return (
            f"a gait the legs reach: none with {asked}, and no shorter step, lower hip, lower "
            "apex or other period alone makes one (the joints' ranges decide: a trunk lean, or "
            "the legs' limits)"
        )
    return f"a gait the legs reach: none with {asked}; one with {' or '.join(fixes)}"


def search_hip_ratios(
    gait: PlanarGait,
    min_margin: Callable[[Any], float],
    grid_step: float = 0.05,
    refine_step: float = 0.01,
    search_rate_hz: float = 100.0,
    x_sd_min: float = 0.0,
    x_ed_min: float = 0.0,
) -> HipChoice:
    """Search x_sd / D_s and x_ed / D_s for the largest smallest ZMP margin.

    A coarse grid of ``grid_step`` (which holds the thesis' 0.45 / 0.45 as well), then a
    grid of ``refine_step`` within one coarse step around the best point.

    Args:
        gait: The gait whose hip is chosen (every other parameter is kept).
        min_margin: The smallest planned ZMP margin of a gait in [m]; NaN for a gait the
            legs cannot follow.
        grid_step: Coarse grid spacing of the ratios, in (0, 0.5].
        refine_step: Fine grid spacing, in (0, grid_step]; equal to ``grid_step`` for no
            refinement.
        search_rate_hz: Sampling rate of the gaits planned in the search in [Hz].
        x_sd_min: Lowest x_sd / D_s searched, a multiple of ``grid_step`` in (-1, 0] (0 in
            the thesis); the highest is below 1.
        x_ed_min: Lowest x_ed / D_s searched, the same.

    Returns:
        The choice and the coarse grid of margins.

    Raises:
        ValidationError: Bad grid steps, or no point of the grid gives a gait the legs can
            follow.
    """
    if not 0.0 < grid_step <= 0.5:
        raise ValidationError("grid_step", grid_step, "in (0, 0.5]")
    if not 0.0 < refine_step <= grid_step:
        raise ValidationError("refine_step", refine_step, f"in (0, grid_step = {grid_step}]")
    lows = (x_sd_min, x_ed_min)
    for name, low in zip(("x_sd_min", "x_ed_min"), lows, strict=True):
        if not -1.0 < low <= 0.0:
            raise ValidationError(name, low, "in (-1, 0]")
    coarse = gait.with_options(rate_hz=search_rate_hz, hip_ratio_min=min(lows))
    grid_sd, grid_ed = (np.round(np.arange(low, 1.0 - 1e-9, grid_step), 6) for low in lows)
    margins = np.full((grid_sd.size, grid_ed.size), np.nan)

    def margin_at(planned: PlanarGait, x_sd: float, x_ed: float) -> float:
        if x_sd + x_ed < 0.0:  # the hip would move backward over the stance foot
            return math.nan
        return min_margin(planned.with_options(x_sd_ratio=x_sd, x_ed_ratio=x_ed))

    def evaluate(x_sd: float, x_ed: float) -> float:
        return margin_at(coarse, x_sd, x_ed)

    for i, x_sd in enumerate(grid_sd):
        for j, x_ed in enumerate(grid_ed):
            margins[i, j] = evaluate(float(x_sd), float(x_ed))
    evaluations = margins.size
    thesis = min_margin(
        coarse.with_options(x_sd_ratio=THESIS_RATIOS[0], x_ed_ratio=THESIS_RATIOS[1])
    )
    if np.all(np.isnan(margins)):
        raise ValidationError(
            "gait", "every x_sd, x_ed", _what_would_reach(coarse, margin_at, grid_sd, grid_ed)
        )
    i, j = (int(v) for v in np.unravel_index(int(np.nanargmax(margins)), margins.shape))
    best = (float(margins[i, j]), float(grid_sd[i]), float(grid_ed[j]))
    if refine_step < grid_step:
        offsets = np.arange(-grid_step, grid_step + 1e-9, refine_step)
        for x_sd in np.round(grid_sd[i] + offsets, 6):
            for x_ed in np.round(grid_ed[j] + offsets, 6):
                if not (x_sd_min <= x_sd < 1.0 and x_ed_min <= x_ed < 1.0):
                    continue
                value = evaluate(float(x_sd), float(x_ed))
                evaluations += 1
                if value > best[0]:
                    best = (value, float(x_sd), float(x_ed))
    return HipChoice(
        x_sd_ratio=best[1],
        x_ed_ratio=best[2],
        min_margin_m=best[0],
        thesis_min_margin_m=thesis,
        grid_x_sd=grid_sd,
        grid_x_ed=grid_ed,
        grid_margin_m=margins,
        evaluations=evaluations + 1,
    )
