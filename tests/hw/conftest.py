"""Shared set-up of the hardware-link tests: threads that switch promptly."""

from __future__ import annotations

import sys
from collections.abc import Iterator

import pytest


@pytest.fixture(autouse=True)
def _prompt_threads() -> Iterator[None]:
    # The emulator and the control program share the interpreter: switch threads every
    # 0.5 ms (not 5 ms) so that a computing thread does not delay a waking one.
    old = sys.getswitchinterval()
    sys.setswitchinterval(5e-4)
    yield
    sys.setswitchinterval(old)


@pytest.fixture(params=["python", "c", "avr"])
def firmware_kind(request: pytest.FixtureRequest) -> str:
    """Each planar6 board program: the Python board, the C core where a compiler is
    installed, the AVR image where avr-gcc and libsimavr are (skipped with the reason)."""
    from biped.robots.planar6 import avr_firmware
    from biped.robots.planar6.c_firmware import CompilerNotFoundError, load_library

    if request.param == "c":
        try:
            load_library()
        except CompilerNotFoundError as error:
            pytest.skip(f"no C compiler: {error}")
    if request.param == "avr" and (missing := avr_firmware.missing_toolchain()) is not None:
        pytest.skip(f"the AVR image on simavr needs {missing}")
    return str(request.param)
