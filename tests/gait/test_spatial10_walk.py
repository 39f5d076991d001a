"""The spatial10 walk end to end: ZMP consistency, FK(IK), feet, steady ZMP error, brisk walk."""

from __future__ import annotations

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.robots import spatial10
from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk

ROBOT = spatial10.Spatial10Params.load()
# Table 4.1's walk, shortened to 4 steps to keep the test fast (every step is alike).
GAIT = Spatial10GaitParams.load(steps=4)
WALK = plan_walk(ROBOT, GAIT)


def test_defaults_are_section_4_3_with_sources() -> None:
    default = Spatial10GaitParams.load()
    assert (default.steps, default.step_length_m, default.step_period_s) == (10, 0.2, 10.0)
    assert (default.double_support_s, default.n_preview, default.dt_s) == (5.0, 1200, 1e-3)
    assert "section 4.3" in default.sources["gait.step_period"]
    assert default.sources["gait.dt"].startswith("assumed")


def test_zmp_recomputed_from_the_com_equals_the_controller_output() -> None:
    """eqs. (2.44)-(2.45): p = c - (z_c / g) c̈ on the generated COM."""
    com = WALK.com
    recomputed = com.com - (ROBOT.z_cd_m / GAIT.g) * com.com_acceleration
    np.testing.assert_allclose(recomputed, com.zmp, rtol=0.0, atol=1e-12)
    # and the COM acceleration is the derivative of the COM velocity (jerk input, ZOH)
    np.testing.assert_allclose(
        np.diff(com.com_velocity, axis=0) / GAIT.dt_s,
        0.5 * (com.com_acceleration[1:] + com.com_acceleration[:-1]),
        atol=1e-9,
    )


def test_fk_of_ik_puts_pelvis_and_left_ankle_where_the_pattern_does() -> None:
    pose = spatial10.forward_kinematics(ROBOT, WALK.joints.q, WALK.r_ankle_m)
    np.testing.assert_allclose(pose.pelvis_m, WALK.pelvis_m, atol=1e-9)
    np.testing.assert_allclose(pose.l_ankle_m, WALK.l_ankle_m, atol=1e-9)
    np.testing.assert_allclose(
        pose.rotation_world_pelvis,
        np.broadcast_to(np.eye(3), pose.rotation_world_pelvis.shape),
        atol=1e-9,
    )


def test_feet_stand_on_their_footprints_and_swing_between_them() -> None:
    plan, reference = WALK.footsteps, WALK.reference
    index = reference.phase_index()
    t = reference.t
    for number, phase in enumerate(reference.phases):
        chosen = index == number
        for footprint in phase.feet:
            ankle = WALK.l_ankle_m if plan.foot[footprint] == "left" else WALK.r_ankle_m
            expected = [plan.x_m[footprint], plan.y_m[footprint], 0.0]
            np.testing.assert_allclose(
                ankle[chosen], np.broadcast_to(expected, ankle[chosen].shape), atol=1e-12
            )
    # During each single support the other ankle rises to the swing height at mid-swing.
    for phase in reference.phases:
        if len(phase.feet) == 1 and 1 <= phase.feet[0] < plan.count - 1:
            middle = np.argmin(np.abs(t - 0.5 * (phase.start_s + phase.end_s)))
            swing_foot = plan.foot[phase.feet[0] - 1]
            ankle = WALK.l_ankle_m if swing_foot == "left" else WALK.r_ankle_m
            assert ankle[middle, 2] == pytest.approx(GAIT.swing_height_m, abs=1e-6)


def test_joint_rates_match_the_derivative_of_the_angles() -> None:
    dq, q, dt = WALK.joints.dq, WALK.joints.q, GAIT.dt_s
    central = (q[2:] - q[:-2]) / (2 * dt)
    # The thesis' arc lifts off with a finite vertical speed: skip the samples at the kinks.
    kinks = np.abs(np.diff(dq, axis=0)).max(axis=1) > 1e-3
    smooth = ~(kinks[1:] | kinks[:-1])
    np.testing.assert_allclose(dq[1:-1][smooth], central[smooth], rtol=1e-4, atol=1e-6)


def test_steady_state_zmp_error_is_below_1_mm_with_1_6_s_of_preview() -> None:
    walk = plan_walk(ROBOT, GAIT.with_options(n_preview=1600))
    error = np.abs(walk.com.zmp_error).max(axis=1)
    t = walk.reference.t
    corners = np.union1d(walk.reference.corner_times_s(0), walk.reference.corner_times_s(1))
    # Steady state: more than 2 s from every corner of the reference, both ways (the preview
    # moves the ZMP off a constant reference 1.6 s before a ramp begins).
    steady = np.min(np.abs(t[:, None] - corners[None, :]), axis=1) > 2.0
    assert steady.sum() > 0.15 * t.size
    assert error[steady].max() < 1e-3
    assert walk.summary.max_zmp_error_m == pytest.approx(float(error.max()))
    assert walk.summary.min_stability_margin_m > 0.05


