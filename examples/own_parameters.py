"""Walk a robot with your own gains and contact: one parameter set, passed down.

Every number of a robot is in its one parameter file; ``robot.parameters()`` reads it and
``with_overrides`` replaces entries (each value in the unit of its entry's kind, a wrong kind
refused with the key named). The walk, its model and its controllers all take that set, and
the report's ``parameters.json`` records it. Here: the hung planar6 of seed 000's chapter 6
with the right ankle's PID gain kp1 quartered and a slipperier floor, beside the shipped set.
Run: ``python examples/own_parameters.py [OUT_DIR]``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from biped.jobs.walk import PARAMETERS_FILE, WalkOptions, run_walk
from biped.robots import registry


def main(out: Path) -> None:
    robot = registry.get("planar6")
    mine = robot.parameters().with_overrides(
        {
            "gains_pid_II": {"kp1": 25},  # %/rad, the unit of the entry
            "contact": {"friction": {"value": 0.7, "unit": "1"}},
        },
        origin="examples/own_parameters.py",
    )
    print("overridden:", ", ".join(mine.overridden))
    for label, params in (("shipped", robot.parameters()), ("mine", mine)):
        options = WalkOptions(robot="planar6", hung=True, controller="pid_II", steps=3,
                              params=params)  # fmt: skip
        outcome = run_walk(options, out=out / label, video=False)
        errors = outcome.summary["max_steady_state_error_deg"]
        print(f"{label}: steady-state error r_ankle {errors['r_ankle']:.2f} deg, "
              f"worst {max(errors.values()):.2f} deg")  # fmt: skip
    recorded = json.loads((out / "mine" / PARAMETERS_FILE).read_text(encoding="utf-8"))
    print("the report records:", recorded["sections"]["gains_pid_II"]["kp1"])


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/own_parameters"))
