"""A side-view stick-figure animation (GIF) of a planar6 walk.

Drawn into one figure (its lines moved and the canvas redrawn for each frame, no image file
in between), 16:9, at equal scales in x and z: the whole walk where it fits, else a view
that follows the hip; the time and the speed-up in the title, above the axes.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from biped.report.files import write_gif
from biped.robots.planar6.frames import FPS, MAX_FRAMES, frame_count, strides
from biped.robots.planar6.gait import Planar6Walk, stick_points

__all__ = ["FPS", "MAX_FRAMES", "frame_count", "save_walk_gif"]

_HEADROOM = 1.15
"""The view's height over the robot's."""
_WHOLE_WIDER = 1.6
"""The whole walk is shown where it is at most this much wider than the view the robot's
height gives; else the view follows the hip."""
_CHUNK = 100_000  # samples whose stick figure is computed at once for the extent

_RIGHT = ("right_toe", "right_heel", "right_ankle", "right_toe", "right_ankle", "right_knee", "hip")
_LEFT = ("hip", "left_knee", "left_ankle", "left_toe", "left_heel", "left_ankle")


def save_walk_gif(
    walk: Planar6Walk,
    path: Path,
    fps: float = FPS,
    dpi: int = 80,
    max_frames: int = MAX_FRAMES,
) -> Path:
    """Render the walk as an animated GIF at about ``fps`` frames per second.

    A walk longer than ``max_frames / fps`` seconds is subsampled to at most ``max_frames``
    frames and played faster, so that the file, the memory it takes (a frame is kept
    quantised to 32 colours, 0.23 MB at the default 640x360) and the time do not grow with
    the walk.

    Args:
        walk: The planned walk.
        path: Destination file.
        fps: Frame rate of the animation in [Hz]; the walk is subsampled to it.
        dpi: Resolution of the frames.
        max_frames: Most frames the animation holds.

    Returns:
        ``path``.
    """
    t = walk.joints.t
    n = t.shape[0]
    fps_stride, stride = strides(n, walk.joints.dt_s, fps, max_frames)
    frames_at = np.arange(0, n, stride)
    # The drawing's extent over every sample, a chunk at a time (bounded memory).
    x_low, x_high, z_high = math.inf, -math.inf, -math.inf
    for first in range(0, n, _CHUNK):
        part = stick_points(walk.robot, walk, slice(first, first + _CHUNK))
        every_x = np.concatenate([p[:, 0] for p in part.values()])
        x_low, x_high = min(x_low, float(every_x.min())), max(x_high, float(every_x.max()))
        z_high = max(z_high, float(part["pelvis"][:, 1].max()))
    points = stick_points(walk.robot, walk, frames_at)
    figure = Figure(figsize=(8.0, 4.5), dpi=dpi)
    canvas = FigureCanvasAgg(figure)
    axes = figure.add_axes((0.08, 0.13, 0.89, 0.77))
    # Equal scales in x and z at the axes' own aspect: the whole walk where it fits at a
    # readable size, else a window that follows the hip.
    box = axes.get_position()
    aspect = (box.width * 8.0) / (box.height * 4.5)
    height_m = z_high + 0.15
    window_m = aspect * _HEADROOM * height_m
    whole = x_high - x_low + 0.3 <= _WHOLE_WIDER * window_m
    if whole:
        window_m = max(window_m, x_high - x_low + 0.3)
    axes.set_ylim(-0.05, -0.05 + window_m / aspect)
    axes.axhline(0.0, color="0.4", linewidth=1.0)
    axes.set_xlabel("x [m]")
    axes.set_ylabel("z [m]")
    axes.grid(alpha=0.3)
    (right,) = axes.plot([], [], "-o", color="tab:red", markersize=3, linewidth=2)
    (left,) = axes.plot([], [], "-o", color="tab:blue", markersize=3, linewidth=2)
    (trunk,) = axes.plot([], [], "-", color="k", linewidth=4)
    images = []
    for frame, i in enumerate(frames_at):
        right.set_data(*np.array([points[name][frame] for name in _RIGHT]).T)
        left.set_data(*np.array([points[name][frame] for name in _LEFT]).T)
        trunk.set_data(*np.array([points["hip"][frame], points["pelvis"][frame]]).T)
        if whole:
            centre = 0.5 * (x_low + x_high)
        else:  # the hip's window, kept inside the walk's extent
            half = 0.5 * window_m
            centre = min(
                max(float(points["hip"][frame][0]), x_low - 0.15 + half), x_high + 0.15 - half
            )
        axes.set_xlim(centre - 0.5 * window_m, centre + 0.5 * window_m)
        axes.set_title(f"planar6 gait   t = {t[i]:5.2f} s   ({stride / fps_stride:g}x)", loc="left")
        canvas.draw()  # type: ignore[no-untyped-call]
        rgba = np.asarray(canvas.buffer_rgba())  # type: ignore[no-untyped-call]
        images.append(Image.fromarray(rgba[..., :3]).quantize(32, Image.Quantize.FASTOCTREE))
    duration_ms = round(1000.0 * fps_stride * walk.joints.dt_s)
    return write_gif(path, images, duration_ms, colors=32)
