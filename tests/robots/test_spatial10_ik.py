"""spatial10 solid-geometry IK (seed 001, §4.1) and joint rates, against FK and Table 4.1."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from biped.errors import UnreachableError, ValidationError
from biped.robots import spatial10
from biped.robots.spatial10 import Spatial10Params

DEG = math.pi / 180.0
R_ANKLE = np.array([0.0, -0.1, 0.0])
STEP_S = 2.0  # one step: double support, left swing 0.4-1.6 s, double support


@pytest.fixture(scope="module")
def params() -> Spatial10Params:
    return Spatial10Params.load()


def _walk(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pelvis and left ankle (positions [m], velocities [m/s]) over one step.

    The pelvis moves forward 0.2 m past the right ankle, sways 6 cm to the right and bobs by
    1 cm; the left ankle swings along the 0.1 m arc of eq. (4.30), timed by a smoothstep.
    """
    w = math.pi / STEP_S
    pelvis = np.column_stack(
        [-0.1 + 0.1 * t, -0.06 * np.sin(w * t), 0.49 + 0.01 * np.cos(2 * w * t)]
    )
    pelvis_v = np.column_stack(
        [np.full_like(t, 0.1), -0.06 * w * np.cos(w * t), -0.02 * w * np.sin(2 * w * t)]
    )
    start, end = 0.4, 1.6
    tau = np.clip((t - start) / (end - start), 0.0, 1.0)
    swinging = (t > start) & (t < end)
    psi = math.pi * tau**2 * (3 - 2 * tau)
    dpsi = np.where(swinging, math.pi * 6 * tau * (1 - tau) / (end - start), 0.0)
    # eq. (4.30) in Σa: x² + z² = 0.01, y = l3.
    l_ankle = R_ANKLE + np.column_stack(
        [-0.1 * np.cos(psi), np.full_like(t, 0.2), 0.1 * np.sin(psi)]
    )
    l_ankle_v = np.column_stack(
        [0.1 * np.sin(psi) * dpsi, np.zeros_like(t), 0.1 * np.cos(psi) * dpsi]
    )
    return pelvis, pelvis_v, l_ankle, l_ankle_v


def test_standing_posture_matches_table_4_1(params: Spatial10Params) -> None:
    pelvis = (0.0, 0.0, params.z_cd_m)
    l_ankle = (0.0, params.l3_m / 2, 0.0)
    q_deg = spatial10.inverse_kinematics(params, [0.0], pelvis, R_ANKLE, l_ankle)[0] / DEG
    for column in (0, 4, 6, 9):  # θ1 = θ5 = θ7 = θ10
        assert abs(q_deg[column] - 26.75) < 0.05
    for column in (2, 7):  # θ3 = θ8
        assert abs(q_deg[column] - 53.5) < 0.05
    for column in (1, 3, 5, 8):  # θ2 = θ4 = θ6 = θ9
        assert abs(q_deg[column]) < 1e-12
    np.testing.assert_allclose(q_deg, np.array(params.initial_q_rad) / DEG, atol=0.05)
    # The closed form: cos θ1 = z_cd / (2 l1) and θ3 = 2 θ1.
    assert q_deg[0] == pytest.approx(math.degrees(math.acos(0.5 / 0.56)), abs=1e-10)
    assert q_deg[2] == pytest.approx(2 * q_deg[0], abs=1e-10)


def test_round_trip_over_a_walking_step(params: Spatial10Params) -> None:
    t = np.linspace(0.0, STEP_S, 2001)
    pelvis, _, l_ankle, _ = _walk(t)
    q = spatial10.inverse_kinematics(params, t, pelvis, R_ANKLE, l_ankle)
    pose = spatial10.forward_kinematics(params, q, R_ANKLE)
    assert np.abs(pose.pelvis_m - pelvis).max() < 1e-9
    assert np.abs(pose.l_ankle_m - l_ankle).max() < 1e-9
    identity = np.broadcast_to(np.eye(3), (t.size, 3, 3))
    assert np.abs(pose.rotation_world_pelvis - identity).max() < 1e-9
    assert np.abs(pose.rotation_world_l_foot - identity).max() < 1e-9
    # (4.1)-(4.2) hold by construction, and the walk stays inside the assumed joint ranges.
    np.testing.assert_allclose(q[:, 3], -q[:, 1], atol=0.0)
    np.testing.assert_allclose(q[:, 2], q[:, 0] + q[:, 4], atol=1e-15)
    np.testing.assert_allclose(q[:, 7], q[:, 6] + q[:, 9], atol=1e-15)
    spatial10.check_joint_limits(params, q, t)


