"""What ``biped reproduce`` computes of seed 001's Fig. 4.9: the zigzag ZMP reference.

The figure is an image, but §4.3 fixes it: steps of 10 s, the first 5 s with both feet down
("changing supported leg time"), the ZMP moving from the centre of the old support foot to
the centre of the new one, the last 5 s on one foot with the ZMP at its centre; steps of
20 cm, the feet Table 4.1's l3 apart. :func:`zigzag_from_text` builds that reference from
those numbers alone; the row sets the planner's (``biped gait spatial10``) beside it.

What the text does not fix, and the construction takes from the planner: the number of
steps (10), the standing time before and after (``spatial10.toml`` [gait] hold, assumed),
the first support foot (the right) and the ZMP's start between the feet.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status

if TYPE_CHECKING:
    from biped.robots.spatial10.gait import Spatial10Walk

__all__ = ["ZIGZAG_ROWS", "zigzag_from_text"]

Array = NDArray[np.float64]
THESIS = "seed 001"


def zigzag_from_text(
    t_s: Array,
    start_s: float,
    steps: int,
    step_period_s: float,
    double_support_s: float,
    step_length_m: float,
    feet_apart_m: float,
) -> Array:
    """The ZMP reference of §4.3 at times ``t_s`` over the steps, shape (n, 2) in [m].

    Step j (1 … ``steps``) starts at ``start_s + (j - 1) T``: in double support the ZMP
    moves at constant speed from footprint j - 1 to footprint j, then rests there. Footprint
    0 is the point between the feet at x = 0, footprint j is at x = (j - 1) D, y = ∓ w / 2
    (the right foot first). Times outside the steps are NaN.

    Args:
        t_s: Sample times in [s].
        start_s: When the first step starts in [s].
        steps: Number of steps.
        step_period_s: T in [s].
        double_support_s: The double support of each step in [s].
        step_length_m: D in [m].
        feet_apart_m: w, the distance between the feet's centres across y in [m].
    """
    centres = np.zeros((steps + 1, 2))
    j = np.arange(1, steps + 1)
    centres[1:, 0] = (j - 1) * step_length_m
    centres[1:, 1] = np.where(j % 2 == 1, -0.5, 0.5) * feet_apart_m
    local = t_s - start_s
    step = np.floor(local / step_period_s).astype(int)
    inside = (local >= 0.0) & (step < steps)
    out = np.full((t_s.shape[0], 2), np.nan)
    k = step[inside]
    phase = np.clip((local[inside] - k * step_period_s) / double_support_s, 0.0, 1.0)
    out[inside] = centres[k] + phase[:, None] * (centres[k + 1] - centres[k])
    return out


def _plan(context: ReproduceContext) -> Spatial10Walk:
    from biped.robots.spatial10.reproduce_shared import walk_plan

    return walk_plan(context)


def _row(context: ReproduceContext) -> Row:
    walk = _plan(context)
    gait = walk.gait
    reference = walk.com.zmp_reference
    t = walk.com.t
    text = zigzag_from_text(
        t,
        gait.hold_s,
        gait.steps,
        gait.step_period_s,
        gait.double_support_s,
        gait.step_length_m,
        walk.robot.l3_m,
    )
    inside = np.isfinite(text[:, 0])
    worst = np.abs(reference[inside] - text[inside]).max(axis=0)
    ok = bool(np.all(worst <= 1e-9))
    figures: tuple[Figure, ...] = ()
    if context.figures:
        figures = (_figure(t, reference, text),)
    return Row(
        id="s001.fig_4_9",
        thesis=THESIS,
        ref="Fig. 4.9, §4.3, p. 113 (footprints: Fig. 4.8, Table 4.1)",
        title="the zigzag ZMP reference against time, from §4.3's words: x and y",
        thesis_value=f"figure only; fixed by §4.3: steps of {gait.step_period_s:g} s "
        f"({gait.double_support_s:g} s moving between the feet, the rest at the support "
        f"foot's centre), {gait.step_length_m * 100:g} cm steps, feet {walk.robot.l3_m:g} m "
        "apart (Table 4.1's l3)",
        ours=f"the planner's reference over the {gait.steps} steps: largest difference from the "
        f"text's x {worst[0]:.1e} m, y {worst[1]:.1e} m",
        difference=f"x {worst[0]:.1e} m, y {worst[1]:.1e} m",
        status=Status.REPRODUCED if ok else Status.UNEXPLAINED,
        tolerance="1e-9 m at every sample of the steps",
        explanation=(
            "The printed figure is an image; the reference it draws is built here from the "
            "numbers of §4.3 and Table 4.1 alone and set beside the planner's. The text does "
            f"not print the number of steps ({gait.steps} here), the standing time before "
            f"and after ({gait.hold_s:g} s, assumed), nor which foot supports first (the "
            "right); the comparison covers the steps only. "
            + ("They agree to rounding." if ok else "They differ.")
        ),
        evidence="biped.robots.spatial10.reproduce_zigzag.zigzag_from_text; biped gait spatial10",
        values={"max_x_error_m": float(worst[0]), "max_y_error_m": float(worst[1])},
        figures=figures,
    )


def _figure(t: Array, reference: Array, text: Array) -> Figure:
    from biped.report.figures import figure_axes, png_bytes

    fig, axes = figure_axes(2, 1, figsize=(8.0, 4.5), sharex=True)
    for axis, ax, label in zip((0, 1), axes, ("x ZMP [m]", "y ZMP [m]"), strict=True):
        ax.plot(t, reference[:, axis], label="planner")
        ax.plot(t, text[:, axis], ":", label="§4.3's words")
        ax.set_ylabel(label)
        ax.grid(True)
        ax.legend(loc="upper left", fontsize=8)
    axes[1].set_xlabel("time [sec]")
    return Figure(
        "fig_4_9",
        "Fig. 4.9: zigzag ZMP reference against time (the planner's and §4.3's construction)",
        png_bytes(fig),
    )


ZIGZAG_ROWS: tuple[RowSpec, ...] = (RowSpec("s001.fig_4_9", "Fig. 4.9", _row),)
"""seed 001's Fig. 4.9."""
