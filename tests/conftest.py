"""Settings every test shares, applied before any test module imports MuJoCo."""

from __future__ import annotations

import os

import pytest

# Headless rendering, as the walk command sets it (biped.cli.walk): MuJoCo picks its GL
# back end when first imported, and a walk report's renderer aborts the process on a back
# end that needs a display. Whichever test imports MuJoCo first, it gets EGL.
os.environ.setdefault("MUJOCO_GL", "egl")


# Tests that keep real time (the hardware link over ptys, the live viewer's pacing): `make
# test` runs them alone, after the others have run on every core, so that no other test
# takes the processor they wait on.
_REALTIME = ("hw/", "cli/test_view_cli.py")


def pytest_collection_modifyitems(config: object, items: list[pytest.Item]) -> None:
    """Mark every real-time test ``realtime``."""
    for item in items:
        where = item.path.as_posix()
        if any(f"/tests/{part}" in where for part in _REALTIME):
            item.add_marker(pytest.mark.realtime)
