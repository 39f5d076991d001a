"""A cache of expensive results (a walk's figures and traces) in a report's output folder.

Each entry is one ``.npz`` file named by the SHA-256 of its key: the inputs that made it
(parameters, options) and the package version, written as canonical JSON. A second run of
``biped reproduce --out DIR`` finds its walks there and takes seconds; a changed parameter, a
changed option or another version of biped misses and recomputes. Files are written
atomically (:func:`biped.report.files.atomic_write`).
"""

from __future__ import annotations

import hashlib
import io
import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import IO

import numpy as np
from numpy.typing import NDArray

from biped import __version__
from biped.report.files import atomic_write

__all__ = ["RunCache", "cache_key"]

Arrays = dict[str, NDArray[np.float64]]


def cache_key(inputs: Mapping[str, object]) -> str:
    """The SHA-256 (hex) of ``inputs`` and the package version, as canonical JSON."""
    text = json.dumps({"biped": __version__, **inputs}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


class RunCache:
    """Results keyed by their inputs, kept in a folder (or only in memory without one).

    Attributes:
        folder: Where entries are written; None keeps nothing on disk.
        earlier: A folder of an earlier run's entries to read (and copy into ``folder``);
            None when there is none.
        hits: Keys found on disk in this run.
        misses: Keys computed in this run.
    """

    def __init__(self, folder: Path | None, earlier: Path | None = None) -> None:
        self.folder = folder
        self.earlier = earlier
        self.hits: list[str] = []
        self.misses: list[str] = []

    def arrays(self, inputs: Mapping[str, object], compute: Callable[[], Arrays]) -> Arrays:
        """The arrays computed from ``inputs``: read from the folder, or computed and kept.

        Args:
            inputs: Everything the result depends on (JSON-able; others by ``repr``).
            compute: Computes the result: named float arrays (scalars as 0-d arrays).
        """
        key = cache_key(inputs)
        path = None if self.folder is None else self.folder / f"{key}.npz"
        for found in (path, None if self.earlier is None else self.earlier / f"{key}.npz"):
            if found is not None and found.is_file():
                data = found.read_bytes()
                if path is not None and found != path:
                    atomic_write(path, _writer(data))
                with np.load(io.BytesIO(data)) as stored:
                    self.hits.append(key)
                    return {n: np.array(stored[n], dtype=np.float64) for n in stored.files}
        result = compute()
        self.misses.append(key)
        if path is not None:
            buffer = io.BytesIO()
            np.savez_compressed(buffer, **result)  # type: ignore[arg-type]
            atomic_write(path, _writer(buffer.getvalue()))
        return result


def _writer(data: bytes) -> Callable[[IO[bytes]], None]:
    def write(stream: IO[bytes]) -> None:
        stream.write(data)

    return write
