"""Settings every test shares, applied before any test module imports MuJoCo."""

from __future__ import annotations

import os

# Headless rendering, as the walk command sets it (biped.cli.walk): MuJoCo picks its GL
# back end when first imported, and a walk report's renderer aborts the process on a back
# end that needs a display. Whichever test imports MuJoCo first, it gets EGL.
os.environ.setdefault("MUJOCO_GL", "egl")
