"""The walk's video: drawn from the log after the walk, an H.264 MP4 or an animated GIF.

Drawing is a pass of its own over the logged states (``qpos`` at the log times): the walk
is never simulated again. Frames come from MuJoCo's offscreen renderer
(:mod:`biped.report.video_mujoco`) where an OpenGL context opens (``MUJOCO_GL=egl`` with
Mesa or a GPU driver; ``BIPED_NO_GL=1`` skips it), else from a matplotlib side view of the
logged body positions. Either way each frame carries an overlay (time, step, speed-up and
the markers' legend) and the planned ZMP and measured centre of pressure on the floor.

The walk is shown sped up by the smallest power of two that keeps the video within
:data:`MAX_VIDEO_S`; each frame shows the logged sample nearest its time. The MP4 is
streamed to the encoder a frame at a time (:mod:`biped.report.video_encode`); the GIF,
smaller and slower, keeps its frames until it is written.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw, ImageFont

from biped.errors import ValidationError
from biped.report.footage import Footage
from biped.report.video_encode import write_gif_frames, write_mp4
from biped.report.video_mujoco import COP_RGBA, ZMP_RGBA, FixedOrTracking, MujocoFrames
from biped.report.video_mujoco import trail_indices as _trails

__all__ = [
    "FORMATS",
    "MAX_VIDEO_S",
    "Footage",
    "VideoInfo",
    "VideoSize",
    "frame_count",
    "frame_samples",
    "overlay_box",
    "video_format",
    "write_walk_video",
]

Array = NDArray[np.float64]

FORMATS = ("mp4", "gif", "none")
"""What ``--video`` accepts: an MP4 (the default), a GIF, or no video."""

MAX_VIDEO_S = 12.0
"""Longest video in [s]: the walk is sped up by the smallest power of two that fits."""


@dataclass(frozen=True)
class VideoSize:
    """Frame size and rate of one format.

    Attributes:
        width: Frame width in [px] (even: H.264's 4:2:0 sampling).
        height: Frame height in [px] (even).
        fps: Frames per second.
    """

    width: int
    height: int
    fps: int

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            if value < 16 or value % 2:
                raise ValidationError(name, value, "an even number of pixels >= 16")
        if self.fps < 1:
            raise ValidationError("fps", self.fps, "an integer >= 1")


SIZES = {"mp4": VideoSize(960, 540, 30), "gif": VideoSize(480, 270, 10)}
"""Each format's frames: the GIF smaller and slower (it is held in memory whole)."""


def video_format(value: str | bool) -> str:
    """The video format asked for: one of :data:`FORMATS` (True is mp4, False none).

    Args:
        value: ``--video``'s value, or the older flag ``--video/--no-video``.

    Raises:
        ValidationError: Anything else; it names ``--video`` and the valid values.
    """
    if value is True:
        return "mp4"
    if value is False:
        return "none"
    chosen = str(value).strip().lower()
    if chosen not in FORMATS:
        raise ValidationError("--video", value, f"one of {', '.join(FORMATS)}")
    return chosen


@dataclass(frozen=True)
class VideoInfo:
    """The video written, and what it cost.

    Attributes:
        file: The file's name in the report folder.
        frames: Frames in the video.
        fps: Frames per second.
        speedup: Walk time shown per second of video.
        render_s: Wall-clock time of drawing and encoding in [s].
        renderer: ``mujoco`` (offscreen rendering) or ``matplotlib`` (the fallback).
        codec: The encoder (``libx264``, or ``mpeg4`` where FFmpeg has no H.264; ``gif``).
        width: Frame width in [px].
        height: Frame height in [px].
    """

    file: str
    frames: int
    fps: int
    speedup: float
    render_s: float
    renderer: str
    codec: str
    width: int
    height: int

    def summary(self) -> dict[str, object]:
        """The ``video`` entry of ``summary.json``."""
        return {
            "file": self.file,
            "frames": self.frames,
            "fps": self.fps,
            "speedup": self.speedup,
            "render_s": round(self.render_s, 3),
            "renderer": self.renderer,
            "codec": self.codec,
            "size_px": [self.width, self.height],
        }

    def row(self) -> tuple[str, str]:
        """The row of ``summary.md``'s table."""
        return (
            "video",
            f"{self.file}, {self.frames} frames at {self.fps} fps, {self.speedup:g}x real time, "
            f"rendered in {self.render_s:.1f} s ({self.renderer}, {self.codec})",
        )


def frame_samples(
    t: Array, fps: int, max_video_s: float = MAX_VIDEO_S
) -> tuple[NDArray[np.intp], float]:
    """The logged sample each frame shows, and the speed-up.

    Args:
        t: Log times in [s], increasing, shape (m,).
        fps: Frames per second.
        max_video_s: Longest video in [s].

    Returns:
        (the sample index of each frame, the speed-up: a power of two >= 1).
    """
    span = float(t[-1] - t[0])
    speedup = 1.0
    while span / speedup > max_video_s:
        speedup *= 2.0
    frames = int(np.floor(span / speedup * fps + 1e-9)) + 1
    wanted = t[0] + np.arange(frames) * speedup / fps
    right = np.clip(np.searchsorted(t, wanted), 1, max(t.shape[0] - 1, 1))
    left = right - 1
    nearer = np.where(np.abs(t[left] - wanted) <= np.abs(t[right] - wanted), left, right)
    return np.clip(nearer, 0, t.shape[0] - 1).astype(np.intp), speedup


def frame_count(video: str | bool, span_s: float) -> int:
    """Frames of the video of a walk of ``span_s`` seconds (0 for ``none``), before it runs.

    Args:
        video: One of :data:`FORMATS` (True is mp4, False none).
        span_s: Simulated time of the walk in [s].

    Raises:
        ValidationError: An unknown format.
    """
    chosen = video_format(video)
    if chosen == "none":
        return 0
    fps = SIZES[chosen].fps
    return int(frame_samples(np.linspace(0.0, max(span_s, 0.0), 2), fps)[0].shape[0])


def write_walk_video(folder: Path, footage: Footage, video: str | bool = "mp4") -> VideoInfo | None:
    """Draw and write the walk's video into ``folder`` (``walk.mp4`` or ``walk.gif``).

    Args:
        folder: The report folder.
        footage: What to show.
        video: One of :data:`FORMATS` (True is mp4, False none); ``none`` writes nothing
            and returns None.

    Raises:
        ValidationError: An unknown format.
    """
    chosen = video_format(video)
    if chosen == "none":
        return None
    size = SIZES[chosen]
    started = time.perf_counter()
    samples, speedup = frame_samples(footage.t, size.fps)
    frames, renderer = _frames(footage, samples, size)
    labelled = _labelled(frames, footage, samples, speedup, size)
    path = folder / f"walk.{chosen}"
    if chosen == "mp4":
        encoded = write_mp4(path, labelled, size.fps)
    else:
        encoded = write_gif_frames(path, labelled, size.fps)
    return VideoInfo(
        path.name,
        encoded.frames,
        size.fps,
        speedup,
        time.perf_counter() - started,
        renderer,
        encoded.codec,
        size.width,
        size.height,
    )


def _frames(
    footage: Footage, samples: NDArray[np.intp], size: VideoSize
) -> tuple[Iterator[NDArray[np.uint8]], str]:
    """The frames, from MuJoCo where it can draw, else from matplotlib."""
    if footage.mjcf and footage.qpos is not None and os.environ.get("BIPED_NO_GL") != "1":
        try:
            drawn = MujocoFrames(footage.mjcf, size.width, size.height, footage.qpos[samples])
        except Exception:  # no GL context, no library, no display: draw the stick figure
            drawn = None
        if drawn is not None:
            trunk, height_m = drawn.trunk_and_height()
            fovy = float(drawn.model.vis.global_.fovy)
            camera = FixedOrTracking.framing(
                trunk, height_m, drawn.floor_z_m, size.width / size.height, fovy
            )
            trail = _trails(samples, footage.t)
            return drawn.frames(camera, footage.zmp_plan_m, footage.cop_m, trail), "mujoco"
    from biped.report.video_stick import stick_frames

    return stick_frames(footage, samples, size.width, size.height), "matplotlib"


def _labelled(
    frames: Iterator[NDArray[np.uint8]],
    footage: Footage,
    samples: NDArray[np.intp],
    speedup: float,
    size: VideoSize,
) -> Iterator[NDArray[np.uint8]]:
    font = _font(max(10, round(size.height / 27)))
    steps = len(footage.step_starts_s)
    legend = []
    if footage.zmp_plan_m is not None:
        legend.append(("planned ZMP", ZMP_RGBA))
    if footage.cop_m is not None:
        legend.append(("measured COP", COP_RGBA))
    for image, sample in zip(frames, samples, strict=True):
        t_s = float(footage.t[sample])
        lines = [footage.title] if footage.title else []
        lines.append(f"t = {t_s:6.2f} s")
        if steps:
            lines.append(f"step {min(footage.step_at(t_s), steps)} of {steps}")
        lines.append(f"{speedup:g}x real time")
        yield overlay_box(image, lines, legend, font)


def overlay_box(
    image: NDArray[np.uint8],
    lines: Sequence[str],
    legend: Sequence[tuple[str, tuple[float, ...]]],
    font: Any,
) -> NDArray[np.uint8]:
    """The frame with a dark, half-transparent box of text lines in its top-left corner.

    Args:
        image: RGB frame, shape (height, width, 3).
        lines: Text lines, top to bottom.
        legend: (label, rgba in [0, 1]) rows drawn under the lines with a colour dot.
        font: A PIL font.
    """
    picture = Image.fromarray(image).convert("RGBA")
    layer = Image.new("RGBA", picture.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    line_h = int(font.size * 1.3) if hasattr(font, "size") else 14
    pad = line_h // 2
    texts = list(lines) + [label for label, _ in legend]
    width = max(int(draw.textlength(text, font=font)) for text in texts) + 2 * pad + line_h
    height = line_h * len(texts) + 2 * pad
    draw.rounded_rectangle((pad, pad, pad + width, pad + height), pad // 2, (0, 0, 0, 150))
    y = 2 * pad
    for text in lines:
        draw.text((2 * pad, y), text, font=font, fill=(255, 255, 255, 255))
        y += line_h
    for label, rgba in legend:
        r = line_h // 3
        cy = y + line_h // 2
        colour = (*(round(255 * c) for c in rgba[:3]), 255)
        draw.ellipse((2 * pad, cy - r, 2 * pad + 2 * r, cy + r), fill=colour)
        draw.text((2 * pad + 3 * r, y), label, font=font, fill=(255, 255, 255, 255))
        y += line_h
    return np.asarray(Image.alpha_composite(picture, layer).convert("RGB"))


def _font(size_px: int) -> Any:
    """Pillow's own scalable font (FreeType), else its fixed bitmap one."""
    try:
        return ImageFont.load_default(size=size_px)
    except (TypeError, OSError):  # a Pillow without FreeType
        return ImageFont.load_default()
