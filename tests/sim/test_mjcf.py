"""The MJCF models carry the parameter files' numbers and the robots' own kinematics."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from biped.params import load_data_file  # noqa: E402
from biped.robots import spatial10  # noqa: E402
from biped.robots.planar6 import JOINTS as PLANAR6_JOINTS  # noqa: E402
from biped.robots.planar6 import Planar6Params  # noqa: E402
from biped.robots.planar6 import model as planar6_model  # noqa: E402
from biped.robots.spatial10 import model as spatial10_model  # noqa: E402


def _model(xml: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(xml)


def test_planar6_lengths_and_masses_equal_the_files() -> None:
    robot = Planar6Params.load()
    links = load_data_file("planar6.toml")["links"]
    physics = load_data_file("planar6.toml")["body"]
    model = _model(planar6_model.planar6_mjcf())
    body = {model.body(i).name: i for i in range(model.nbody)}
    assert model.body_pos[body["r_shank"]][2] == pytest.approx(-robot.l2, abs=1e-12)
    assert model.body_pos[body["r_foot"]][2] == pytest.approx(-robot.l1, abs=1e-12)
    assert model.body_pos[body["l_shank"]][2] == pytest.approx(-robot.l4, abs=1e-12)
    assert model.body_pos[body["l_foot"]][2] == pytest.approx(-robot.l5, abs=1e-12)
    assert model.body_pos[body["l_thigh"]][1] - model.body_pos[body["r_thigh"]][1] == (
        pytest.approx(robot.l3, abs=1e-12)
    )
    assert model.body_mass[body["r_thigh"]] == pytest.approx(links["thigh_mass"].value)
    assert model.body_mass[body["l_shank"]] == pytest.approx(links["shank_mass"].value)
    assert model.body_mass[body["r_foot"]] == pytest.approx(links["foot_mass"].value)
    assert model.body_mass[body["trunk"]] == pytest.approx(physics["trunk_mass"].value)
    sole = model.geom("r_sole")
    assert 2 * sole.size[0] == pytest.approx(robot.l_af + robot.l_ab, abs=1e-12)
    # The sole's underside is l_an below the ankle: the floor at z = 0 under z_ankle = l_an.
    assert sole.pos[2] - sole.size[2] == pytest.approx(-robot.l_an, abs=1e-12)
    assert [model.actuator(i).name for i in range(len(PLANAR6_JOINTS))] == list(PLANAR6_JOINTS)


def test_planar6_motor_mechanics_are_the_gear_motors() -> None:
    model = _model(planar6_model.planar6_mjcf())
    for name, motor in zip(PLANAR6_JOINTS, planar6_model.planar6_motors(), strict=True):
        dof = model.jnt_dofadr[model.joint(name).id]
        assert model.dof_armature[dof] == pytest.approx(motor.reflected_inertia_kgm2, rel=1e-9)
        assert model.dof_damping[dof] == pytest.approx(motor.reflected_viscous_nms, rel=1e-9)
        assert model.dof_frictionloss[dof] == pytest.approx(motor.coulomb_friction_nm, rel=1e-9)


def test_spatial10_masses_and_feet_equal_the_files() -> None:
    robot = spatial10.Spatial10Params.load()
    physics = load_data_file("spatial10.toml")["body"]
    model = _model(spatial10_model.spatial10_mjcf())
    legs = 2 * sum(physics[k].value for k in ("thigh_mass", "shank_mass", "foot_mass"))
    assert model.body_mass.sum() == pytest.approx(robot.total_mass_kg + legs, abs=1e-12)
    assert model.body_mass[model.body("pelvis").id] == pytest.approx(robot.masses_kg[3])
    sole = model.geom("l_sole")
    assert 2 * sole.size[0] == pytest.approx(robot.foot_length_m, abs=1e-12)
    assert 2 * sole.size[1] == pytest.approx(robot.foot_width_m, abs=1e-12)
    assert model.geom("floor").pos[2] == pytest.approx(-physics["ankle_height"].value)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_spatial10_mjcf_reproduces_the_forward_kinematics(seed: int) -> None:
    robot = spatial10.Spatial10Params.load()
    model = _model(spatial10_model.spatial10_mjcf())
    data = mujoco.MjData(model)
    q = np.array(robot.initial_q_rad) + np.random.default_rng(seed).normal(0.0, 0.2, 10)
    data.qpos[[model.jnt_qposadr[model.joint(n).id] for n in spatial10.JOINTS]] = q
    mujoco.mj_kinematics(model, data)
    pose = spatial10.forward_kinematics(robot, q)
    foot = model.body("r_foot").id
    rotation = data.xmat[foot].reshape(3, 3)
    for body, point in (
        ("pelvis", pose.pelvis_m[0]),
        ("r_shank", pose.r_knee_m[0]),
        ("l_shank", pose.l_knee_m[0]),
        ("l_foot", pose.l_ankle_m[0]),
    ):
        in_foot = rotation.T @ (data.xpos[model.body(body).id] - data.xpos[foot])
        np.testing.assert_allclose(in_foot, point - pose.r_ankle_m[0], atol=1e-12)
    l_foot = data.xmat[model.body("l_foot").id].reshape(3, 3)
    np.testing.assert_allclose(rotation.T @ l_foot, pose.rotation_world_l_foot[0], atol=1e-12)


def test_planar6_model_puts_the_trunk_at_the_hip_height_of_its_own_parameters() -> None:
    from biped.robots.planar6.params import shipped_parameters

    shipped = shipped_parameters()
    lower = shipped.with_overrides({"gait": {"hip_height": {"value": 60, "unit": "cm"}}}, "test")
    for params, hip_z in ((shipped, 0.64), (lower, 0.60)):
        model = _model(planar6_model.planar6_mjcf(params, free=True))
        assert model.body_pos[model.body("trunk").id][2] == pytest.approx(hip_z, abs=1e-12)
