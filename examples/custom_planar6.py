"""Fit the planar6 gait to your own robot: longer shanks, a lower hip, a longer step.

Every number of the shipped parameter file can be overridden by key, as a TOML file given to
``biped gait planar6 --params FILE`` or, as here, a dict with the same layout; values carry
their unit and where they came from. A step the legs cannot reach is refused with the
longest one that fits. Run: ``python examples/custom_planar6.py``.
"""

from __future__ import annotations

from biped.errors import ValidationError
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.pattern import Planar6GaitParams

MY_ROBOT = {
    "geometry": {
        "l1": {"value": 35, "unit": "cm", "source": "measured on my robot: shank"},
        "l4": {"value": 35, "unit": "cm", "source": "measured on my robot: shank"},
    }
}


def main() -> None:
    robot = Planar6Params.load(MY_ROBOT, origin="example dict")
    print(f"shanks l1 = {robot.l1:.3f} m, thighs l2 = {robot.l2:.3f} m")
    for step_m in (0.4, 0.5, 0.7):
        gait = Planar6GaitParams.load(steps=4, step_length_m=step_m, hip_height_m=0.66)
        try:
            walk = plan_walk(robot, gait)
        except ValidationError as error:
            print(f"step {step_m:.2f} m: refused: {error}")
            continue
        summary = walk.summary
        print(
            f"step {step_m:.2f} m: {walk.joints.t.shape[0]} samples, "
            f"reach margin {summary.reach_margin_mm:.1f} mm"
        )


if __name__ == "__main__":
    main()
