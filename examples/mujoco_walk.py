"""Walk spatial10 in MuJoCo: plan by ZMP preview control, track with motor models, report.

The library call behind ``biped walk``: the planned joint trajectories of seed 001 are
tracked by joint servos driving motor models (voltage, current limit, gearhead) inside a
MuJoCo simulation with foot contacts; the verdict says whether the robot fell, whether it was
stable (its centre of pressure inside the soles' actual contact polygon) and whether it
tracked its plan, each from measured figures against their thresholds.
Run: ``python examples/mujoco_walk.py [OUT_DIR]``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from biped.jobs.walk import WalkOptions, run_walk


def main(out: Path) -> None:
    options = WalkOptions(robot="spatial10", gait="brisk", steps=4)
    # A fall raises WalkFailedError, saying when, why and which joint saturated most.
    outcome = run_walk(options, out=out, video=False)
    summary = outcome.summary
    keys = (
        "steps_completed",
        "max_tracking_error_deg",
        "zmp_rms_error_m",
        "min_support_margin_m",
    )
    print(json.dumps({key: summary[key] for key in keys}, indent=1))
    if outcome.verdict is not None:
        verdict = outcome.verdict
        print(f"verdict: {verdict.status} (stable: {verdict.stable}, tracked: {verdict.tracked})")
        for check in verdict.checks:
            print(f"  {check.question}: {check.describe()}")
    print(f"report: {len(outcome.report)} files in {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/examples/walk"))