def test_phase_forms_agree_with_the_printed_equations(params: Spatial10Params) -> None:
    t = np.linspace(0.0, STEP_S, 401)
    pelvis, _, l_ankle, _ = _walk(t)
    l1 = l2 = l4 = l5 = 0.28
    l3 = 0.2
    # Single support on the right, eqs. (4.3)-(4.11) with Σa at the right ankle.
    xca, yca, zca = (pelvis - R_ANKLE).T
    right = spatial10.support_leg_ik(params, "right", pelvis - R_ANKLE, t)
    h = np.sqrt(l3**2 / 4 + (xca**2 + yca**2 + zca**2) - l3 * yca)  # (4.6)-(4.7)
    theta3 = np.pi - np.arccos((l1**2 + l2**2 - h**2) / (2 * l1 * l2))  # (4.8)-(4.9)
    theta1 = np.arcsin(xca / h) + np.arccos((h**2 + l1**2 - l2**2) / (2 * h * l1))  # (4.11)
    np.testing.assert_allclose(right[:, 2], theta3, atol=1e-12)
    np.testing.assert_allclose(right[:, 0], theta1, atol=1e-12)
    # (4.10) read with |OD| = sqrt(h² - x_ca²) in place of h.
    theta2 = np.arcsin((yca - l3 / 2) / np.sqrt(h**2 - xca**2))
    np.testing.assert_allclose(right[:, 1], theta2, atol=1e-12)
    # The swinging left leg, eqs. (4.12)-(4.15) in Σh.
    xeh, yeh, zeh = (l_ankle - pelvis).T
    left = spatial10.swing_leg_ik(params, "left", l_ankle - pelvis, t)
    r = np.sqrt(xeh**2 + (yeh - l3 / 2) ** 2 + zeh**2)  # (4.12)
    theta6 = -np.arcsin((yeh - l3 / 2) / np.sqrt(r**2 - xeh**2))  # (4.13), |OD| for r'
    theta7 = np.arcsin(xeh / r) + np.arccos((r**2 + l4**2 - l5**2) / (2 * r * l4))  # (4.14)
    theta8 = np.pi - np.arccos((l5**2 + l4**2 - r**2) / (2 * l5 * l4))  # (4.15)
    np.testing.assert_allclose(left[:, :3], np.column_stack([theta6, theta7, theta8]), atol=1e-12)
    # Double support, the left leg from Σf, eqs. (4.16)-(4.29), gives the same angles.
    xcf, ycf, zcf = (pelvis - l_ankle).T
    left_support = spatial10.support_leg_ik(params, "left", pelvis - l_ankle, t)
    np.testing.assert_allclose(left_support, left, atol=1e-12)
    h1 = np.sqrt(l3**2 / 4 + (xcf**2 + ycf**2 + zcf**2) - l3 * np.abs(ycf))  # (4.25)
    theta10 = np.arccos((h1**2 + l5**2 - l4**2) / (2 * h1 * l5)) + np.arcsin(xcf / h1)  # (4.29)
    np.testing.assert_allclose(left_support[:, 4], theta10, atol=1e-12)
    # (4.28) with the sign of (4.1) and (4.13): θ9 = -θ6.
    theta9 = -np.arcsin((ycf + l3 / 2) / np.sqrt(h1**2 - xcf**2))
    np.testing.assert_allclose(left_support[:, 3], theta9, atol=1e-12)


