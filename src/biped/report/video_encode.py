"""Frames to a file: an H.264 MP4 through PyAV (FFmpeg), or an animated GIF through Pillow.

The MP4 takes the frames one at a time, as they are drawn, so a video of any length holds
one frame in memory; the GIF keeps every frame (quantised to a palette) until it is
written, which is why it is the fallback. Both are written atomically
(:func:`biped.report.files.atomic_write`).

PyAV is imported inside the functions (``biped --help`` does not load FFmpeg).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from biped.report.files import atomic_write

__all__ = ["ENCODERS", "Encoded", "h264_encoder", "write_gif_frames", "write_mp4"]

ENCODERS = ("libx264", "h264", "libopenh264", "mpeg4")
"""The encoders tried for the MP4, in turn: H.264 (the PyAV wheels carry libx264), else
MPEG-4 part 2 (every FFmpeg has it; fewer players open it in a browser)."""

_X264_OPTIONS = {"crf": "23", "preset": "veryfast"}
"""libx264 settings: constant quality 23 (x264's default), a preset fast enough that
encoding costs less than drawing."""


@dataclass(frozen=True)
class Encoded:
    """What was written.

    Attributes:
        path: The file.
        frames: Frames in it.
        codec: The encoder's name (``libx264``, ``mpeg4``, ``gif``).
    """

    path: Path
    frames: int
    codec: str


@functools.cache
def h264_encoder() -> str:
    """The first of :data:`ENCODERS` that this FFmpeg build has."""
    import av

    for name in ENCODERS:
        try:
            av.codec.Codec(name, "w")
        except Exception:  # an encoder this build lacks: PyAV raises UnknownCodecError
            continue
        return name
    raise RuntimeError(f"PyAV's FFmpeg has none of the encoders {list(ENCODERS)}")


def write_mp4(path: Path, frames: Iterable[NDArray[np.uint8]], fps: int) -> Encoded:
    """Encode RGB frames (all of one even size) as an MP4 at ``fps`` frames per second.

    Args:
        path: Destination file.
        frames: RGB images of shape (height, width, 3), uint8, drawn as they are asked for.
        fps: Frames per second of the video.

    Raises:
        ValueError: No frames, frames of odd or changing size.
    """
    import av

    codec = h264_encoder()
    count = 0

    def write(stream: IO[bytes]) -> None:
        nonlocal count
        container = av.open(stream, mode="w", format="mp4")
        try:
            video: Any = None  # PyAV's stream, made at the first frame (its size)
            for image in frames:
                if video is None:
                    height, width = image.shape[:2]
                    if width % 2 or height % 2:
                        raise ValueError(f"frames of {width}x{height}: yuv420p needs even sizes")
                    video = container.add_stream(codec, rate=fps)
                    video.width, video.height = width, height
                    video.pix_fmt = "yuv420p"
                    if codec.startswith("libx264"):
                        video.options = dict(_X264_OPTIONS)
                elif image.shape[:2] != (video.height, video.width):
                    raise ValueError(f"a frame of {image.shape[:2]} in a video of {height}x{width}")
                frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format="rgb24")
                container.mux(video.encode(frame))
                count += 1
            if video is None:
                raise ValueError("a video needs at least one frame")
            container.mux(video.encode(None))  # flush the encoder's delayed frames
        finally:
            container.close()

    atomic_write(path, write)
    return Encoded(path, count, codec)


def write_gif_frames(
    path: Path, frames: Iterable[NDArray[np.uint8]], fps: int, colors: int = 64
) -> Encoded:
    """Write RGB frames as a looping animated GIF, each quantised to its own palette.

    Args:
        path: Destination file.
        frames: RGB images of shape (height, width, 3), uint8.
        fps: Frames per second; a GIF keeps durations in 10 ms steps, so 10, 20, 25 or 50
            play at their rate exactly.
        colors: Palette size of each frame.

    Raises:
        ValueError: No frames.
    """
    images = list(_quantised(frames, colors))
    if not images:
        raise ValueError("a GIF needs at least one frame")
    duration_ms = round(1000.0 / fps)

    def write(stream: IO[bytes]) -> None:
        images[0].save(
            stream,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=duration_ms,
            loop=0,
        )

    atomic_write(path, write)
    return Encoded(path, len(images), "gif")


def _quantised(frames: Iterable[NDArray[np.uint8]], colors: int) -> Iterator[Image.Image]:
    for image in frames:
        yield Image.fromarray(image).quantize(colors, Image.Quantize.FASTOCTREE)
