"""The plots of a free walk's report: ZMP against the plan, margins, and the support from above.

Every plot has a title, and lengths in [mm] as the summary gives them (the logs keep [m]):

- :func:`zmp_figure`: the measured centre of pressure against the planned ZMP over time;
- :func:`margin_figure`: how far inside its support polygon each point stayed over time;
- :func:`support_figure`: the footprints seen from above (x-y, equal scales), the planned ZMP
  and the measured centre of pressure drawn over them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
from numpy.typing import NDArray

from biped.report.figures import figure_axes

__all__ = [
    "MM",
    "footprint_labels",
    "margin_figure",
    "sagittal_footprints_m",
    "support_figure",
    "zmp_figure",
]

Array = NDArray[np.float64]

MM = 1000.0
"""Millimetres per metre: the plots and the summary give lengths in [mm]."""

PLANNED = {"color": "k", "linestyle": "--", "linewidth": 1.2}
MEASURED = {"color": "tab:blue", "linewidth": 0.9}


def zmp_figure(
    t: Array,
    zmp_plan_m: Array,
    cop_m: Array,
    title: str,
    support_m: Array | None = None,
) -> Figure:
    """The measured centre of pressure against the planned ZMP, one panel per axis, in [mm].

    Args:
        t: Times in [s], shape (n,).
        zmp_plan_m: Planned ZMP in [m], shape (n, k) with k = 2 (x, y) or (n,) for x alone.
        cop_m: Measured centre of pressure in [m], the shape of ``zmp_plan_m``; NaN in the air.
        title: Figure title.
        support_m: The planned support interval in x (rear, front) in [m], shape (n, 2),
            shaded in the x panel; None for none.
    """
    plan = np.asarray(zmp_plan_m).reshape(len(t), -1)
    cop = np.asarray(cop_m).reshape(len(t), -1)
    figure, axes = figure_axes(plan.shape[1], 1, figsize=(9.0, 2.4 + 1.8 * plan.shape[1]))
    axes = np.atleast_1d(axes)
    for axis, ax in enumerate(axes):
        if support_m is not None and axis == 0:
            ax.fill_between(
                t,
                MM * support_m[:, 0],
                MM * support_m[:, 1],
                color="tab:green",
                alpha=0.18,
                label="planned support (feet on the floor)",
            )
        ax.plot(t, MM * plan[:, axis], label="planned ZMP", **PLANNED)
        ax.plot(t, MM * cop[:, axis], label="measured centre of pressure", **MEASURED)
        ax.set_ylabel(f"{'xy'[axis]} [mm]")
        ax.grid(alpha=0.3)
        if axis < len(axes) - 1:
            ax.tick_params(labelbottom=False)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    figure.suptitle(title)
    return figure


def margin_figure(
    t: Array,
    margin_plan_m: Array,
    margin_m: Array,
    support_margin_m: Array,
    title: str,
    limit_m: float | None = None,
) -> Figure:
    """Distances to the edge of the support, positive inside, over time, in [mm].

    Args:
        t: Times in [s], shape (n,).
        margin_plan_m: The planned ZMP's distance to the edge of the planned support in [m].
        margin_m: The measured centre of pressure's distance to the edge of the planned
            support in [m] (how well the walk kept to its plan).
        support_margin_m: The measured centre of pressure's distance to the edge of the
            actual contact polygon in [m] (the stability margin).
        title: Figure title.
        limit_m: The verdict's least stability margin in [m], drawn as a line; None for none.
    """
    figure, ax = figure_axes(figsize=(9.0, 3.6))
    ax.plot(t, MM * margin_plan_m, label="planned ZMP, in the planned support", **PLANNED)
    ax.plot(
        t, MM * margin_m, label="measured centre of pressure, in the planned support", **MEASURED
    )
    ax.plot(
        t,
        MM * support_margin_m,
        color="tab:red",
        linewidth=0.9,
        label="measured centre of pressure, in the actual contact polygon (stability margin)",
    )
    ax.axhline(0.0, color="0.3", linewidth=0.8)
    if limit_m is not None:
        ax.axhline(
            MM * limit_m, color="tab:red", linestyle=":", linewidth=1.0, label="verdict's limit"
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel("distance inside the edge [mm]")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title(title)
    return figure


def sagittal_footprints_m(
    feet_down: NDArray[np.bool_],
    ankle_x_m: Array,
    heel_m: float,
    toe_m: float,
    side_y_m: tuple[float, float],
    width_m: float,
) -> tuple[list[Array], list[str]]:
    """The footprints of a walk in the sagittal plane, seen from above, and their labels.

    One rectangle per stance (a stretch of samples the plan has the foot down): from
    ``heel_m`` behind the ankle to ``toe_m`` ahead of it, at the ankle's planned x midway
    through the stance, ``width_m`` wide about the foot's ``side_y_m``. Labelled as
    :func:`footprint_labels`, in the order the feet land.

    Args:
        feet_down: Whether the plan has the right, left foot down, shape (n, 2).
        ankle_x_m: Planned x of the right and left ankle in [m], shape (n, 2).
        heel_m: Ankle to heel along the sole in [m].
        toe_m: Ankle to toe along the sole in [m].
        side_y_m: Where the right and left foot are across, in [m].
        width_m: Width of a sole in [m].
    """
    stances = []
    for column in range(2):
        down = np.concatenate([[0], feet_down[:, column].astype(int), [0]])
        edges = np.flatnonzero(np.diff(down))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            x = float(ankle_x_m[(start + stop - 1) // 2, column])
            y = side_y_m[column]
            back, front = x - heel_m, x + toe_m
            low, high = y - width_m / 2.0, y + width_m / 2.0
            corners = np.array([[front, high], [back, high], [back, low], [front, low]])
            stances.append((int(start), column, corners))
    stances.sort(key=lambda stance: (stance[0], stance[1]))
    prints = [corners for _, _, corners in stances]
    labels = footprint_labels(["right" if column == 0 else "left" for _, column, _ in stances])
    return prints, labels


def footprint_labels(feet: Sequence[str]) -> list[str]:
    """Each footprint's label: ``"R"`` or ``"L"`` and its place in the landing order.

    Args:
        feet: Which foot (``"left"``, ``"right"``) each footprint is, in landing order.
    """
    return [f"{'L' if foot == 'left' else 'R'}{number}" for number, foot in enumerate(feet)]


def support_figure(
    footprints_m: Sequence[Array],
    zmp_plan_m: Array,
    cop_m: Array,
    title: str,
    note: str = "",
    labels: Sequence[str] = (),
) -> Figure:
    """The footprints from above with the planned ZMP and the measured centre of pressure, in
    [mm], x and y on one scale.

    Args:
        footprints_m: Each footprint's corners (x, y) in [m], shape (v, 2) each, in order.
        zmp_plan_m: Planned ZMP (x, y) in [m], shape (n, 2).
        cop_m: Measured centre of pressure (x, y) in [m], shape (n, 2); NaN in the air.
        title: Figure title.
        note: A line under the plot (e.g. what a planar robot does not measure).
        labels: A label written inside each footprint (``"R2"``: the right foot's, second
            to land); none when empty.
    """
    corners = np.vstack([np.asarray(f) for f in footprints_m]) * MM
    span = np.ptp(corners, axis=0)
    # Wide enough to read, no taller than the walk is wide in proportion.
    width = 10.0
    height = float(np.clip(width * (span[1] + 80.0) / (span[0] + 80.0), 2.6, 7.0)) + 0.8
    figure, ax = figure_axes(figsize=(width, height))
    for number, footprint in enumerate(footprints_m):
        patch = Polygon(
            MM * np.asarray(footprint),
            closed=True,
            facecolor=(0.17, 0.63, 0.17, 0.18),
            edgecolor="darkgreen",
            linewidth=0.8,
            label="footprints (planned)" if number == 0 else None,
        )
        ax.add_patch(patch)
        if number < len(labels):
            # Towards the outer edge, clear of the ZMP's path between the feet.
            corners_mm = MM * np.asarray(footprint)
            x, y = corners_mm.mean(axis=0)
            y += np.sign(y) * 0.3 * np.ptp(corners_mm[:, 1])
            ax.text(x, y, labels[number], ha="center", va="center", fontsize=8, color="darkgreen")
    plan = MM * np.asarray(zmp_plan_m)
    cop = MM * np.asarray(cop_m)
    ax.plot(plan[:, 0], plan[:, 1], label="planned ZMP", **PLANNED)
    ax.plot(cop[:, 0], cop[:, 1], label="measured centre of pressure", **MEASURED)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x, forward [mm]")
    ax.set_ylabel("y, left [mm]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_title(title)
    if note:
        figure.supxlabel(note, fontsize=8)
    return figure
