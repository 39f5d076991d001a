"""A 3D robot from a model file (GR1T2) walking 10 steps, beside spatial10's brisk walk.

Issue 11's targets: planning the 10-step walk (IK included) at 1 kHz takes at most 20 % of
the walk's simulated time; the IK time per sample and the walk's real-time factor are
reported beside spatial10's, measured in the same run (their ratio is the figure to compare
across machines). Planning is given as wall-clock and as processor time over the simulated
time: on a machine other jobs share, the wall-clock share grows with their load, the
processor share much less. The walk's own plan is the first in the process (it imports
``mink`` and loads its compiled kernels); a second plan of the same walk gives the warm
figures. GR1T2 comes with the ``models`` extra
(``fourier-robot-descriptions``); without it only spatial10 runs.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from biped.robots.spatial10.free_walk import brisk_gait, run_free_walk

ROBOT_FILE = Path(__file__).resolve().parents[1] / "examples" / "robots" / "gr1t2.toml"
PLAN_SHARE_TARGET = 0.2


def main() -> dict[str, float]:
    """Run both walks once and print their figures.

    Returns:
        spatial10's real-time factor; with GR1T2: its real-time factor, their ratio, the
        planning shares (wall and processor, cold and warm), the IK time per sample and the
        walk's figures.
    """
    baseline = run_free_walk(brisk_gait(10))
    figures: dict[str, float] = {
        "spatial10_brisk_real_time_factor": baseline.real_time_factor,
    }
    if importlib.util.find_spec("fourier_robot_descriptions") is None:
        print("GR1T2 skipped: install the 'models' extra (fourier-robot-descriptions)")
        print(json.dumps(figures, indent=2))
        return figures
    from biped.robots import registry
    from biped.robots.model_file.walk3d import run_walk3d
    from biped.robots.model_file.walk3d_experiment import FileWalk, FileWalkOptions
    from biped.robots.model_file.walk3d_plan import plan_walk3d

    robot = registry.load_file(ROBOT_FILE)
    experiment = robot.walk_experiments()["free"]
    assert isinstance(experiment, FileWalk)
    params = robot.parameters()
    gait = FileWalkOptions(steps=10).gait(params)
    description = experiment.file_robot.description
    walk_model = experiment.walk_model(params)
    walk = run_walk3d(description, walk_model, gait, params)
    plan = walk.plan
    warm = plan_walk3d(walk_model, gait)
    simulated = float(plan.t[-1])
    figures.update(
        {
            "gr1t2_real_time_factor": walk.real_time_factor,
            "gr1t2_over_spatial10_real_time": walk.real_time_factor / baseline.real_time_factor,
            "gr1t2_plan_wall_share": plan.plan_wall_s / simulated,
            "gr1t2_plan_cpu_share": plan.plan_cpu_s / simulated,
            "gr1t2_warm_plan_wall_share": warm.plan_wall_s / simulated,
            "gr1t2_warm_plan_cpu_share": warm.plan_cpu_s / simulated,
            "gr1t2_plan_share_target": PLAN_SHARE_TARGET,
            "gr1t2_ik_ms_per_sample": 1000.0 * plan.ik_time_per_sample_s,
            "gr1t2_warm_ik_ms_per_sample": 1000.0 * warm.ik_time_per_sample_s,
            "gr1t2_ik_samples_per_pass": float(plan.ik_index.shape[0]),
            "gr1t2_ik_share_of_plan": plan.ik_wall_s / plan.plan_wall_s,
            "gr1t2_zmp_rms_error_m": walk.zmp_rms_error_m,
            "gr1t2_max_tracking_error_deg": walk.max_tracking_error_deg,
            "gr1t2_steps_completed": float(walk.steps_completed),
        }
    )
    print(json.dumps(figures, indent=2))
    return figures


if __name__ == "__main__":
    main()
