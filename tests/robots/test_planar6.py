"""planar6 kinematics against the thesis' closed forms, round trips and finite differences."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from biped.errors import JointLimitError, UnreachableError, ValidationError
from biped.robots.dh import dh_transform
from biped.robots.planar6 import (
    Planar6Params,
    Planar6Pose,
    check_joint_limits,
    forward_kinematics,
    inverse_kinematics,
    joint_accelerations,
    joint_velocities,
    leg_jacobian,
    thesis_angles,
)

ROBOT = Planar6Params.load()
ROBOT_THESIS_KNEE = dataclasses.replace(ROBOT, knee_sign=-1, lower=(-1.6,) * 6, upper=(1.6,) * 6)
# Legs of different links, so that a swap of the right and left leg's numbers shows.
ROBOT_UNEQUAL_LEGS = dataclasses.replace(ROBOT, l4=0.32, l5=0.28)


def random_pose(n: int, seed: int = 0) -> Planar6Pose:
    """Reachable poses: hip 0.55-0.62 m up, ankles within ±0.15 m ahead or behind."""
    rng = np.random.default_rng(seed)
    hip = np.column_stack([rng.uniform(-0.05, 0.05, n), rng.uniform(0.55, 0.62, n)])
    right = np.column_stack([rng.uniform(-0.15, 0.15, n), rng.uniform(0.1, 0.2, n)])
    left = np.column_stack([rng.uniform(-0.15, 0.15, n), rng.uniform(0.1, 0.2, n)])
    return Planar6Pose(
        hip,
        rng.uniform(-0.2, 0.2, n),
        right,
        rng.uniform(-0.4, 0.4, n),
        left,
        rng.uniform(-0.4, 0.4, n),
    )


def toe_of(robot: Planar6Params, ankle_xz: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    # The toe is l_af ahead of and l_an below the ankle in the foot, turned by the pitch.
    return ankle_xz + np.column_stack(
        [
            robot.l_af * np.cos(pitch) - robot.l_an * np.sin(pitch),
            -robot.l_af * np.sin(pitch) - robot.l_an * np.cos(pitch),
        ]
    )


def test_dh_transform_is_the_product_of_the_four_elementary_transforms() -> None:
    theta, d, a, alpha = 0.3, 0.2, 0.5, -0.7
    rot_z = np.eye(4)
    rot_z[:2, :2] = [[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]]
    trans_z, trans_x = np.eye(4), np.eye(4)
    trans_z[2, 3], trans_x[0, 3] = d, a
    rot_x = np.eye(4)
    rot_x[1:3, 1:3] = [[math.cos(alpha), -math.sin(alpha)], [math.sin(alpha), math.cos(alpha)]]
    np.testing.assert_allclose(
        dh_transform(theta, d, a, alpha), rot_z @ trans_z @ trans_x @ rot_x, atol=1e-15
    )


def test_forward_kinematics_matches_the_thesis_closed_forms_3_5_to_3_13() -> None:
    rng = np.random.default_rng(1)
    n = 50
    q = rng.uniform(-0.8, 0.8, (n, 6))
    theta1 = rng.uniform(-0.4, 0.4, n)
    x_a = rng.uniform(-1.0, 1.0, n)
    frames = forward_kinematics(ROBOT, q, theta1, np.column_stack([x_a, np.zeros(n)]))
    t1, t2, t3, t4, t5, t6, t7 = thesis_angles(ROBOT, q, theta1).T
    r = ROBOT
    a_r = r.alpha_r
    # eqs. (3.5)-(3.7)
    x01, z01 = x_a - r.l0 * np.cos(t1 + a_r), r.l0 * np.sin(t1 + a_r)
    x02 = x01 - r.l1 * np.cos(t1 + t2 + a_r)
    z02 = z01 + r.l1 * np.sin(t1 + t2 + a_r)
    x03 = x02 - r.l2 * np.cos(t1 + t2 + a_r - t3)
    z03 = z02 + r.l2 * np.sin(t1 + t2 + a_r - t3)
    # eqs. (3.8)-(3.13) with DD1 … DD12
    dd1, dd2 = x03 - x_a, -z03
    theta_a = t1 + t2 - t3 - t4 + a_r
    dd3 = -r.l6 * np.cos(theta_a) + dd1
    dd4 = -r.l6 * np.sin(theta_a) + dd2
    dd5, dd6 = r.l6 * np.cos(theta_a) + dd3, r.l6 * np.sin(theta_a) + dd4
    dd7, dd8 = r.l4 * np.cos(theta_a - t5) + dd5, r.l4 * np.sin(theta_a - t5) + dd6
    dd9 = r.l5 * np.cos(theta_a - t5 + t6) + dd7
    dd10 = r.l5 * np.sin(theta_a - t5 + t6) + dd8
    dd11 = r.l_an * np.cos(theta_a - t5 + t6 - t7) + dd9
    dd12 = r.l_an * np.sin(theta_a - t5 + t6 - t7) + dd10
    expected = {
        1: (x01, 0.0, z01),
        2: (x02, 0.0, z02),
        3: (x03, 0.0, z03),
        4: (x_a + dd3, 0.0, -dd4),
        5: (x_a + dd3, r.l3, -dd4),
        6: (x_a + dd5, r.l3, -dd6),
        7: (x_a + dd7, r.l3, -dd8),
        8: (x_a + dd9, r.l3, -dd10),
        9: (x_a + dd11, r.l3, -dd12),
    }
    for frame, (x, y, z) in expected.items():
        origin = frames.origin(frame)
        np.testing.assert_allclose(origin[:, 0], x, atol=1e-12, err_msg=f"x of frame {frame}")
        np.testing.assert_allclose(origin[:, 1], y, atol=1e-12, err_msg=f"y of frame {frame}")
        np.testing.assert_allclose(origin[:, 2], z, atol=1e-12, err_msg=f"z of frame {frame}")
    rotations = frames.transforms[:, :, :3, :3]
    np.testing.assert_allclose(
        rotations @ np.swapaxes(rotations, -1, -2),
        np.broadcast_to(np.eye(3), rotations.shape),
        atol=1e-12,
    )


def test_zero_angles_stand_straight_with_the_feet_flat() -> None:
    frames = forward_kinematics(ROBOT, np.zeros((1, 6)), 0.0, (ROBOT.l_af, 0.0))
    np.testing.assert_allclose(frames.origin(1)[0], [0.0, 0.0, ROBOT.l_an], atol=1e-15)
    np.testing.assert_allclose(
        frames.origin(3)[0], [0.0, 0.0, ROBOT.l_an + ROBOT.l1 + ROBOT.l2], atol=1e-15
    )
    np.testing.assert_allclose(frames.origin(8)[0], [0.0, ROBOT.l3, ROBOT.l_an], atol=1e-15)
    np.testing.assert_allclose(frames.origin(9)[0], [0.0, ROBOT.l3, 0.0], atol=1e-15)
    assert frames.trunk_pitch[0] == pytest.approx(0.0, abs=1e-15)
    assert frames.left_foot_pitch[0] == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize(
    "robot",
    [ROBOT, ROBOT_THESIS_KNEE, ROBOT_UNEQUAL_LEGS],
    ids=["knee forward", "knee behind", "unequal legs"],
)
def test_fk_of_ik_reproduces_hip_ankles_and_pitches(robot: Planar6Params) -> None:
    pose = random_pose(400)
    q = inverse_kinematics(robot, pose)
    frames = forward_kinematics(
        robot, q, pose.right_foot_pitch, toe_of(robot, pose.right_ankle_xz, pose.right_foot_pitch)
    )
    xz = [0, 2]
    np.testing.assert_allclose(frames.origin(1)[:, xz], pose.right_ankle_xz, atol=1e-9)
    np.testing.assert_allclose(frames.origin(3)[:, xz], pose.hip_xz, atol=1e-9)
    np.testing.assert_allclose(frames.origin(8)[:, xz], pose.left_ankle_xz, atol=1e-9)
    np.testing.assert_allclose(frames.trunk_pitch, pose.trunk_pitch, atol=1e-9)
    np.testing.assert_allclose(frames.left_foot_pitch, pose.left_foot_pitch, atol=1e-9)


def test_knee_sign_puts_the_knee_in_front_of_or_behind_the_hip_ankle_line() -> None:
    pose = random_pose(100, seed=3)
    for robot, side in ((ROBOT, 1.0), (ROBOT_THESIS_KNEE, -1.0)):
        q = inverse_kinematics(robot, pose)
        frames = forward_kinematics(
            robot,
            q,
            pose.right_foot_pitch,
            toe_of(robot, pose.right_ankle_xz, pose.right_foot_pitch),
        )
        ankle, knee, hip = (
            frames.origin(1)[:, [0, 2]],
            frames.origin(2)[:, [0, 2]],
            frames.origin(3)[:, [0, 2]],
        )
        line, to_knee = hip - ankle, knee - ankle
        # 2-D cross product line × to_knee is > 0 when the knee lies behind (-x of) the line.
        cross = line[:, 0] * to_knee[:, 1] - line[:, 1] * to_knee[:, 0]
        assert np.all(np.sign(cross) == -side)


def test_ik_equals_the_thesis_formulas_on_its_knee_branch() -> None:
    """(3.16), (3.21)-(3.23) for the right leg; (3.25)-(3.27) for the left leg as we read them."""
    pose = random_pose(300, seed=4)
    pose = dataclasses.replace(pose, trunk_pitch=np.zeros(300))
    q = inverse_kinematics(ROBOT_THESIS_KNEE, pose)
    l1, l2, l4, l5 = ROBOT.l1, ROBOT.l2, ROBOT.l4, ROBOT.l5
    (x01, z01), (x03, z03) = pose.right_ankle_xz.T, pose.hip_xz.T
    theta1 = pose.right_foot_pitch
    d_r = ((x03 - x01) ** 2 + (z03 - z01) ** 2 - l1**2 - l2**2) / (2 * l1 * l2)
    theta3 = np.arctan2(-np.sqrt(1 - d_r**2), d_r)  # (3.16)
    numerator = (z03 - z01) * (l2 * np.cos(theta3) + l1) - (x03 - x01) * l2 * np.sin(theta3)
    denominator = (z01 - z03) * l2 * np.sin(theta3) - (x03 - x01) * (l2 * np.cos(theta3) + l1)
    theta2p = np.pi / 2 - np.arctan2(numerator, denominator) + theta1  # (3.21)-(3.22)
    theta4 = theta1 - theta2p - theta3  # (3.23)
    np.testing.assert_allclose(q[:, :3], np.column_stack([theta2p, theta3, theta4]), atol=1e-12)
    # Left leg: θ8 is minus our left foot pitch, and the arctan term of (3.26) enters with a
    # minus sign; with those two readings (3.25)-(3.27) give our angles.
    (x08, z08) = pose.left_ankle_xz.T
    theta8 = -pose.left_foot_pitch
    d_l = ((x08 - x03) ** 2 + (z08 - z03) ** 2 - l4**2 - l5**2) / (2 * l4 * l5)
    theta6 = np.arctan2(-np.sqrt(1 - d_l**2), d_l)  # (3.25)
    num7 = (z08 - z03) * l4 * np.sin(theta6) + (x08 - x03) * (l4 * np.cos(theta6) + l5)
    den7 = (z03 - z08) * (l4 * np.cos(theta6) + l5) + (x08 - x03) * l4 * np.sin(theta6)
    theta7 = -np.arctan2(num7, den7) + theta8
    theta5 = theta6 - theta7 + theta8  # (3.27)
    np.testing.assert_allclose(q[:, 3:], np.column_stack([-theta5, theta6, -theta7]), atol=1e-12)


@pytest.mark.parametrize("leg", ["right", "left"])
def test_leg_jacobian_matches_finite_differences(leg: str) -> None:
    rng = np.random.default_rng(5)
    q_leg = rng.uniform([-0.8, 0.2, -0.6], [0.6, 1.4, 0.6], (40, 3))
    trunk = rng.uniform(-0.2, 0.2, 40)
    thigh, shank = (ROBOT.l2, ROBOT.l1) if leg == "right" else (ROBOT.l4, ROBOT.l5)

    def task(q: np.ndarray) -> np.ndarray:
        a1 = trunk + q[:, 0]
        a2 = a1 + q[:, 1]
        return np.column_stack(
            [
                -thigh * np.sin(a1) - shank * np.sin(a2),
                -thigh * np.cos(a1) - shank * np.cos(a2),
                a2 + q[:, 2],
            ]
        )

    step = 1e-6
    numeric = np.stack(
        [(task(q_leg + step * e) - task(q_leg - step * e)) / (2 * step) for e in np.eye(3)], axis=-1
    )
    np.testing.assert_allclose(leg_jacobian(ROBOT, leg, q_leg, trunk), numeric, atol=1e-6)


@pytest.mark.parametrize("robot", [ROBOT, ROBOT_UNEQUAL_LEGS], ids=["robot", "unequal legs"])
def test_joint_rates_match_finite_differences_of_the_ik(robot: Planar6Params) -> None:
    """q̇, q̈ of moving poses (pitching trunk too) against central differences of IK(pose(t))."""
    t = np.linspace(0.0, 2.0, 201)

    def pose_at(t: np.ndarray, nu: int) -> Planar6Pose:
        # A smooth pose: every coordinate a sinusoid; derivatives in closed form.
        def wave(amplitude: float, omega: float, phase: float, offset: float) -> np.ndarray:
            d = [np.sin, np.cos, lambda x: -np.sin(x)][nu](omega * t + phase)
            return (offset if nu == 0 else 0.0) + amplitude * omega**nu * d

        return Planar6Pose(
            np.column_stack([wave(0.05, 2.0, 0.1, 0.0), wave(0.02, 3.0, 0.2, 0.58)]),
            wave(0.1, 1.5, 0.3, 0.0),
            np.column_stack([wave(0.12, 2.5, 0.4, 0.0), wave(0.04, 2.0, 0.5, 0.14)]),
            wave(0.3, 2.0, 0.6, 0.0),
            np.column_stack([wave(0.12, 2.2, 0.7, 0.0), wave(0.04, 1.8, 0.8, 0.14)]),
            wave(0.3, 1.7, 0.9, 0.0),
        )

    q = inverse_kinematics(robot, pose_at(t, 0))
    dq = joint_velocities(robot, q, pose_at(t, 1), pose_at(t, 0).trunk_pitch)
    ddq = joint_accelerations(robot, q, dq, pose_at(t, 1), pose_at(t, 2), pose_at(t, 0).trunk_pitch)
    h = 1e-5
    plus, minus = (
        inverse_kinematics(robot, pose_at(t + h, 0)),
        inverse_kinematics(robot, pose_at(t - h, 0)),
    )
    np.testing.assert_allclose(dq, (plus - minus) / (2 * h), rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(ddq, (plus - 2 * q + minus) / h**2, rtol=1e-3, atol=1e-3)
    assert np.abs(dq).max() > 0.5  # the test moves every joint


def test_structured_leg_solve_equals_a_general_solve() -> None:
    pose, vel = random_pose(50, seed=6), random_pose(50, seed=7)
    q = inverse_kinematics(ROBOT, pose)
    dq = joint_velocities(ROBOT, q, vel, pose.trunk_pitch)
    jac = leg_jacobian(ROBOT, "right", q[:, [2, 1, 0]], pose.trunk_pitch)
    rhs = (
        np.column_stack([vel.right_ankle_xz - vel.hip_xz, vel.right_foot_pitch])
        - jac[:, :, 0] * vel.trunk_pitch[:, None]
    )
    np.testing.assert_allclose(
        dq[:, [2, 1, 0]], np.linalg.solve(jac, rhs[:, :, None])[:, :, 0], rtol=1e-12, atol=1e-12
    )


def test_unreachable_pose_names_time_and_distances() -> None:
    pose = random_pose(5)
    far = pose.left_ankle_xz.copy()
    far[3] = [0.0, -0.2]
    pose = dataclasses.replace(pose, left_ankle_xz=far)
    with pytest.raises(UnreachableError) as caught:
        inverse_kinematics(ROBOT, pose, t_s=np.arange(5) * 0.01)
    error = caught.value
    assert error.leg == "left"
    assert error.time_s == pytest.approx(0.03)
    assert error.required_m == pytest.approx(
        math.hypot(pose.hip_xz[3, 0], pose.hip_xz[3, 1] + 0.2), abs=1e-12
    )
    assert error.available_m == pytest.approx(0.6)
    assert "0.0300 s" in str(error) and "0.6000 m available" in str(error)


def test_joint_limit_error_names_joint_and_time() -> None:
    q = np.zeros((3, 6))
    q[2, 4] = -0.1  # left knee bent backwards: flexion below 0
    with pytest.raises(JointLimitError) as caught:
        check_joint_limits(ROBOT, q, [0.0, 0.5, 1.0])
    assert caught.value.joint == "l_knee" and caught.value.time_s == 1.0


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"geometry": {"l1": -0.3}}, "geometry.l1"),
        ({"geometry": {"knee_sign": 0}}, "geometry.knee_sign"),
        ({"geometry": {"l7": 0.3}}, "geometry.l7"),
        ({"geometry": {"l1": "long"}}, "geometry.l1"),
        ({"legs": {"l1": 0.3}}, "section"),
    ],
)
def test_bad_parameters_name_the_field(overrides: dict[str, dict[str, object]], field: str) -> None:
    with pytest.raises(ValidationError) as caught:
        Planar6Params.load(overrides)
    assert caught.value.field == field


def test_overrides_keep_units_and_record_their_origin() -> None:
    robot = Planar6Params.load(
        {"geometry": {"l1": 0.32, "l_af": {"value": 150, "unit": "mm"}}}, "test file"
    )
    assert robot.l1 == 0.32 and robot.l_af == pytest.approx(0.15)
    assert robot.sources["geometry.l1"] == "test file"
    assert "Table 4.1" in robot.sources["geometry.l2"]
    assert ROBOT.l0 == pytest.approx(math.hypot(0.1, 0.13), abs=1e-15)
    assert math.degrees(ROBOT.alpha_r) == pytest.approx(37.568592, abs=1e-6)


def test_a_fully_stretched_or_folded_leg_is_solved_without_rounding_trouble() -> None:
    # The hip-ankle line at exactly thigh + shank (0.6 m) in 181 directions: the rounded
    # distance may exceed the reach by an ulp and the knee's cosine pass 1, and each leg is
    # still straight. Folded to |thigh - shank| (the unequal left leg: 0.04 m) the knee is
    # at ±π.
    pitch = np.linspace(-0.9, 0.9, 181)
    n = pitch.size
    hip = np.tile([0.0, 0.6], (n, 1))
    line = np.column_stack([-np.sin(pitch), -np.cos(pitch)])
    flat = np.zeros(n)
    pose = Planar6Pose(hip, flat, hip + 0.6 * line, flat, hip + 0.04 * line, flat)
    q = inverse_kinematics(ROBOT_UNEQUAL_LEGS, pose)
    np.testing.assert_allclose(q[:, 1], 0.0, atol=1e-7)  # right knee straight
    np.testing.assert_allclose(np.abs(q[:, 4]), np.pi, atol=1e-7)  # left knee folded
    # The straight right leg's thigh pitch is the line's: hip angle = pitch (trunk upright).
    np.testing.assert_allclose(q[:, 2], pitch, atol=1e-7)
