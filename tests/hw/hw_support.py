"""Helpers of the hardware-link tests."""

from __future__ import annotations

import contextlib
import subprocess
import sys
from collections.abc import Iterator

import numpy as np

from biped.gait.trajectory import JointTrajectory
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.pattern import Planar6GaitParams


def planar6_walk(steps: int) -> JointTrajectory:
    """The planar6 walk of ``steps`` steps at 100 Hz."""
    return plan_walk(Planar6Params.load(), Planar6GaitParams(steps=steps)).joints


def max_error_deg(q_ref: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Largest |error| of each joint in [deg]."""
    return np.degrees(np.nanmax(np.abs(q_ref - q), axis=0))


@contextlib.contextmanager
def emulator_process(*args: str) -> Iterator[list[str]]:
    """``biped emulate ARGS`` in a process of its own; yields the ports it printed.

    A real-time emulator of spatial10 takes most of a core (its 1 ms samples in Python):
    in the test's own process it would share the interpreter with the PC program and starve
    it. Run apart, as a user runs ``biped emulate`` and ``biped run`` in two terminals.
    """
    process = subprocess.Popen(
        [sys.executable, "-m", "biped.cli.app", "emulate", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    ports = []
    try:
        assert process.stdout is not None
        for line in process.stdout:
            if line.startswith("emulating"):
                break
            path = line.rpartition(": ")[2]
            if path.startswith("/dev/"):
                ports.append(path.strip())
        assert ports, "the emulator printed no port"
        yield ports
    finally:
        process.terminate()
        process.wait(timeout=10)
