"""The planar6 walking pattern against its constraints (4.13)-(4.26), seed 000."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.pattern import Planar6GaitParams, plan_pattern

ROBOT = Planar6Params.load()
GAIT = Planar6GaitParams.load(steps=6, rate_hz=200.0)
PATTERN = plan_pattern(ROBOT, GAIT)
EPS = 1e-9  # [s] to each side of a knot


def test_table_4_1_defaults_are_loaded_with_their_sources() -> None:
    assert (GAIT.step_length_m, GAIT.period_s, GAIT.hip_height_m) == (0.4, 1.0, 0.64)
    assert GAIT.double_support_s == pytest.approx(0.2) and GAIT.apex_time_s == pytest.approx(0.55)
    assert "Table 4.1" in GAIT.sources["gait.step_length"]
    assert GAIT.sources["gait.toe_off_angle"].startswith("assumed")


def test_every_foot_knot_constraint_holds() -> None:
    """eqs. (4.13)-(4.15) / (4.19)-(4.21) at each step's knots, to 1e-9."""
    r, g = ROBOT, GAIT
    tb, tf = g.toe_off_angle_rad, g.heel_strike_angle_rad
    assert len(PATTERN.foot_knots) == g.steps
    for knots in PATTERN.foot_knots:
        x, z, pitch = (PATTERN.splines[f"{knots.foot}_{c}"] for c in ("x", "z", "pitch"))
        t_k = (knots.step - 1) * g.period_s
        start, end = knots.x_m[0], knots.x_m[-1]
        times = t_k + np.array(
            [0.0, g.double_support_s, g.apex_time_s, g.period_s, g.period_s + g.double_support_s]
        )
        np.testing.assert_allclose(knots.t_s, times, atol=1e-12)
        expected_x = [
            start,
            start + r.l_an * math.sin(tb) + r.l_af * (1 - math.cos(tb)),
            start + g.apex_forward_ratio * (end - start) / 2,
            end - r.l_an * math.sin(tf) - r.l_ab * (1 - math.cos(tf)),
            end,
        ]
        expected_z = [
            r.l_an,
            r.l_af * math.sin(tb) + r.l_an * math.cos(tb),
            g.apex_height_m,
            r.l_ab * math.sin(tf) + r.l_an * math.cos(tf),
            r.l_an,
        ]
        np.testing.assert_allclose(x(times), expected_x, atol=1e-9)
        np.testing.assert_allclose(z(times), expected_z, atol=1e-9)
        np.testing.assert_allclose(pitch(times[[0, 1, 3, 4]]), [0.0, tb, -tf, 0.0], atol=1e-9)
        # (4.16)-(4.18): at rest at lift-off and once flat again
        for poly in (x, z, pitch):
            np.testing.assert_allclose(poly(times[[0, -1]], 1), 0.0, atol=1e-9)


def test_step_lengths_half_step_strides_and_closing_step() -> None:
    ds = GAIT.step_length_m
    moves = [(k.foot, k.x_m[0], k.x_m[-1]) for k in PATTERN.foot_knots]
    assert moves[0] == ("right", 0.0, ds)
    for k, (foot, start, end) in enumerate(moves[1:-1], start=2):
        assert foot == ("right" if k % 2 else "left")
        assert (start, end) == pytest.approx(((k - 2) * ds, k * ds), abs=1e-12)
    assert moves[-1][1:] == pytest.approx(((GAIT.steps - 2) * ds, (GAIT.steps - 1) * ds), abs=1e-12)


def test_feet_rest_flat_between_their_motions() -> None:
    pose, vel = PATTERN.pose, PATTERN.velocity
    for knots in PATTERN.foot_knots:
        other = "left" if knots.foot == "right" else "right"
        during = (PATTERN.t >= knots.t_s[1] + EPS) & (PATTERN.t <= knots.t_s[3] - EPS)
        ankle = pose.left_ankle_xz if other == "left" else pose.right_ankle_xz
        rate = vel.left_ankle_xz if other == "left" else vel.right_ankle_xz
        np.testing.assert_allclose(ankle[during, 1], ROBOT.l_an, atol=1e-12)
        np.testing.assert_allclose(rate[during], 0.0, atol=1e-12)


def test_hip_knots_and_periodicity() -> None:
    """eq. (4.25) at the knots of the middle steps and (4.26) slope/curvature periodicity."""
    g = GAIT
    ds, tc, td = g.step_length_m, g.period_s, g.double_support_s
    x_sd, x_ed = g.x_sd_ratio * ds, g.x_ed_ratio * ds
    hip = PATTERN.splines["hip_x"]
    for k in range(2, g.steps):
        t_k = (k - 1) * tc
        stance_before, stance = (k - 2) * ds, (k - 1) * ds
        assert hip(t_k) == pytest.approx(stance_before + x_ed, abs=1e-9)
        assert hip(t_k + td) == pytest.approx(stance - x_sd, abs=1e-9)
        assert hip(t_k + tc) == pytest.approx(stance + x_ed, abs=1e-9)
        for nu in (1, 2):
            assert hip(t_k + EPS, nu) == pytest.approx(float(hip(t_k + tc - EPS, nu)), abs=1e-6)
    np.testing.assert_allclose(PATTERN.hip_knot_x_m, hip(PATTERN.hip_knot_t_s), atol=1e-9)
    np.testing.assert_allclose(PATTERN.pose.hip_xz[:, 1], g.hip_height_m, atol=0.0)
    np.testing.assert_allclose(PATTERN.pose.trunk_pitch, 0.0, atol=0.0)


def _jumps(poly: object, times: np.ndarray, nu: int) -> np.ndarray:
    return np.abs(poly(times + EPS, nu) - poly(times - EPS, nu))  # type: ignore[operator]


