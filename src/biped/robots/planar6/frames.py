"""How many frames planar6's walk animation draws: the arithmetic the plan's size needs too.

The animation (:mod:`biped.robots.planar6.animation`) draws them; the gait's plan size
(:meth:`biped.robots.planar6.pattern.Planar6GaitParams.plan_size`) counts them before any
walk is planned, without loading the drawing.
"""

from __future__ import annotations

import math

__all__ = ["FPS", "MAX_FRAMES", "frame_count", "strides"]

FPS = 20.0
"""Frame rate of the animation in [Hz]."""
MAX_FRAMES = 300
"""Most frames an animation holds: a longer walk is subsampled further and plays faster."""


def strides(samples: int, dt_s: float, fps: float, max_frames: int) -> tuple[int, int]:
    """(samples per frame at ``fps``, samples per frame drawn) for a walk of ``samples``.

    Args:
        samples: Samples of the walk.
        dt_s: Sample period in [s].
        fps: Frame rate of the animation in [Hz].
        max_frames: Most frames the animation holds.
    """
    fps_stride = max(1, round(1.0 / (fps * dt_s)))
    return fps_stride, max(fps_stride, math.ceil(samples / max(1, max_frames)))


def frame_count(samples: int, dt_s: float, fps: float = FPS, max_frames: int = MAX_FRAMES) -> int:
    """Number of frames the animation draws for a walk of ``samples`` samples.

    Args:
        samples: Samples of the walk.
        dt_s: Sample period in [s].
        fps: Frame rate of the animation in [Hz].
        max_frames: Most frames the animation holds.
    """
    return math.ceil(samples / strides(samples, dt_s, fps, max_frames)[1])
