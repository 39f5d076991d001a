"""What the closed loop costs on top of MuJoCo's own physics step, for the three walks.

For each walk (spatial10 brisk, planar6 free, planar6 hung) this runs, in one process:

1. the walk with ``mujoco.mj_step`` wrapped, to capture the model, its state at the first
   step and the actuator inputs ``ctrl`` of every physics step (this run also compiles, or
   loads from the disk cache, what the loop compiles);
2. then, :data:`ROUNDS` times in turn, the walk again, timing its closed loop (``wall_s`` of
   its result: planning and feed-forward are not counted), and bare ``mujoco.mj_step`` on
   that very model from that very state, fed the captured ``ctrl``: MuJoCo is
   deterministic, so this replays the walk's motion, contacts included, with nothing around
   the step but one copy of ``ctrl``.

Each side keeps its best (shortest) round: on a loaded machine the other jobs only ever add
time, and alternating the two lets neither side have all the quiet moments. It prints both
real-time factors (simulated over wall-clock time) and their ratio, walk over bare: 1 would
be a loop that costs nothing besides the physics.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from collections.abc import Callable, Iterator
from typing import Any

import mujoco
import numpy as np

from biped.robots.planar6.free_walk import run_planar6_free
from biped.robots.planar6.hip_choice import choose_hip_ratios
from biped.robots.planar6.hung import run_hung
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10.free_walk import brisk_gait, run_free_walk

ROUNDS = 3
"""Rounds of walk and bare replay, in turn; each side keeps its best."""


class _Capture:
    """The model, first state and every ``ctrl`` that ``mj_step`` saw."""

    def __init__(self) -> None:
        self.model: Any = None
        self.first: Any = None
        self.ctrl: list[np.ndarray] = []


@contextlib.contextmanager
def _capturing() -> Iterator[_Capture]:
    capture = _Capture()
    bare = mujoco.mj_step

    def step(model: Any, data: Any, *args: Any) -> None:
        if capture.model is None:
            capture.model = model
            capture.first = mujoco.MjData(model)
            mujoco.mj_copyData(capture.first, model, data)
        if model is capture.model:
            capture.ctrl.append(np.array(data.ctrl))
        bare(model, data, *args)

    mujoco.mj_step = step
    try:
        yield capture
    finally:
        mujoco.mj_step = bare


def _bare_seconds(capture: _Capture) -> tuple[float, float]:
    """(simulated, wall-clock) seconds of bare stepping along the captured inputs."""
    model = capture.model
    data = mujoco.MjData(model)
    mujoco.mj_copyData(data, model, capture.first)
    ctrls = np.array(capture.ctrl)
    ctrl = data.ctrl
    step = mujoco.mj_step
    start = time.perf_counter()
    for row in ctrls:
        ctrl[:] = row
        step(model, data)
    wall = time.perf_counter() - start
    return ctrls.shape[0] * float(model.opt.timestep), wall


def _compare(
    name: str, walk: Callable[[], tuple[float, float]], rounds: int = ROUNDS
) -> dict[str, float]:
    with _capturing() as capture:
        walk()  # also compiles or loads whatever the loop compiles
    walk_walls, bare_walls = [], []
    for _ in range(rounds):
        sim_s, wall_s = walk()
        walk_walls.append(wall_s)
        bare_sim_s, bare_wall_s = _bare_seconds(capture)
        bare_walls.append(bare_wall_s)
    walk_rtf = sim_s / min(walk_walls)
    bare_rtf = bare_sim_s / min(bare_walls)
    return {
        f"{name}_sim_s": sim_s,
        f"{name}_walk_real_time_factor": walk_rtf,
        f"{name}_bare_mj_step_real_time_factor": bare_rtf,
        f"{name}_ratio": walk_rtf / bare_rtf,
        f"{name}_rounds": float(rounds),
    }


def _spatial10() -> tuple[float, float]:
    result = run_free_walk(brisk_gait(8), zmp_passes=1)
    return result.sim_time_s, result.wall_s


def _planar6_free() -> tuple[float, float]:
    gait = Planar6GaitParams.load(steps=6)
    gait = choose_hip_ratios(planar6_parameters(), gait).gait(gait)
    result = run_planar6_free(gait)
    return result.sim_time_s, result.wall_s


def _planar6_hung() -> tuple[float, float]:
    result = run_hung("pid_II", steps=6)
    return float(result.t[-1] - result.t[0]) + float(result.t[1] - result.t[0]), result.wall_s


def main(rounds: int = ROUNDS) -> dict[str, float]:
    """Time the three walks and bare stepping along them; print and return the figures.

    Args:
        rounds: Rounds of walk and bare replay per walk (more on a loaded machine).
    """
    figures: dict[str, float] = {}
    figures |= _compare("spatial10_brisk", _spatial10, rounds)
    figures |= _compare("planar6_free", _planar6_free, rounds)
    figures |= _compare("planar6_hung", _planar6_hung, rounds)
    print(json.dumps(figures, indent=2))
    return figures


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=ROUNDS, help="rounds per walk")
    main(parser.parse_args().rounds)
