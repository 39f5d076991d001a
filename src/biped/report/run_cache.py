"""A cache of expensive results (a report row, a walk's figures) in a report's output folder.

Each entry is one file named by the SHA-256 of its key: the inputs that made it (parameters,
options), the package version, the hash of the package's own files (:func:`source_hash`:
every module and data file of ``biped``) and the numerical libraries' versions, written as
canonical JSON. Arrays are kept as ``.npz``, documents (a row with its figures) as
``.json``. A second run of ``biped reproduce --out DIR`` finds every row there and takes
seconds; a changed parameter, a changed option, an edited module or data file, another
version of biped or of numpy, scipy, MuJoCo … misses and recomputes. Files are written
atomically (:func:`biped.report.files.atomic_write`).
"""

from __future__ import annotations

import hashlib
import io
import json
from collections.abc import Callable, Mapping
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import IO

import numpy as np
from numpy.typing import NDArray

import biped
from biped import __version__
from biped.report.files import atomic_write

__all__ = ["RunCache", "cache_key", "dependency_versions", "source_hash"]

Arrays = dict[str, NDArray[np.float64]]
Document = dict[str, object]


@cache
def source_hash() -> str:
    """The SHA-256 (hex) of every file of the installed ``biped`` package (code and data).

    Compiled files (``__pycache__``) are left out; each file enters with its path relative to
    the package, so a renamed module changes the hash as an edited one does.
    """
    root = Path(biped.__file__).parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if not path.is_file() or "__pycache__" in path.parts:
            continue
        digest.update(path.relative_to(root).as_posix().encode("utf-8") + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


# The libraries whose numbers the cached results carry: another version misses.
_NUMERIC_DEPENDENCIES = ("numpy", "scipy", "mujoco", "numba", "matplotlib", "control")


@cache
def dependency_versions() -> dict[str, str]:
    """The installed versions of the numerical libraries (read without importing them)."""
    found = {}
    for name in _NUMERIC_DEPENDENCIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "absent"
    return found


def cache_key(inputs: Mapping[str, object]) -> str:
    """The SHA-256 (hex) of ``inputs``, the package version, :func:`source_hash` and the
    numerical libraries' versions (:func:`dependency_versions`).

    Args:
        inputs: Everything the result depends on besides the package (JSON-able; others by
            ``repr``).
    """
    key = {
        "biped": __version__,
        "source": source_hash(),
        "dependencies": dependency_versions(),
        **inputs,
    }
    text = json.dumps(key, sort_keys=True, default=repr)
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

    def _found(self, key: str, suffix: str) -> bytes | None:
        """An entry's bytes from the folder or the earlier one (copied over), or None."""
        path = None if self.folder is None else self.folder / f"{key}{suffix}"
        earlier = None if self.earlier is None else self.earlier / f"{key}{suffix}"
        for found in (path, earlier):
            if found is not None and found.is_file():
                data = found.read_bytes()
                if path is not None and found != path:
                    atomic_write(path, _writer(data))
                self.hits.append(key)
                return data
        self.misses.append(key)
        return None

    def has(self, inputs: Mapping[str, object], suffix: str = ".json") -> bool:
        """Whether an entry for ``inputs`` is on disk (not counted as a hit).

        Args:
            inputs: The entry's inputs.
            suffix: ``.json`` for a document, ``.npz`` for arrays.
        """
        key = cache_key(inputs)
        return any(
            folder is not None and (folder / f"{key}{suffix}").is_file()
            for folder in (self.folder, self.earlier)
        )

    def _keep(self, key: str, suffix: str, data: bytes) -> None:
        if self.folder is not None:
            atomic_write(self.folder / f"{key}{suffix}", _writer(data))

    def arrays(self, inputs: Mapping[str, object], compute: Callable[[], Arrays]) -> Arrays:
        """The arrays computed from ``inputs``: read from the folder, or computed and kept.

        Args:
            inputs: Everything the result depends on (JSON-able; others by ``repr``).
            compute: Computes the result: named float arrays (scalars as 0-d arrays).
        """
        key = cache_key(inputs)
        data = self._found(key, ".npz")
        if data is not None:
            with np.load(io.BytesIO(data)) as stored:
                return {n: np.array(stored[n], dtype=np.float64) for n in stored.files}
        result = compute()
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **result)  # type: ignore[arg-type]
        self._keep(key, ".npz", buffer.getvalue())
        return result

    def document(self, inputs: Mapping[str, object], compute: Callable[[], Document]) -> Document:
        """The JSON document computed from ``inputs``: read from the folder, or computed and kept.

        Args:
            inputs: Everything the result depends on (JSON-able; others by ``repr``).
            compute: Computes the result: a JSON-able mapping.
        """
        key = cache_key(inputs)
        data = self._found(key, ".json")
        if data is not None:
            found = json.loads(data.decode("utf-8"))
            if isinstance(found, dict):
                return found
        result = compute()
        self._keep(key, ".json", json.dumps(result, sort_keys=True).encode("utf-8"))
        return result


def _writer(data: bytes) -> Callable[[IO[bytes]], None]:
    def write(stream: IO[bytes]) -> None:
        stream.write(data)

    return write
