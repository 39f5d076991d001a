"""planar6 joint trajectories: FK(IK(pattern)) and smooth Jacobian rates along the whole gait."""

from __future__ import annotations

import numpy as np
import pytest

from biped.robots.planar6 import Planar6Params, forward_kinematics, inverse_kinematics
from biped.robots.planar6.gait import plan_walk, sole_points, stick_points
from biped.robots.planar6.pattern import Planar6GaitParams, plan_pattern

ROBOT = Planar6Params.load()
GAIT = Planar6GaitParams.load(steps=8, rate_hz=1000.0)
WALK = plan_walk(ROBOT, GAIT)


def test_fk_of_ik_reproduces_the_pattern_at_every_sample() -> None:
    pose = WALK.pattern.pose
    toe, _ = sole_points(ROBOT, pose.right_ankle_xz, pose.right_foot_pitch)
    frames = forward_kinematics(ROBOT, WALK.joints.q, pose.right_foot_pitch, toe)
    xz = [0, 2]
    np.testing.assert_allclose(frames.origin(1)[:, xz], pose.right_ankle_xz, atol=1e-9)
    np.testing.assert_allclose(frames.origin(3)[:, xz], pose.hip_xz, atol=1e-9)
    np.testing.assert_allclose(frames.origin(8)[:, xz], pose.left_ankle_xz, atol=1e-9)
    np.testing.assert_allclose(frames.left_foot_pitch, pose.left_foot_pitch, atol=1e-9)
    np.testing.assert_allclose(frames.trunk_pitch, 0.0, atol=1e-9)


def _thesis_beta1(t: np.ndarray) -> np.ndarray:
    """β₁ of (3.29) on the thesis' knee branch: zero where the right shank is vertical."""
    pose = WALK.pattern.pose_at(t)
    (x01, z01), (x03, z03) = pose.right_ankle_xz.T, pose.hip_xz.T
    l1, l2 = ROBOT.l1, ROBOT.l2
    d_r = ((x03 - x01) ** 2 + (z03 - z01) ** 2 - l1**2 - l2**2) / (2 * l1 * l2)
    theta3 = np.arctan2(-np.sqrt(1 - d_r**2), d_r)
    return (l1 + l2 * np.cos(theta3)) * (x01 - x03) + l2 * (z01 - z03) * np.sin(theta3)


def test_velocities_match_the_ik_derivative_everywhere_and_at_the_thesis_singularity() -> None:
    t = WALK.joints.t
    h = 1e-7  # the cubic feet are only C1 at lift-off, where a step h errs by about h*jump(ddq)/2
    pattern = WALK.pattern
    plus = inverse_kinematics(ROBOT, pattern.pose_at(t + h))
    minus = inverse_kinematics(ROBOT, pattern.pose_at(t - h))
    numeric = (plus - minus) / (2 * h)
    dq = WALK.joints.dq
    scale = np.abs(dq).max(axis=0)
    np.testing.assert_allclose(dq, numeric, rtol=0.0, atol=1e-4 * scale.max())
    # The thesis reports its (3.31) singular at θ3 = -37.886° (Figs 4.19-4.22); on its knee
    # branch that is where β₁ of (3.29) changes sign. Check there, sample by sample.
    beta = _thesis_beta1(t)
    crossings = np.flatnonzero(np.sign(beta[1:]) != np.sign(beta[:-1]))
    assert crossings.size >= GAIT.steps - 2
    near = np.unique(np.concatenate([crossings + k for k in range(-3, 5)]))
    np.testing.assert_allclose(dq[near], numeric[near], rtol=1e-4, atol=1e-6)
    assert (
        np.all(np.isfinite(dq)) and np.abs(np.diff(dq, axis=0)).max() < 0.05
    )  # [rad/s] per ms: no spikes


def test_accelerations_match_the_derivative_of_the_velocities() -> None:
    t = WALK.joints.t
    h = 1e-6
    pattern = WALK.pattern
    from biped.robots.planar6 import joint_velocities

    def rate(times: np.ndarray) -> np.ndarray:
        pose = pattern.pose_at(times)
        return joint_velocities(ROBOT, inverse_kinematics(ROBOT, pose), pattern.pose_at(times, 1))

    numeric = (rate(t + h) - rate(t - h)) / (2 * h)
    # Away from lift-off and touchdown, where the cubic feet's acceleration jumps.
    ends = np.concatenate([k.t_s[[0, -1]] for k in pattern.foot_knots])
    smooth = np.min(np.abs(t[:, None] - ends[None, :]), axis=1) > 2e-3
    np.testing.assert_allclose(WALK.joints.ddq[smooth], numeric[smooth], rtol=1e-4, atol=1e-3)


def test_summary_figures_are_those_of_the_trajectories() -> None:
    summary = WALK.summary
    assert summary.samples == WALK.joints.t.size == int(GAIT.duration_s * GAIT.rate_hz) + 1
    assert summary.max_joint_speed_deg_s["r_knee"] == pytest.approx(
        np.degrees(np.abs(WALK.joints.dq[:, 1]).max())
    )
    pose = WALK.pattern.pose
    right = np.hypot(*(pose.right_ankle_xz - pose.hip_xz).T)
    left = np.hypot(*(pose.left_ankle_xz - pose.hip_xz).T)
    assert summary.reach_margin_mm == pytest.approx(
        1e3 * (0.6 - max(right.max(), left.max())), abs=1e-9
    )
    assert 0.0 < summary.reach_margin_mm < 100.0
    assert summary.distance_m == pytest.approx((GAIT.steps - 1) * GAIT.step_length_m, abs=1e-9)
    # Knee flexion 0-90 deg: range use is the swept share of 90 deg.
    q = np.degrees(WALK.joints.q[:, 1])
    assert summary.range_use_pct["r_knee"] == pytest.approx(100 * (q.max() - q.min()) / 90.0)
    assert summary.as_dict()["max_joint_speed_deg_s"] == max(summary.max_joint_speed_deg_s.values())


def test_stick_points_put_the_feet_where_the_pattern_does() -> None:
    points = stick_points(ROBOT, WALK)
    toe, heel = sole_points(
        ROBOT, WALK.pattern.pose.left_ankle_xz, WALK.pattern.pose.left_foot_pitch
    )
    np.testing.assert_allclose(points["left_toe"], toe, atol=1e-9)
    np.testing.assert_allclose(points["left_heel"], heel, atol=1e-9)
    foot_length = np.hypot(*(points["right_toe"] - points["right_heel"]).T)
    np.testing.assert_allclose(foot_length, ROBOT.l_af + ROBOT.l_ab, atol=1e-12)


def test_a_flat_footed_stance_has_its_sole_on_the_ground() -> None:
    pattern = plan_pattern(ROBOT, GAIT)
    toe, heel = sole_points(
        ROBOT, pattern.pose.right_ankle_xz[:1], pattern.pose.right_foot_pitch[:1]
    )
    np.testing.assert_allclose([toe[0, 1], heel[0, 1]], 0.0, atol=1e-15)
    assert toe[0, 0] - heel[0, 0] == pytest.approx(ROBOT.l_af + ROBOT.l_ab)
