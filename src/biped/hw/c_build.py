"""Building a firmware core on the host: the C compiler, and the errors of a build.

Each board's portable C core (planar6's leg core, spatial10's slave core) is compiled with
the system C compiler into a shared library that the emulator loads; this is what their
builders share.
"""

from __future__ import annotations

import os
import shutil

from biped.errors import BipedError

__all__ = ["CFirmwareBuildError", "CompilerNotFoundError", "find_compiler"]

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