def test_printed_roll_equation_would_break_the_round_trip(params: Spatial10Params) -> None:
    """Why (4.10) is read with |OD|: arcsin(dy / h) misplaces the pelvis once x_ca != 0."""
    pelvis_from_ankle = np.array([[0.15, 0.0, 0.45]])
    q = np.array(params.initial_q_rad)[None, :].copy()
    q[:, :5] = spatial10.support_leg_ik(params, "right", pelvis_from_ankle, [0.0])
    h = float(np.linalg.norm(pelvis_from_ankle[0] - (0.0, 0.1, 0.0)))
    printed = q.copy()
    printed[0, 1] = math.asin(-0.1 / h)
    printed[0, 3] = -printed[0, 1]
    exact_pelvis = spatial10.forward_kinematics(params, q).pelvis_m[0]
    printed_pelvis = spatial10.forward_kinematics(params, printed).pelvis_m[0]
    np.testing.assert_allclose(exact_pelvis, pelvis_from_ankle[0], atol=1e-15)
    assert np.linalg.norm(printed_pelvis - pelvis_from_ankle[0]) > 1e-3


def test_joint_rates_match_finite_differences(params: Spatial10Params) -> None:
    t = np.linspace(0.05, STEP_S - 0.05, 391)
    pelvis, pelvis_v, l_ankle, l_ankle_v = _walk(t)
    q = spatial10.inverse_kinematics(params, t, pelvis, R_ANKLE, l_ankle)
    dq = spatial10.joint_velocities(params, t, q, pelvis_v, (0.0, 0.0, 0.0), l_ankle_v)
    delta_s = 1e-6
    after = spatial10.inverse_kinematics(params, t + delta_s, *_ik_inputs(t + delta_s))
    before = spatial10.inverse_kinematics(params, t - delta_s, *_ik_inputs(t - delta_s))
    central = (after - before) / (2 * delta_s)
    assert np.abs(central).max() > 0.1  # the walk moves every leg joint
    np.testing.assert_allclose(dq, central, rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(q, spatial10.inverse_kinematics(params, t, *_ik_inputs(t)), atol=0.0)


def _ik_inputs(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    pelvis, _, l_ankle, _ = _walk(t)
    return pelvis, np.broadcast_to(R_ANKLE, pelvis.shape), l_ankle


def test_unreachable_pelvis_names_time_and_distances(params: Spatial10Params) -> None:
    t = np.array([0.0, 0.1, 0.2, 0.3])
    pelvis = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, 0.55], [0.0, 0.0, 0.6], [0.0, 0.0, 0.7]])
    with pytest.raises(UnreachableError) as raised:
        spatial10.inverse_kinematics(params, t, pelvis, R_ANKLE, (0.0, 0.1, 0.0))
    error = raised.value
    assert (error.time_s, error.leg) == (0.2, "right")
    assert error.required_m == pytest.approx(0.6, abs=1e-15)
    assert error.available_m == pytest.approx(0.56, abs=1e-15)
    # A swing ankle too far ahead of the pelvis: the left leg.
    with pytest.raises(UnreachableError) as raised:
        spatial10.swing_leg_ik(params, "left", [[0.4, 0.1, -0.45]], [1.5])
    assert (raised.value.time_s, raised.value.leg) == (1.5, "left")
    assert raised.value.required_m == pytest.approx(math.hypot(0.4, 0.45), abs=1e-15)


def test_straight_knee_has_no_joint_rate(params: Spatial10Params) -> None:
    t = np.array([0.0])
    pelvis = (0.0, 0.0, 0.56)
    q = spatial10.inverse_kinematics(params, t, pelvis, R_ANKLE, (0.0, 0.1, 0.0))
    assert q[0, 2] == pytest.approx(0.0, abs=1e-7)
    with pytest.raises(UnreachableError) as raised:
        spatial10.joint_velocities(params, t, q, (0.0, 0.0, -0.1), (0, 0, 0), (0, 0, 0))
    assert raised.value.available_m == pytest.approx(0.56, abs=1e-15)
    assert raised.value.required_m == pytest.approx(0.56, abs=1e-12)  # l1 + l2: straight