def test_summary_is_that_of_the_trajectories() -> None:
    summary = WALK.summary
    assert summary.samples == WALK.joints.t.size
    assert summary.distance_m == pytest.approx((GAIT.steps - 1) * GAIT.step_length_m, abs=1e-6)
    assert summary.min_stability_margin_m == pytest.approx(float(WALK.stability_margin_m.min()))
    knee = spatial10.JOINTS.index("r_knee")
    assert summary.max_deg["r_knee"] == pytest.approx(np.degrees(WALK.joints.q[:, knee].max()))


@pytest.mark.parametrize("profile", ["arc", "arc_quintic", "quintic"])
def test_a_brisk_walk_of_20_steps_under_1_s_each_works(profile: str) -> None:
    brisk = GAIT.with_options(
        steps=20, step_period_s=0.8, double_support_s=0.2, swing_profile=profile
    )
    walk = plan_walk(ROBOT, brisk)
    assert walk.summary.distance_m == pytest.approx(19 * 0.2, abs=1e-3)
    assert walk.summary.min_stability_margin_m > 0.0
    assert walk.summary.max_zmp_error_m < 0.09  # the foot is 0.24 x 0.18 m


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"steps": 1}, "steps"),
        ({"step_period_s": 0.0}, "step_period_s"),
        ({"dt_s": -1e-3}, "dt_s"),
        ({"double_support_s": 10.0}, "double_support_s"),
        ({"n_preview": -1}, "n_preview"),
        ({"swing_profile": "jump"}, "swing_profile"),
        ({"g": 0.0}, "g"),
    ],
)
def test_bad_gait_parameters_name_the_field(options: dict[str, object], field: str) -> None:
    with pytest.raises(ValidationError) as caught:
        GAIT.with_options(**options)
    assert caught.value.field == field


def test_bad_weights_and_heights_are_refused_downstream() -> None:
    with pytest.raises(ValidationError):
        plan_walk(ROBOT, GAIT.with_options(q_e=0.0))
    with pytest.raises(ValidationError):
        plan_walk(ROBOT, GAIT.with_options(r=-1.0))


def test_the_ankles_and_margins_equal_the_whole_walk_evaluation() -> None:
    # Planning evaluates each swing over its own window (linear in the walk's length); the
    # oracle is the earlier rule, every swing evaluated from lift-off to the walk's end and
    # later swings written over it, and one mask per phase for the margin: the same numbers,
    # to the last bit.
    from biped.gait.footsteps import signed_distance_to_polygon
    from biped.gait.swing import swing_trajectory
    from biped.gait.zmp import stability_margin
    from biped.robots.spatial10 import gait as module

    walk = plan_walk(spatial10.Spatial10Params.load(), Spatial10GaitParams.load(steps=5))
    plan, reference, gait = walk.footsteps, walk.reference, walk.gait
    ankles = module._ankles(plan, reference, gait)
    t = reference.t
    for foot in ("right", "left"):
        first = plan.foot.index(foot)
        expected = np.tile([plan.x_m[first], plan.y_m[first], 0.0], (t.shape[0], 1))
        for phase in reference.phases:
            if len(phase.feet) != 1 or not 0 < phase.feet[0] < plan.count - 1:
                continue
            lift, land = phase.feet[0] - 1, phase.feet[0] + 1
            if plan.foot[lift] != foot:
                continue
            during = t >= phase.start_s - 1e-9 * reference.dt_s
            swing = swing_trajectory(
                t[during],
                [plan.x_m[lift], plan.y_m[lift], 0.0],
                [plan.x_m[land], plan.y_m[land], 0.0],
                phase.start_s,
                phase.end_s,
                gait.swing_profile,
                gait.swing_height_m,
            )
            expected[during] = swing.position_m
        assert np.array_equal(ankles[foot][0], expected)
    zmp = walk.com.zmp
    index = reference.phase_index()
    margin = np.empty(t.shape[0])
    for number, phase in enumerate(reference.phases):
        chosen = index == number
        margin[chosen] = signed_distance_to_polygon(zmp[chosen], plan.support_polygon(phase.feet))
    assert np.array_equal(stability_margin(plan, reference, zmp), margin)
