"""A 3D stick-figure animation (GIF) of a spatial10 walk.

Drawn into one 16:9 figure (its lines moved and the canvas redrawn for each frame, no image
file in between), at most five ticks on each axis so their labels never run together, the
time in the title above the axes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from PIL import Image

from biped.report.files import write_gif
from biped.robots.spatial10 import forward_kinematics
from biped.robots.spatial10.gait import FRAMES, Spatial10Walk

__all__ = ["FRAMES", "save_walk_gif"]

_FRAME_MS = 80


def save_walk_gif(walk: Spatial10Walk, path: Path, frames: int = FRAMES, dpi: int = 72) -> Path:
    """Render the walk as an animated GIF of about ``frames`` frames, sped up to fit.

    The skeleton is drawn from the forward kinematics of the joint trajectories, starting at
    the right ankle, so the picture shows what the joint angles do.

    Args:
        walk: The planned walk.
        path: Destination file.
        frames: Number of frames; the walk is subsampled evenly.
        dpi: Resolution of the frames.

    Returns:
        ``path``.
    """
    t = walk.joints.t
    chosen = np.unique(np.linspace(0, t.shape[0] - 1, max(2, frames)).round().astype(int))
    pose = forward_kinematics(walk.robot, walk.joints.q[chosen], walk.r_ankle_m[chosen])
    chain = [
        pose.r_ankle_m,
        pose.r_knee_m,
        pose.r_hip_m,
        pose.pelvis_m,
        pose.l_hip_m,
        pose.l_knee_m,
        pose.l_ankle_m,
    ]
    figure = Figure(figsize=(8.0, 4.5), dpi=dpi)
    canvas = FigureCanvasAgg(figure)
    axes: Any = figure.add_axes((0.0, 0.0, 1.0, 0.92), projection="3d")  # an Axes3D
    x_all = np.concatenate([p[:, 0] for p in chain])
    axes.set_xlim(x_all.min() - 0.2, x_all.max() + 0.2)
    axes.set_ylim(-0.4, 0.4)
    axes.set_zlim(0.0, walk.robot.z_cd_m + 0.1)
    axes.set_box_aspect((float(np.ptp(x_all)) + 0.4, 0.8, walk.robot.z_cd_m + 0.1))
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_zlabel("z [m]")
    for axis in (axes.xaxis, axes.yaxis, axes.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    axes.tick_params(labelsize=8)
    title = figure.text(0.02, 0.95, "", fontsize=11)
    speedup = (t[chosen[1]] - t[chosen[0]]) / 0.08 if chosen.shape[0] > 1 else 1.0
    plan = walk.footsteps
    for index in range(plan.count):
        corners = np.vstack([plan.footprint(index), plan.footprint(index)[:1]])
        color = "tab:blue" if plan.foot[index] == "left" else "tab:red"
        axes.plot(corners[:, 0], corners[:, 1], 0.0, color=color, linewidth=0.6, alpha=0.5)
    (skeleton,) = axes.plot([], [], [], "-o", color="k", markersize=3, linewidth=2)
    (path_line,) = axes.plot([], [], [], color="0.5", linewidth=1)
    images = []
    for frame, sample in enumerate(chosen):
        points = np.array([p[frame] for p in chain])
        skeleton.set_data(points[:, 0], points[:, 1])
        skeleton.set_3d_properties(points[:, 2])
        trail = walk.pelvis_m[: sample + 1 : 50]
        path_line.set_data(trail[:, 0], trail[:, 1])
        path_line.set_3d_properties(np.zeros(trail.shape[0]))
        title.set_text(f"spatial10 gait   t = {t[sample]:6.2f} s   ({speedup:.2g}x)")
        canvas.draw()  # type: ignore[no-untyped-call]
        rgba = np.asarray(canvas.buffer_rgba())  # type: ignore[no-untyped-call]
        images.append(Image.fromarray(rgba[..., :3]).quantize(32, Image.Quantize.FASTOCTREE))
    return write_gif(path, images, _FRAME_MS, colors=32)
