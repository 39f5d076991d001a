"""Plots of a spatial10 walk in the manner of seed 001, Figs 4.8-4.26 (and 3.8-3.13)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from biped.report.figures import figure_axes
from biped.report.files import atomic_write
from biped.robots.spatial10.gait import Spatial10Walk

__all__ = ["save_walk_plots"]


def _save(figure: Figure, path: Path) -> Path:
    atomic_write(path, lambda stream: figure.savefig(stream, format="png", dpi=110))
    return path


def save_walk_plots(walk: Spatial10Walk, folder: Path) -> list[Path]:
    """Write the ZMP, COM, input, joint and footprint plots of a walk as PNG files.

    Args:
        walk: The planned walk.
        folder: Destination folder (created if missing).

    Returns:
        The paths written.
    """
    t, com = walk.reference.t, walk.com
    paths: list[Path] = []
    for axis, name in enumerate("xy"):
        figure, axes = figure_axes(figsize=(7.5, 3.4), layout="constrained")
        axes.plot(t, com.zmp_reference[:, axis], color="0.5", linewidth=2.5, label="ZMP reference")
        axes.plot(t, com.zmp[:, axis], color="tab:red", linestyle="--", label="ZMP")
        axes.plot(t, com.com[:, axis], color="tab:blue", label="COM")
        axes.set_xlabel("t [s]")
        axes.set_ylabel(f"{name} [m]")
        axes.set_title(f"{name}: ZMP reference, ZMP output and COM (Figs 4.10, 4.13)")
        axes.grid(alpha=0.3)
        axes.legend(loc="best")
        paths.append(_save(figure, folder / f"zmp_{name}.png"))
        figure, axes = figure_axes(figsize=(7.5, 3.0), layout="constrained")
        axes.plot(t, 1e3 * com.zmp_error[:, axis], color="k")
        axes.set_xlabel("t [s]")
        axes.set_ylabel("error [mm]")
        axes.set_title(f"{name} ZMP error, reference - output (Figs 4.12, 4.15)")
        axes.grid(alpha=0.3)
        paths.append(_save(figure, folder / f"zmp_error_{name}.png"))
        figure, axes = figure_axes(figsize=(7.5, 3.0), layout="constrained")
        axes.plot(t, com.jerk[:, axis], color="tab:green")
        axes.set_xlabel("t [s]")
        axes.set_ylabel("u [m/s³]")
        axes.set_title(f"input u_{name}, COM jerk (Figs 4.11, 4.14)")
        axes.grid(alpha=0.3)
        paths.append(_save(figure, folder / f"input_{name}.png"))
    figure, grid = figure_axes(5, 2, figsize=(9.0, 11.0), sharex=True, layout="constrained")
    for index, joint in enumerate(walk.joints.joints):
        axes = grid[index % 5, index // 5]
        axes.plot(
            t, np.degrees(walk.joints.q[:, index]), color="tab:red" if index < 5 else "tab:blue"
        )
        axes.set_title(f"θ{index + 1}: {joint}", fontsize=9)
        axes.set_ylabel("[deg]")
        axes.grid(alpha=0.3)
    for axes in grid[-1]:
        axes.set_xlabel("t [s]")
    paths.append(_save(figure, folder / "joint_angles.png"))
    figure, axes = figure_axes(figsize=(8.0, 3.6), layout="constrained")
    plan = walk.footsteps
    for index in range(plan.count):
        color = "tab:blue" if plan.foot[index] == "left" else "tab:red"
        axes.add_patch(Polygon(plan.footprint(index), closed=True, fill=False, edgecolor=color))
    axes.plot(*walk.reference.zmp.T, color="0.5", linewidth=2.0, label="ZMP reference")
    axes.plot(*com.com.T, color="k", label="COM (pelvis centre)")
    axes.set_aspect("equal")
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_title("COM path over the footprints (Figs 4.8, 4.26)")
    axes.legend(loc="upper left", fontsize=8)
    axes.autoscale_view()
    paths.append(_save(figure, folder / "com_path.png"))
    figure, axes = figure_axes(figsize=(7.5, 3.0), layout="constrained")
    axes.plot(t, 1e3 * walk.stability_margin_m, color="k")
    axes.axhline(0.0, color="tab:red", linewidth=1.0)
    axes.set_xlabel("t [s]")
    axes.set_ylabel("margin [mm]")
    axes.set_title("Stability margin: ZMP distance inside the support polygon")
    axes.grid(alpha=0.3)
    paths.append(_save(figure, folder / "stability_margin.png"))
    return paths
