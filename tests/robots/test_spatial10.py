"""spatial10 parameters, joint map, forward kinematics and COM (seed 001, §2.1, Table 4.1)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from biped.errors import JointLimitError, ValidationError
from biped.robots import spatial10
from biped.robots.spatial10 import JOINTS, Spatial10Params

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def params() -> Spatial10Params:
    return Spatial10Params.load()


def _upright_q(rng: np.random.Generator, n: int) -> np.ndarray:
    """Random angles that keep the trunk upright and the feet flat, (4.1)-(4.2)."""
    q = np.empty((n, 10))
    q[:, 0] = rng.uniform(-0.3, 0.7, n)  # θ1
    q[:, 1] = rng.uniform(-0.3, 0.3, n)  # θ2
    q[:, 2] = rng.uniform(0.2, 1.5, n)  # θ3
    q[:, 3] = -q[:, 1]  # θ4 = -θ2
    q[:, 4] = q[:, 2] - q[:, 0]  # θ5 = θ3 - θ1
    q[:, 5] = rng.uniform(-0.3, 0.3, n)  # θ6
    q[:, 6] = rng.uniform(-0.3, 0.7, n)  # θ7
    q[:, 7] = rng.uniform(0.2, 1.5, n)  # θ8
    q[:, 8] = -q[:, 5]  # θ9 = -θ6
    q[:, 9] = q[:, 7] - q[:, 6]  # θ10 = θ8 - θ7
    return q


def test_table_4_1_values_load_in_si(params: Spatial10Params) -> None:
    assert (params.l1_m, params.l2_m, params.l3_m, params.l4_m, params.l5_m) == (
        0.28,
        0.28,
        0.2,
        0.28,
        0.28,
    )
    assert (params.foot_width_m, params.foot_length_m, params.z_cd_m) == (0.18, 0.24, 0.5)
    expected_deg = (26.75, 0.0, 53.5, 0.0, 26.75, 0.0, 26.75, 53.5, 0.0, 26.75)
    np.testing.assert_allclose(np.array(params.initial_q_rad) / DEG, expected_deg, atol=1e-12)
    assert params.total_mass_kg == pytest.approx(4.0, abs=1e-12)


def test_every_value_names_its_source(params: Spatial10Params) -> None:
    assert len(params.sources) == 7 + 11 + 7 + 10
    for key, source in params.sources.items():
        assert source.startswith(("seed 001", "assumed: ")), key
    assert params.sources["geometry.l3"].startswith("seed 001, Table 4.1")
    assert params.sources["mass.m_c"].startswith("assumed: ")


def test_joint_table_is_mirror_symmetric() -> None:
    assert len(JOINTS) == len(spatial10.JOINT_AXES) == len(spatial10.JOINT_SIGNS) == 10
    mirror = (9, 8, 7, 5, 6, 3, 4, 2, 1, 0)  # θ1↔θ10, θ2↔θ9, θ3↔θ8, θ4↔θ6, θ5↔θ7
    for column, other in enumerate(mirror):
        assert JOINTS[column][2:] == JOINTS[other][2:]
        assert spatial10.JOINT_AXES[column] == spatial10.JOINT_AXES[other]
        flip = -1 if spatial10.JOINT_AXES[column] == "x" else 1  # a mirror flips rolls only
        assert spatial10.JOINT_SIGNS[column] == flip * spatial10.JOINT_SIGNS[other]


def test_overrides_replace_values_and_record_origin() -> None:
    params = Spatial10Params.load({"posture": {"z_cd": 0.45}}, origin="test file")
    assert params.z_cd_m == 0.45
    assert params.sources["posture.z_cd"] == "test file"


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"l1_m": 0.0}, "l1_m"),
        ({"l4_m": -0.28}, "l4_m"),
        ({"foot_width_m": math.nan}, "foot_width_m"),
        ({"z_cd_m": 0.56}, "z_cd_m"),
        ({"masses_kg": (0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0)}, "mass.m_c"),
        ({"masses_kg": (0.0,) * 7}, "masses_kg"),
        ({"masses_kg": (1.0,) * 6}, "masses_kg"),
        ({"initial_q_rad": (0.0,) * 9}, "initial_q_rad"),
        ({"lower_rad": (0.5,) * 10, "upper_rad": (0.5,) * 10}, "limits of r_ankle_pitch"),
        ({"initial_q_rad": (2.0,) + (0.0,) * 9}, "initial angle of r_ankle_pitch"),
    ],
)
def test_bad_parameters_are_rejected(
    params: Spatial10Params, change: dict[str, object], field: str
) -> None:
    with pytest.raises(ValidationError) as raised:
        dataclasses.replace(params, **change)  # type: ignore[arg-type]
    assert raised.value.field == field


@pytest.mark.parametrize(
    ("overrides", "field", "value", "unit"),
    [
        ({"geometry": {"l2": -0.1}}, "geometry.l2", -0.1, "m"),  # below the range of a length
        ({"geometry": {"l2": {"value": 0, "unit": "mm"}}}, "geometry.l2", 0, "mm"),  # l2 > 0
        ({"posture": {"z_cd": {"value": 56, "unit": "cm"}}}, "posture.z_cd", 56, "cm"),
        ({"posture": {"theta03": 140}}, "posture.theta03", 140, "deg"),
    ],
)
def test_bad_override_value_names_the_key(
    overrides: dict[str, object], field: str, value: float, unit: str
) -> None:
    with pytest.raises(ValidationError) as raised:
        Spatial10Params.load(overrides)
    assert (raised.value.field, raised.value.value, raised.value.unit) == (field, value, unit)
    assert str(raised.value).startswith(f"{field} = {value} {unit} is invalid")


def test_standing_pose_from_table_angles(params: Spatial10Params) -> None:
    q = np.array(params.initial_q_rad)
    pose = spatial10.forward_kinematics(params, q, (0.0, -0.1, 0.0))
    c = math.cos(26.75 * DEG)
    s = math.sin(26.75 * DEG)
    # Hand computation: knees l1 sin θ1 ahead of the ankles, hips and pelvis 2 l1 cos θ1 up.
    np.testing.assert_allclose(pose.r_knee_m[0], (0.28 * s, -0.1, 0.28 * c), atol=1e-15)
    np.testing.assert_allclose(pose.r_hip_m[0], (0.0, -0.1, 0.56 * c), atol=1e-15)
    np.testing.assert_allclose(pose.pelvis_m[0], (0.0, 0.0, 0.56 * c), atol=1e-15)
    np.testing.assert_allclose(pose.l_hip_m[0], (0.0, 0.1, 0.56 * c), atol=1e-15)
    np.testing.assert_allclose(pose.l_knee_m[0], (0.28 * s, 0.1, 0.28 * c), atol=1e-15)
    np.testing.assert_allclose(pose.l_ankle_m[0], (0.0, 0.1, 0.0), atol=1e-15)
    np.testing.assert_allclose(pose.rotation_world_pelvis[0], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(pose.rotation_world_l_foot[0], np.eye(3), atol=1e-15)
    assert pose.pelvis_m[0, 2] == pytest.approx(params.z_cd_m, abs=1e-3)  # 0.50007 m


def test_fk_matches_closed_forms_2_1_to_2_15(params: Spatial10Params) -> None:
    rng = np.random.default_rng(1)
    q = _upright_q(rng, 500)
    ankle = rng.uniform(-0.2, 0.2, (500, 3))
    pose = spatial10.forward_kinematics(params, q, ankle)
    t1, t2, t3, t4, _, t6, t7, t8, _, _ = q.T
    l1, l2, l3, l4, l5 = 0.28, 0.28, 0.2, 0.28, 0.28
    xb, yb, zb = ankle.T
    # (2.1)-(2.3) as read in spatial10_fk: knee y uses l1 cos θ1 sin θ2.
    x1, y1, z1 = (
        xb + l1 * np.sin(t1),
        yb + l1 * np.cos(t1) * np.sin(t2),
        zb + l1 * np.cos(t1) * np.cos(t2),
    )
    np.testing.assert_allclose(pose.r_knee_m, np.column_stack([x1, y1, z1]), atol=1e-15)
    xc = xb + l1 * np.sin(t1) - l2 * np.sin(t3 - t1)  # (2.1)
    yc = yb + (l1 * np.cos(t1) + l2 * np.cos(t3 - t1)) * np.sin(t2) + l3 / 2 * np.cos(t2 + t4)
    zc = zb + (l1 * np.cos(t1) + l2 * np.cos(t3 - t1)) * np.cos(t2) - l3 / 2 * np.sin(t2 + t4)
    np.testing.assert_allclose(pose.pelvis_m, np.column_stack([xc, yc, zc]), atol=1e-15)
    # (2.13)-(2.15) with the left thigh's lateral term -l4 cos θ7 sin θ6, Σh with world axes.
    xeh = l4 * np.sin(t7) - l5 * np.sin(t8 - t7)
    yeh = l3 / 2 - (l4 * np.cos(t7) + l5 * np.cos(t8 - t7)) * np.sin(t6)
    zeh = -(l4 * np.cos(t7) + l5 * np.cos(t8 - t7)) * np.cos(t6)
    np.testing.assert_allclose(
        pose.l_ankle_m - pose.pelvis_m, np.column_stack([xeh, yeh, zeh]), atol=1e-15
    )
    # (4.1)-(4.2) keep the pelvis level and the left foot flat.
    np.testing.assert_allclose(
        pose.rotation_world_pelvis, np.broadcast_to(np.eye(3), (500, 3, 3)), atol=1e-15
    )
    np.testing.assert_allclose(
        pose.rotation_world_l_foot, np.broadcast_to(np.eye(3), (500, 3, 3)), atol=1e-15
    )


def test_fk_keeps_link_lengths_for_any_angles(params: Spatial10Params) -> None:
    rng = np.random.default_rng(2)
    q = rng.uniform(-1.0, 1.0, (300, 10))
    pose = spatial10.forward_kinematics(params, q)
    pairs = [
        ("r_ankle_m", "r_knee_m", 0.28),
        ("r_knee_m", "r_hip_m", 0.28),
        ("r_hip_m", "pelvis_m", 0.1),
        ("pelvis_m", "l_hip_m", 0.1),
        ("l_hip_m", "l_knee_m", 0.28),
        ("l_knee_m", "l_ankle_m", 0.28),
    ]
    for a, b, length_m in pairs:
        distance = np.linalg.norm(getattr(pose, a) - getattr(pose, b), axis=1)
        np.testing.assert_allclose(distance, length_m, atol=1e-15)
    # A pelvis that is not upright: rolling θ4 alone tilts the pelvis link by -θ4 about x.
    q = np.zeros((1, 10))
    q[0, 3] = 0.2
    pelvis_y = spatial10.forward_kinematics(params, q).rotation_world_pelvis[0, :, 1]
    np.testing.assert_allclose(pelvis_y, (0.0, math.cos(0.2), -math.sin(0.2)), atol=1e-15)


def test_fk_rejects_bad_shapes(params: Spatial10Params) -> None:
    with pytest.raises(ValidationError):
        spatial10.forward_kinematics(params, np.zeros((4, 9)))
    with pytest.raises(ValidationError):
        spatial10.forward_kinematics(params, np.zeros((4, 10)), np.zeros((3, 3)))


def test_com_is_the_pelvis_centre_with_shipped_masses(params: Spatial10Params) -> None:
    q = _upright_q(np.random.default_rng(3), 200)
    pose = spatial10.forward_kinematics(params, q, (0.1, -0.1, 0.0))
    np.testing.assert_allclose(spatial10.center_of_mass(params, pose), pose.pelvis_m, atol=1e-15)


def test_com_against_hand_computation(params: Spatial10Params) -> None:
    masses = (0.1, 0.2, 0.3, 2.0, 0.4, 0.5, 0.6)  # m_b, m_1, m_2, m_c, m_3, m_4, m_e
    heavy = dataclasses.replace(params, masses_kg=masses)
    pose = spatial10.forward_kinematics(heavy, np.array(heavy.initial_q_rad), (0.0, -0.1, 0.0))
    s, c = math.sin(26.75 * DEG), math.cos(26.75 * DEG)
    total = 4.1
    # Knees 0.28 s ahead and 0.28 c up; hips and pelvis 0.56 c up; feet at y = ±0.1.
    x = (0.2 + 0.5) * 0.28 * s / total
    y = (-0.1 * (0.1 + 0.2 + 0.3) + 0.1 * (0.4 + 0.5 + 0.6)) / total
    z = ((0.2 + 0.5) * 0.28 * c + (0.3 + 2.0 + 0.4) * 0.56 * c) / total
    np.testing.assert_allclose(spatial10.center_of_mass(heavy, pose)[0], (x, y, z), atol=1e-15)


def test_joint_limits_name_the_first_offender(params: Spatial10Params) -> None:
    q = np.tile(np.array(params.initial_q_rad), (5, 1))
    t = np.arange(5) * 0.01
    spatial10.check_joint_limits(params, q, t)
    q[3, 7] = 140 * DEG  # l_knee beyond its assumed 135 deg
    q[4, 1] = -40 * DEG
    with pytest.raises(JointLimitError) as raised:
        spatial10.check_joint_limits(params, q, t)
    assert (raised.value.joint, raised.value.time_s) == ("l_knee", 0.03)
    assert raised.value.upper_rad == pytest.approx(135 * DEG, abs=1e-15)
    with pytest.raises(ValidationError):
        spatial10.check_joint_limits(params, q, t[:4])


def test_a_pose_has_one_entry_per_sample(params: Spatial10Params) -> None:
    assert len(spatial10.forward_kinematics(params, np.zeros((4, 10)))) == 4
    assert len(spatial10.forward_kinematics(params, np.zeros(10))) == 1