def test_position_velocity_acceleration_are_continuous_at_every_knot() -> None:
    hip = PATTERN.splines["hip_x"]
    hip_times = PATTERN.hip_knot_t_s[1:-1]
    # Derivative nu changes by at most |nu+1-th derivative| * 2 EPS across a smooth point.
    for nu, tolerance in ((0, 1e-8), (1, 1e-7), (2, 1e-5)):
        assert _jumps(hip, hip_times, nu).max() < tolerance
    for knots in PATTERN.foot_knots:
        interior = knots.t_s[1:-1]
        for coordinate in ("x", "z", "pitch"):
            poly = PATTERN.splines[f"{knots.foot}_{coordinate}"]
            times = interior if coordinate != "pitch" else knots.t_s[[1, 3]]
            for nu, tolerance in ((0, 1e-8), (1, 1e-7), (2, 1e-5)):
                assert _jumps(poly, times, nu).max() < tolerance, (knots.step, coordinate, nu)
            # Lift-off and touchdown: position and velocity continuous.
            ends = knots.t_s[[0, -1]]
            for nu in (0, 1):
                assert _jumps(poly, ends, nu).max() < 1e-7


def test_cubic_feet_jump_in_acceleration_at_touchdown_and_quintic_feet_do_not() -> None:
    quintic = plan_pattern(ROBOT, GAIT.with_options(foot_spline="quintic"))
    cubic_jump = quintic_jump = 0.0
    for knots in PATTERN.foot_knots:
        ends = knots.t_s[[0, -1]]
        for coordinate in ("x", "z", "pitch"):
            name = f"{knots.foot}_{coordinate}"
            cubic_jump = max(cubic_jump, float(_jumps(PATTERN.splines[name], ends, 2).max()))
            quintic_jump = max(quintic_jump, float(_jumps(quintic.splines[name], ends, 2).max()))
    assert cubic_jump > 0.5  # [m/s²] or [rad/s²]: the thesis' spline is only C¹ there
    assert quintic_jump < 1e-5


def test_walk_starts_and_ends_at_rest_with_feet_together() -> None:
    pose, vel, acc = PATTERN.pose, PATTERN.velocity, PATTERN.acceleration
    for sample in (0, -1):
        assert pose.right_ankle_xz[sample, 0] == pytest.approx(
            pose.left_ankle_xz[sample, 0], abs=1e-12
        )
        assert pose.hip_xz[sample, 0] == pytest.approx(pose.right_ankle_xz[sample, 0], abs=1e-12)
        for rates in (vel, acc):
            assert rates.hip_xz[sample, 0] == pytest.approx(0.0, abs=1e-9)
    assert PATTERN.t[-1] == pytest.approx(GAIT.duration_s, abs=1e-12)
    assert pose.hip_xz[-1, 0] == pytest.approx((GAIT.steps - 1) * GAIT.step_length_m, abs=1e-9)


def test_odd_and_even_steps_mirror_each_other() -> None:
    """In the periodic middle the left foot does at t + T_c, D_s on, what the right did at t."""
    walk = plan_walk(ROBOT, GAIT)
    per_step = round(GAIT.period_s * GAIT.rate_hz)
    t = PATTERN.t
    window = np.flatnonzero(
        (t >= 2.0 - EPS) & (t <= 3.0 + GAIT.double_support_s + EPS)
    )  # step 3, right
    later = window + per_step
    pose = PATTERN.pose
    np.testing.assert_allclose(
        pose.left_ankle_xz[later],
        pose.right_ankle_xz[window] + [GAIT.step_length_m, 0.0],
        atol=1e-9,
    )
    np.testing.assert_allclose(
        pose.left_foot_pitch[later], pose.right_foot_pitch[window], atol=1e-9
    )
    np.testing.assert_allclose(
        pose.hip_xz[later], pose.hip_xz[window] + [GAIT.step_length_m, 0.0], atol=1e-9
    )
    q = walk.joints.q
    # r_ankle, r_knee, r_hip ↔ l_ankle, l_knee, l_hip
    np.testing.assert_allclose(q[later][:, [5, 4, 3]], q[window][:, [0, 1, 2]], atol=1e-9)


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"double_support_ratio": 0.6}, "double_support_ratio (T_d/T_c)"),
        ({"apex_time_ratio": 1.0}, "apex_time_ratio (T_m/T_c)"),
        ({"toe_off_angle_rad": 0.0}, "toe_off_angle (θ_b)"),
        ({"toe_off_angle_rad": math.radians(90.0)}, "toe_off_angle (θ_b)"),
        ({"heel_strike_angle_rad": -0.1}, "heel_strike_angle (θ_f)"),
        ({"period_s": 0.0}, "period"),
        ({"rate_hz": -100.0}, "rate"),
        ({"steps": 1}, "steps"),
        ({"step_length_m": float("nan")}, "step_length"),
        ({"x_sd_ratio": 1.2}, "x_sd_ratio (/D_s)"),
        ({"foot_spline": "linear"}, "foot_spline"),
    ],
)
def test_inconsistent_gait_parameters_name_the_parameter(
    options: dict[str, object], field: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        GAIT.with_options(**options)
    assert caught.value.field == field
    assert "must be" in str(caught.value)


def test_a_step_too_long_names_the_longest_that_fits() -> None:
    with pytest.raises(ValidationError) as caught:
        plan_walk(ROBOT, GAIT.with_options(step_length_m=0.8))
    assert caught.value.field == "step_length"
    longest = float(str(caught.value).split("at most ")[1].split(" m")[0])
    plan_walk(ROBOT, GAIT.with_options(step_length_m=longest, rate_hz=200.0))  # fits
    with pytest.raises(ValidationError):
        plan_walk(ROBOT, GAIT.with_options(step_length_m=longest + 2e-3))
