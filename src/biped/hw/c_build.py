"""Building a firmware core on the host: the C compiler, the cache, and the errors of a build.

Each board's portable C core (planar6's leg core, spatial10's slave core) and the simavr
harness are compiled with the system C compiler into a shared library that the emulator
loads. :func:`build_shared_library` does it once per version: the library is named after a
hash of the compiler, the flags and the sources, and written atomically into the cache.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from biped.errors import BipedError

__all__ = [
    "CFirmwareBuildError",
    "CompilerNotFoundError",
    "build_shared_library",
    "cache_dir",
    "find_compiler",
    "set_prototypes",
    "source_digest",
]

_COMPILERS = ("cc", "gcc", "clang")


class CompilerNotFoundError(BipedError):
    """No C compiler to build the firmware core with.

    Attributes:
        tried: The compiler names looked for on ``PATH``.
    """

    def __init__(self, tried: tuple[str, ...]) -> None:
        self.tried = tried
        super().__init__(
            f"no C compiler found (looked for {', '.join(tried)} on PATH): install one "
            "(Debian/Ubuntu: apt-get install gcc), set CC, or use --firmware python"
        )


class CFirmwareBuildError(BipedError):
    """The compiler failed on the firmware core.

    Attributes:
        command: The compiler's command line.
        output: What it printed.
    """

    def __init__(self, command: list[str], output: str) -> None:
        self.command = command
        self.output = output
        last = output.strip().splitlines()[-1] if output.strip() else "no output"
        super().__init__(f"building the C firmware failed ({' '.join(command)}): {last}")


def find_compiler() -> str:
    """Path of the C compiler: ``$CC`` if set, else the first of cc, gcc, clang on PATH.

    Raises:
        CompilerNotFoundError: None is installed.
    """
    names = tuple(n for n in (os.environ.get("CC", ""),) if n) + _COMPILERS
    for name in names:
        path = shutil.which(name)
        if path:
            return path
    raise CompilerNotFoundError(names)


def cache_dir() -> Path:
    """Where built libraries are kept: ``$XDG_CACHE_HOME/biped``, else ``~/.cache/biped``."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "biped"


def source_digest(parts: Sequence[str], folder: Path, sources: Sequence[str]) -> str:
    """The first 16 hex digits of the SHA-256 of ``parts`` (NUL-ended) and the sources' bytes.

    Args:
        parts: The compiler and its flags.
        folder: Where the sources are.
        sources: Their file names, in a fixed order.
    """
    digest = hashlib.sha256()
    for part in parts:
        digest.update(part.encode() + b"\0")
    for name in sources:
        digest.update((folder / name).read_bytes())
    return digest.hexdigest()[:16]


def build_shared_library(
    name: str,
    source: Path,
    sources: Sequence[str],
    flags: Sequence[str],
    libraries: Sequence[str] = (),
    cache: Path | None = None,
    compiler: str | None = None,
) -> Path:
    """Compile ``source`` into ``<cache>/<name>-<digest>.so``, unless that is built already.

    Args:
        name: The library's name before its digest.
        source: The C file compiled (the others are included by it).
        sources: File names in ``source``'s folder whose bytes enter the digest.
        flags: The compiler's flags (``-shared -fPIC`` among them).
        libraries: Linker arguments after the source, e.g. ``("-lm",)``.
        cache: Where the library goes; :func:`cache_dir` when None.
        compiler: The C compiler; :func:`find_compiler`'s when None.

    Returns:
        The library's path.

    Raises:
        CompilerNotFoundError: No compiler is installed.
        CFirmwareBuildError: The compiler failed, or the cache directory is not writable.
    """
    cc = compiler or find_compiler()
    directory = cache or cache_dir()
    target = directory / f"{name}-{source_digest((cc, *flags), source.parent, sources)}.so"
    if target.exists():
        return target
    command = [cc, *flags, "-o", "", str(source), *libraries]
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, temporary = tempfile.mkstemp(prefix=f".{name}-", suffix=".so", dir=directory)
    except OSError as error:
        raise CFirmwareBuildError(
            command, f"cache directory {directory} is not writable ({error}): set XDG_CACHE_HOME"
        ) from error
    os.close(fd)
    command[command.index("")] = temporary
    try:
        try:
            done = subprocess.run(command, capture_output=True, text=True, check=False)
        except OSError as error:
            raise CFirmwareBuildError(command, f"cannot run {cc}: {error}") from error
        if done.returncode != 0:
            raise CFirmwareBuildError(command, done.stdout + done.stderr)
        os.chmod(temporary, 0o755)  # mkstemp made it private
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return target


def set_prototypes(
    library: ctypes.CDLL, prototypes: Mapping[str, tuple[object, list[object]]]
) -> None:
    """Give each function of ``library`` its result and argument types (ctypes).

    Args:
        library: The loaded library.
        prototypes: Each function's name, result type and argument types.
    """
    for name, (restype, argtypes) in prototypes.items():
        function = getattr(library, name)
        function.restype = restype
        function.argtypes = argtypes