def test_bad_shapes_are_rejected(params: Spatial10Params) -> None:
    with pytest.raises(ValidationError):
        spatial10.inverse_kinematics(params, [0.0, 1.0], np.zeros((3, 3)), R_ANKLE, R_ANKLE)
    with pytest.raises(ValidationError):
        spatial10.inverse_kinematics(params, [[0.0]], (0, 0, 0.5), R_ANKLE, R_ANKLE)
    with pytest.raises(ValidationError):
        spatial10.joint_velocities(params, [0.0], np.zeros((1, 9)), R_ANKLE, R_ANKLE, R_ANKLE)
    with pytest.raises(ValidationError):
        spatial10.support_leg_ik(params, "middle", (0.0, 0.0, 0.5), [0.0])  # type: ignore[arg-type]


@settings(max_examples=200, deadline=None)
@given(
    pelvis=st.tuples(st.floats(-0.2, 0.2), st.floats(-0.15, 0.15), st.floats(0.3, 0.53)),
    r_ankle=st.tuples(st.floats(-0.15, 0.15), st.floats(-0.15, -0.05), st.floats(0.0, 0.1)),
    l_ankle=st.tuples(st.floats(-0.15, 0.15), st.floats(0.05, 0.15), st.floats(0.0, 0.1)),
)
def test_round_trip_for_reachable_poses(
    pelvis: tuple[float, float, float],
    r_ankle: tuple[float, float, float],
    l_ankle: tuple[float, float, float],
) -> None:
    params = Spatial10Params.load()
    try:
        q = spatial10.inverse_kinematics(params, [0.0], pelvis, r_ankle, l_ankle)
    except UnreachableError as error:
        assert error.required_m > error.available_m
        return
    pose = spatial10.forward_kinematics(params, q, r_ankle)
    np.testing.assert_allclose(pose.pelvis_m[0], pelvis, atol=1e-9)
    np.testing.assert_allclose(pose.l_ankle_m[0], l_ankle, atol=1e-9)


def test_a_fully_stretched_leg_points_along_the_hip_ankle_line() -> None:
    # Unequal links (0.30 m shank, 0.25 m thigh): at h = l1 + l2 the cosines of the triangle
    # round past ±1 in most directions, and the leg is still straight, pointing at the hip.
    params = Spatial10Params.load({"geometry": {"l1": 0.30, "l2": 0.25}})
    rng = np.random.default_rng(0)
    d = rng.normal(size=(400, 3))
    d[:, 2] = np.abs(d[:, 2]) + 0.5
    d *= 0.55 / np.linalg.norm(d, axis=1)[:, None]
    hip_offset = np.array([0.0, -0.1, 0.0])  # the right hip, l3 / 2 to the right
    pelvis = d - hip_offset
    d = pelvis + hip_offset  # the hip-ankle vector as the IK sees it
    reach = np.sqrt(np.sum(d * d, axis=1)) <= 0.55  # the ones that round to full reach
    pelvis, d = pelvis[reach], d[reach]
    assert len(d) > 300
    q = spatial10.support_leg_ik(params, "right", pelvis, np.zeros(len(d)))
    np.testing.assert_allclose(q[:, 2], 0.0, atol=1e-7)  # θ3: knee straight
    np.testing.assert_allclose(q[:, 1], np.arctan2(d[:, 1], d[:, 2]), atol=1e-12)  # roll
    np.testing.assert_allclose(  # pitch: the hip-ankle line's angle from the leg plane's z
        q[:, 0], np.arctan2(d[:, 0], np.hypot(d[:, 1], d[:, 2])), atol=1e-7
    )


def test_joint_rates_vanish_when_everything_moves_together(params: Spatial10Params) -> None:
    # The legs' rates depend on the ankles' velocities relative to the pelvis only.
    t = np.linspace(0.05, STEP_S - 0.05, 7)
    q = spatial10.inverse_kinematics(params, t, *_ik_inputs(t))
    velocity = np.array([0.3, -0.2, 0.1])
    dq = spatial10.joint_velocities(params, t, q, velocity, velocity, velocity)
    np.testing.assert_allclose(dq, 0.0, atol=1e-12)
