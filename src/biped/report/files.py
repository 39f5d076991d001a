"""Atomic file output: a reader never sees a half-written file."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from biped.errors import ValidationError
from biped.gait.trajectory import JointTrajectory

__all__ = [
    "RunFolder",
    "atomic_write",
    "fresh_run_folder",
    "output_folder",
    "run_folder",
    "write_csv",
    "write_csv_columns",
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


def _reason(error: OSError) -> str:
    return error.strerror or type(error).__name__


def fresh_run_folder(parent: Path, name: str) -> Path:
    """A folder under ``parent`` that does not exist yet: ``name-YYYYmmdd-HHMMSS[-n]``.

    Args:
        parent: Where runs go (e.g. ``out/walk``).
        name: What ran (e.g. the robot's name).
    """
    stamp = time.strftime("%Y%m%d-%H%M%S")
    candidate = parent / f"{name}-{stamp}"
    number = 2
    while candidate.exists():
        candidate = parent / f"{name}-{stamp}-{number}"
        number += 1
    return candidate


# A file that one of biped's commands writes at the top of its output folder (gait and walk,
# reproduce, zmp compare, motor compare): a folder holding one is an earlier run's.
_RUN_MARKERS = frozenset(
    {"summary.json", "reproduce.json", "k2_preview.png", "observer_states.png"}
)


def _what_is_there(folder: Path) -> str:
    """What a non-empty output folder holds, for the refusal: an earlier run, or files no
    run of biped wrote (which ``--overwrite`` would delete)."""
    names = sorted(entry.name for entry in folder.iterdir())
    count = f"{len(names)} {'entry' if len(names) == 1 else 'entries'}"
    markers = sorted(_RUN_MARKERS.intersection(names))
    if markers:
        return (
            f"an empty or new folder (this one holds an earlier run: {count}, e.g. "
            f"{markers[0]}; pass --overwrite to replace it whole, or name another folder)"
        )
    shown = ", ".join(names[:3]) + (", ..." if len(names) > 3 else "")
    return (
        f"an empty or new folder (this one holds {count} that no run of biped wrote: "
        f"{shown}; choose an empty folder, or --overwrite to delete "
        f"{'it' if len(names) == 1 else 'them'} and replace the folder whole)"
    )


class RunFolder:
    """A run's output folder, written whole or not at all.

    The run writes into a hidden folder beside the target (:attr:`path`);
    :meth:`commit` renames it into place, :meth:`abandon` removes it (or, when the run got
    as far as writing files, keeps them as ``<target>.incomplete-<time>`` and says so). The
    checks run when it is made, before any work: the target must be a folder that is empty,
    missing, or (with ``overwrite``) replaced whole; its parent must be writable.

    Attributes:
        target: The folder asked for.
        path: The folder the run writes into until it is committed.
        overwrite: Whether an existing, non-empty target is replaced.
    """

    def __init__(self, target: Path, overwrite: bool = False, option: str = "--out") -> None:
        """Check the target and make the temporary folder beside it.

        Args:
            target: The folder asked for.
            overwrite: Replace an existing, non-empty target whole.
            option: The option that named it, for error messages.

        Raises:
            ValidationError: The target is a file, is not empty (without ``overwrite``), or
                cannot be written.
        """
        self.target = target
        self.overwrite = overwrite
        self._option = option
        try:
            if target.exists() and not target.is_dir():
                raise ValidationError(option, str(target), "a folder (this is a file)")
            if target.is_dir() and any(target.iterdir()) and not overwrite:
                raise ValidationError(option, str(target), _what_is_there(target))
            target.parent.mkdir(parents=True, exist_ok=True)
            self.path = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
            os.chmod(self.path, 0o777 & ~_umask())
        except OSError as error:
            raise ValidationError(
                option, str(target), f"a folder this user can write ({_reason(error)})"
            ) from None

    def final(self, paths: Sequence[Path]) -> list[Path]:
        """Where files written under :attr:`path` will be once committed.

        Args:
            paths: Files written into :attr:`path`.
        """
        return [self.target / p.relative_to(self.path) for p in paths]

    def commit(self) -> Path:
        """Rename the finished run into place (replacing the old target when asked).

        Returns:
            The target.
        """
        old: Path | None = None
        if self.target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.old.", dir=self.target.parent))
            os.replace(self.target, old / self.target.name)
        os.replace(self.path, self.target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.target

    def abandon(self) -> Path | None:
        """Remove an unfinished run; keep what it wrote under a name that says so.

        Returns:
            Where the partial files are kept, or None when there were none.
        """
        try:
            if not any(self.path.iterdir()):
                self.path.rmdir()
                return None
            kept = self.target.with_name(
                f"{self.target.name}.incomplete-{time.strftime('%Y%m%d-%H%M%S')}"
            )
            os.replace(self.path, kept)
            return kept
        except OSError:
            return self.path if self.path.exists() else None


@contextmanager
def run_folder(
    target: Path | None,
    overwrite: bool = False,
    on_abandon: Callable[[Path], None] | None = None,
) -> Iterator[RunFolder | None]:
    """A :class:`RunFolder` for the block: committed when it ends, abandoned if it raises.

    Args:
        target: The folder asked for; None when the command writes nothing (yields None).
        overwrite: Replace an existing, non-empty target whole.
        on_abandon: Told where the partial files of a failed block are kept.
    """
    if target is None:
        yield None
        return
    run = RunFolder(target, overwrite)
    try:
        yield run
    except BaseException:
        kept = run.abandon()
        if kept is not None and on_abandon is not None:
            on_abandon(kept)
        raise
    run.commit()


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


def write_csv_columns(
    path: Path,
    header: Sequence[str],
    columns: Sequence[NDArray[np.float64]],
    every: int = 1,
    chunk_rows: int = 8192,
) -> Path:
    """Write a numeric table from its columns, streamed to disk a chunk of rows at a time.

    The bytes are those :func:`write_csv` writes for ``np.column_stack(columns)[::every]``
    (``%.17g``, full float precision), but the table is never built whole: each chunk of
    rows is stacked, formatted and written, so memory stays bounded by ``chunk_rows``
    however long the table. The file appears only when complete (:func:`atomic_write`).

    Args:
        path: Destination file.
        header: Column names.
        columns: Arrays of one length n, each of shape (n,) or (n, k); their widths add up
            to ``len(header)``.
        every: Keep every ``every``-th row: rows 0, every, 2·every, … (1: all).
        chunk_rows: Rows formatted at once.

    Raises:
        ValidationError: ``every`` or ``chunk_rows`` is not an integer >= 1.
        ValueError: The columns differ in length or do not match the header.
    """
    for name, value in (("every", every), ("chunk_rows", chunk_rows)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValidationError(name, value, "an integer >= 1")
    arrays = [np.asarray(column) for column in columns]
    if not arrays or any(a.ndim not in (1, 2) for a in arrays):
        raise ValueError("columns must be one or more arrays of shape (n,) or (n, k)")
    rows = arrays[0].shape[0]
    if any(a.shape[0] != rows for a in arrays):
        raise ValueError(f"columns of different lengths: {[a.shape[0] for a in arrays]}")
    width = sum(1 if a.ndim == 1 else a.shape[1] for a in arrays)
    if width != len(header):
        raise ValueError(f"{len(header)} header names for a table of {width} columns")
    kept = -(-rows // every)  # rows written: ceil(rows / every)
    row_format = ",".join(["%.17g"] * width) + "\n"

    def write(stream: IO[bytes]) -> None:
        stream.write((",".join(header) + "\n").encode("latin1"))
        for first in range(0, kept, chunk_rows):
            last = min(first + chunk_rows, kept)
            part = slice(first * every, (last - 1) * every + 1, every)
            chunk = np.column_stack([a[part] for a in arrays])
            # One % over the whole chunk: the same text np.savetxt makes row by row.
            text = (row_format * chunk.shape[0]) % tuple(chunk.ravel().tolist())
            stream.write(text.encode("latin1"))

    return atomic_write(path, write)
