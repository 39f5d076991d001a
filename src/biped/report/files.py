"""Atomic file output: a reader never sees a half-written file."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory

__all__ = [
    "atomic_write",
    "output_folder",
    "write_csv",
    "write_gif",
    "write_joints_csv",
    "write_json",
]


def _umask() -> int:
    """The process's umask: from /proc where Linux shows it, else by setting it and putting
    it back (which another thread could see for an instant)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: Path, write: Callable[[IO[bytes]], None]) -> Path:
    """Write a file through a temporary sibling, then rename it into place.

    Args:
        path: Destination; its folder is created if missing.
        write: Called with the open binary temporary file.

    Returns:
        ``path``.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); a report gets the mode any new file gets.
        os.fchmod(handle, 0o666 & ~_umask())
        with os.fdopen(handle, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def write_csv(path: Path, header: Sequence[str], columns: NDArray[np.float64]) -> Path:
    """Write a numeric table, one column per header name, with full float precision.

    Args:
        path: Destination file.
        header: Column names.
        columns: Table of shape (rows, len(header)).
    """
    if columns.ndim != 2 or columns.shape[1] != len(header):
        raise ValueError(f"{len(header)} header names for a table of shape {columns.shape}")

    def write(stream: IO[bytes]) -> None:
        np.savetxt(
            stream, columns, delimiter=",", header=",".join(header), comments="", fmt="%.17g"
        )

    return atomic_write(path, write)


def write_json(path: Path, data: object) -> Path:
    """Write JSON, indented, UTF-8.

    Args:
        path: Destination file.
        data: Anything ``json.dumps`` accepts.
    """
    encoded = (json.dumps(data, indent=2, ensure_ascii=False) + "\n").encode("utf-8")

    def write(stream: IO[bytes]) -> None:
        stream.write(encoded)

    return atomic_write(path, write)


def output_folder(folder: Path) -> Path:
    """Check that ``folder`` can hold output files (it may not exist yet).

    Args:
        folder: The folder named by ``--out``.

    Raises:
        ValidationError: ``folder`` exists and is not a folder.
    """
    if folder.exists() and not folder.is_dir():
        raise ValidationError("--out", str(folder), "a folder (this is a file)")
    return folder


def write_joints_csv(path: Path, joints: JointTrajectory) -> Path:
    """Write ``t``, then ``q_<joint>`` [rad] and ``dq_<joint>`` [rad/s] for every joint.

    Args:
        path: Destination file.
        joints: The joint trajectories.
    """
    header = ["t"] + [f"q_{j}" for j in joints.joints] + [f"dq_{j}" for j in joints.joints]
    return write_csv(path, header, np.column_stack([joints.t, joints.q, joints.dq]))


def write_gif(path: Path, frames: Sequence[Image.Image], frame_ms: int, colors: int = 64) -> Path:
    """Write frames as a looping animated GIF, each quantised to an adaptive palette.

    Args:
        path: Destination file.
        frames: The pictures, all of one size.
        frame_ms: Display time of each frame in [ms].
        colors: Palette size per frame (2-256).
    """
    if not frames:
        raise ValidationError("frames", 0, "at least one frame")
    images = [f.convert("P", palette=Image.Palette.ADAPTIVE, colors=colors) for f in frames]

    def write(stream: IO[bytes]) -> None:
        images[0].save(
            stream, format="GIF", save_all=True, append_images=images[1:], duration=frame_ms, loop=0
        )

    return atomic_write(path, write)
