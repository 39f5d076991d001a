"""A side-view stick-figure animation (GIF) of a planar6 walk."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
from PIL import Image

from biped.report.figures import figure_axes
from biped.report.files import write_gif
from biped.robots.planar6.gait import Planar6Walk, stick_points

__all__ = ["FPS", "MAX_FRAMES", "frame_count", "save_walk_gif"]

FPS = 20.0
"""Frame rate of the animation in [Hz]."""
MAX_FRAMES = 300
"""Most frames an animation holds: a longer walk is subsampled further and plays faster."""
_CHUNK = 100_000  # samples whose stick figure is computed at once for the extent

_RIGHT = ("right_toe", "right_heel", "right_ankle", "right_toe", "right_ankle", "right_knee", "hip")
_LEFT = ("hip", "left_knee", "left_ankle", "left_toe", "left_heel", "left_ankle")


def _strides(samples: int, dt_s: float, fps: float, max_frames: int) -> tuple[int, int]:
    """(samples per frame at ``fps``, samples per frame drawn) for a walk of ``samples``."""
    fps_stride = max(1, round(1.0 / (fps * dt_s)))
    return fps_stride, max(fps_stride, math.ceil(samples / max(1, max_frames)))


def frame_count(samples: int, dt_s: float, fps: float = FPS, max_frames: int = MAX_FRAMES) -> int:
    """Number of frames :func:`save_walk_gif` draws for a walk of ``samples`` samples.

    Args:
        samples: Samples of the walk.
        dt_s: Sample period in [s].
        fps: Frame rate of the animation in [Hz].
        max_frames: Most frames the animation holds.
    """
    return math.ceil(samples / _strides(samples, dt_s, fps, max_frames)[1])


def save_walk_gif(
    walk: Planar6Walk,
    path: Path,
    fps: float = FPS,
    dpi: int = 80,
    max_frames: int = MAX_FRAMES,
) -> Path:
    """Render the walk as an animated GIF at about ``fps`` frames per second.

    A walk longer than ``max_frames / fps`` seconds is subsampled to at most ``max_frames``
    frames and played faster, so that the file, the memory it takes (about 0.9 MB a frame
    while it is made) and the time do not grow with the walk.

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
    fps_stride, stride = _strides(n, walk.joints.dt_s, fps, max_frames)
    frames_at = np.arange(0, n, stride)
    # The drawing's extent over every sample, a chunk at a time (bounded memory).
    x_low, x_high, z_high = math.inf, -math.inf, -math.inf
    for first in range(0, n, _CHUNK):
        part = stick_points(walk.robot, walk, slice(first, first + _CHUNK))
        every_x = np.concatenate([p[:, 0] for p in part.values()])
        x_low, x_high = min(x_low, float(every_x.min())), max(x_high, float(every_x.max()))
        z_high = max(z_high, float(part["pelvis"][:, 1].max()))
    points = stick_points(walk.robot, walk, frames_at)
    figure, axes = figure_axes(figsize=(7.0, 3.0), dpi=dpi, layout="constrained")
    axes.set_xlim(x_low - 0.15, x_high + 0.15)
    axes.set_ylim(-0.05, z_high + 0.1)
    axes.set_aspect("equal")
    axes.axhline(0.0, color="0.4", linewidth=1.0)
    axes.set_xlabel("x [m]")
    axes.set_ylabel("z [m]")
    (right,) = axes.plot([], [], "-o", color="tab:red", markersize=3, linewidth=2)
    (left,) = axes.plot([], [], "-o", color="tab:blue", markersize=3, linewidth=2)
    (trunk,) = axes.plot([], [], "-", color="k", linewidth=4)
    label = axes.text(0.01, 0.92, "", transform=axes.transAxes)
    images = []
    for frame, i in enumerate(frames_at):
        right.set_data(*np.array([points[name][frame] for name in _RIGHT]).T)
        left.set_data(*np.array([points[name][frame] for name in _LEFT]).T)
        trunk.set_data(*np.array([points["hip"][frame], points["pelvis"][frame]]).T)
        label.set_text(f"t = {t[i]:5.2f} s")
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=dpi)
        images.append(Image.open(buffer))
    duration_ms = round(1000.0 * fps_stride * walk.joints.dt_s)
    return write_gif(path, images, duration_ms, colors=32)
