"""Benchmark: planning time against the walk's length (spatial10, the thesis' gait).

Planning a walk twice as long should take about twice as long: the figure printed is the
time per step of a long walk over that of a short one (1 for linear cost; the swing feet
evaluated to the end of the walk once made it grow with the number of steps: 4.9, 12.0,
33.2 and 125.6 s for 10, 50, 100 and 200 steps on a 2-core machine).
"""

from __future__ import annotations

import time

from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk


def _seconds(steps: int) -> float:
    robot = Spatial10Params.load()
    gait = Spatial10GaitParams.load(steps=steps)
    begin = time.perf_counter()
    plan_walk(robot, gait)
    return time.perf_counter() - begin


def main() -> dict[str, float]:
    """Plan 10 and 80 steps; print and return the seconds per step and their ratio."""
    _seconds(4)  # warm-up: compiled kernels, caches
    short, long = _seconds(10), _seconds(80)
    figures = {
        "s_per_step_10": short / 10,
        "s_per_step_80": long / 80,
        "ratio_80_over_10": (long / 80) / (short / 10),
    }
    print(
        f"spatial10 planning: 10 steps {short:.2f} s, 80 steps {long:.2f} s; time per step "
        f"of the long walk / the short one: {figures['ratio_80_over_10']:.2f} (1 = linear)"
    )
    return figures


if __name__ == "__main__":
    main()
