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
