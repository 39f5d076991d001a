"""A side-view stick-figure animation (GIF) of a planar6 walk."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from PIL import Image

from biped.gait.planar6_walk import Planar6Walk, stick_points
from biped.report.figures import figure_axes
from biped.report.files import write_gif

__all__ = ["save_walk_gif"]

_RIGHT = ("right_toe", "right_heel", "right_ankle", "right_toe", "right_ankle", "right_knee", "hip")
_LEFT = ("hip", "left_knee", "left_ankle", "left_toe", "left_heel", "left_ankle")


def save_walk_gif(walk: Planar6Walk, path: Path, fps: float = 20.0, dpi: int = 80) -> Path:
    """Render the walk as an animated GIF at about ``fps`` frames per second.

    Args:
        walk: The planned walk.
        path: Destination file.
        fps: Frame rate of the animation in [Hz]; the walk is subsampled to it.
        dpi: Resolution of the frames.

    Returns:
        ``path``.
    """
    points = stick_points(walk.robot, walk)
    t = walk.joints.t
    stride = max(1, round(1.0 / (fps * walk.joints.dt_s)))
    frames_at = np.arange(0, t.shape[0], stride)
    every_x = np.concatenate([p[:, 0] for p in points.values()])
    figure, axes = figure_axes(figsize=(7.0, 3.0), dpi=dpi, layout="constrained")
    axes.set_xlim(every_x.min() - 0.15, every_x.max() + 0.15)
    axes.set_ylim(-0.05, float(points["pelvis"][:, 1].max()) + 0.1)
    axes.set_aspect("equal")
    axes.axhline(0.0, color="0.4", linewidth=1.0)
    axes.set_xlabel("x [m]")
    axes.set_ylabel("z [m]")
    (right,) = axes.plot([], [], "-o", color="tab:red", markersize=3, linewidth=2)
    (left,) = axes.plot([], [], "-o", color="tab:blue", markersize=3, linewidth=2)
    (trunk,) = axes.plot([], [], "-", color="k", linewidth=4)
    label = axes.text(0.01, 0.92, "", transform=axes.transAxes)
    images = []
    for i in frames_at:
        right.set_data(*np.array([points[name][i] for name in _RIGHT]).T)
        left.set_data(*np.array([points[name][i] for name in _LEFT]).T)
        trunk.set_data(*np.array([points["hip"][i], points["pelvis"][i]]).T)
        label.set_text(f"t = {t[i]:5.2f} s")
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=dpi)
        images.append(Image.open(buffer))
    duration_ms = round(1000.0 * stride * walk.joints.dt_s)
    return write_gif(path, images, duration_ms, colors=32)
