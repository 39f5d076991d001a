"""GR1T2 (a robot file) walks by seed 001's method generalised: plan, IK, episode, verdict."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from biped.jobs.walk import WalkOptions, run_walk
from biped.robots import registry
from biped.robots.model_file.feedforward3d import DriveTooWeakError, check_standing_torques
from biped.robots.model_file.file_robot import FileRobot
from biped.robots.model_file.walk3d import FileWalkResult, run_walk3d, stabilizer_gains
from biped.robots.model_file.walk3d_experiment import FileWalk, FileWalkOptions
from biped.robots.model_file.walk3d_plan import Walk3dPlan, plan_walk3d, standing_pose
from biped.robots.model_file.whole_body_ik import (
    ORIENTATION_TOLERANCE_RAD,
    POSITION_TOLERANCE_M,
    IKFailedError,
)
from biped.sim.walk_result import SUMMARY_KEYS, WalkResult

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("fourier_robot_descriptions") is None,
    reason="the GR1T2 model comes with the 'models' extra (fourier-robot-descriptions)",
)


@pytest.fixture(scope="module")
def robot() -> FileRobot:
    loaded = registry.load_file(EXAMPLES / "gr1t2.toml")
    assert isinstance(loaded, FileRobot)
    return loaded


@pytest.fixture(scope="module")
def walk(robot: FileRobot) -> FileWalkResult:
    """One 10-step walk, shared by the assertions below."""
    outcome = run_walk(WalkOptions(robot="gr1t2", steps=10), video=False)
    result = outcome.result
    assert isinstance(result, WalkResult) and isinstance(result.plan, Walk3dPlan)
    return result


@pytest.mark.slow
def test_gr1t2_walks_ten_steps_without_falling(walk: FileWalkResult) -> None:
    assert not walk.fell, walk.fall_reason
    assert walk.steps_planned == 10 and walk.steps_completed == 10
    assert walk.max_tracking_error_deg < 5.0
    assert walk.slip_m < 0.02  # the verdict's foot_slip
    assert walk.min_support_margin_m > 0.0
    assert not walk.saturated_pct.any() or walk.saturated_pct.max() < 5.0


@pytest.mark.slow
def test_the_stabilizer_keeps_the_centre_of_pressure_on_the_planned_zmp(
    walk: FileWalkResult,
) -> None:
    # Without the stabilizer this walk's CoP strayed 49.2 mm RMS from the planned ZMP
    # (verdict off_plan); with it, 16.3 mm, the COM within 4.3 mm of its pattern.
    assert walk.details["stabilizer"]
    assert walk.zmp_rms_error_m < 0.02
    assert float(np.nanmax(walk.com_error_m)) < 0.01
    assert walk.min_support_margin_m > 0.005  # the verdict's support_margin


@pytest.mark.slow
def test_without_the_stabilizer_the_centre_of_pressure_strays(robot: FileRobot) -> None:
    experiment = robot.walk_experiments()["free"]
    assert isinstance(experiment, FileWalk)
    params = robot.parameters()
    off = params.with_overrides({"stabilizer": {"enabled": 0}}, "test")
    assert stabilizer_gains(params).enabled and not stabilizer_gains(off).enabled
    gait = FileWalkOptions(steps=4).gait(params)
    result = run_walk3d(robot.description, experiment.walk_model(off), gait, off)
    # Measured: 50.5 mm over 4 steps without it, 12.0 mm with it.
    assert not result.details["stabilizer"] and not result.fell
    assert result.zmp_rms_error_m > 0.04


@pytest.mark.slow
def test_every_ik_sample_is_within_the_tolerances(walk: FileWalkResult) -> None:
    ik = walk.plan.ik
    assert ik.position_residual_m.max() < POSITION_TOLERANCE_M == 1e-4
    assert ik.orientation_residual_rad.max() < ORIENTATION_TOLERANCE_RAD == 1e-3
    # Forward kinematics of the splined motion puts the soles within 0.5 mm of their
    # targets on every 1 kHz sample (the IK samples are 40 ms apart).
    assert walk.plan.interpolation_error_m < 5e-4


@pytest.mark.slow
def test_the_planned_zmp_stays_inside_its_support_polygon(walk: FileWalkResult) -> None:
    assert walk.plan.stability_margin_m.min() > 0.01
    # The second stage: the model's own ZMP follows the pattern's within 1 cm.
    assert np.abs(walk.plan.model_zmp_m - walk.plan.com.zmp).max() < 0.01


@pytest.mark.slow
def test_the_summary_is_every_walks_schema_with_the_plans_own_margin(
    walk: FileWalkResult,
) -> None:
    summary = walk.summary()
    assert list(summary)[: len(SUMMARY_KEYS)] == list(SUMMARY_KEYS)
    assert summary["min_planned_margin_m"] == float(walk.plan.stability_margin_m.min())
    assert summary["stabilizer"] is True and summary["ik_samples"] == walk.plan.ik_index.shape[0]


@pytest.mark.slow
def test_the_planning_time_is_reported(walk: FileWalkResult) -> None:
    # How long planning takes against the walk is a figure of the summary, not a timed test
    # (a loaded or cold machine would fail it): a share of wall over simulated time.
    assert 0.0 < float(walk.details["plan_time_share"]) < math.inf


def test_a_step_the_legs_cannot_reach_names_the_sample_and_residual(robot: FileRobot) -> None:
    experiment = robot.walk_experiments()["free"]
    assert isinstance(experiment, FileWalk)
    params = robot.parameters()
    gait = FileWalkOptions(steps=2, step_length_m=0.9).gait(params)
    with pytest.raises(IKFailedError, match=r"sample \d+ \(t = .* residual .* shorten the step"):
        plan_walk3d(experiment.walk_model(params), gait)


def test_drives_too_weak_to_stand_are_refused(robot: FileRobot) -> None:
    experiment = robot.walk_experiments()["free"]
    assert isinstance(experiment, FileWalk)
    params = robot.parameters()
    walk_model = experiment.walk_model(params)
    model = walk_model.model
    dof = np.array([model.jnt_dofadr[model.joint(j).id] for j in robot.joints])
    stand = standing_pose(walk_model, 0.8)[0]
    torque = check_standing_torques(walk_model, stand, robot.joints, dof, np.full(12, 135.0))
    knee = robot.joints.index("right_knee_pitch_joint")
    assert abs(torque[knee]) > 20.0  # bent knees carry the weight
    with pytest.raises(
        DriveTooWeakError, match=r"knee_pitch_joint needs \d+\.\d N\*m .* 5\.0 N\*m"
    ):
        check_standing_torques(walk_model, stand, robot.joints, dof, np.full(12, 5.0))
