"""The point masses of the spatial10 MuJoCo model sit where MuJoCo puts the bodies' COMs."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from biped.errors import ValidationError
from biped.robots.spatial10 import JOINTS, Spatial10Params
from biped.robots.spatial10.gait import plan_walk
from biped.robots.spatial10.gaits import brisk_gait
from biped.robots.spatial10.mass_model import BODIES, Spatial10MassModel
from biped.robots.spatial10.model import spatial10_mjcf, spatial10_motors
from biped.sim.mujoco_plant import MujocoPlant

ROBOT = Spatial10Params.load()


def test_body_coms_and_masses_equal_mujocos_on_a_planned_walk() -> None:
    model = mujoco.MjModel.from_xml_string(spatial10_mjcf())
    masses = Spatial10MassModel.from_model(model, ROBOT)
    walk = plan_walk(ROBOT, brisk_gait(3))
    rows = np.arange(0, walk.joints.t.shape[0], 97)
    points = masses.points_m(walk.joints.q[rows], walk.r_ankle_m[rows])
    plant = MujocoPlant(model, JOINTS, spatial10_motors(), 1e-3, "voltage")
    data = mujoco.MjData(model)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in BODIES]
    worst = 0.0
    for out, k in enumerate(rows):
        data.qpos[:] = model.qpos0
        data.qpos[:3] = walk.pelvis_m[k]
        data.qpos[plant.qpos_index] = walk.joints.q[k]
        mujoco.mj_kinematics(model, data)
        worst = max(worst, float(np.abs(data.xipos[ids] - points[out]).max()))
    assert worst < 1e-9
    np.testing.assert_allclose(masses.masses_kg.sum(), np.sum(model.body_mass), rtol=1e-12)
    assert masses.floor_z_m < 0.0  # the floor lies below the ankles


def test_standing_still_puts_the_zmp_under_mujocos_whole_body_com() -> None:
    model = mujoco.MjModel.from_xml_string(spatial10_mjcf())
    masses = Spatial10MassModel.from_model(model, ROBOT)
    walk = plan_walk(ROBOT, brisk_gait(3))
    # The first second is standing still; the knees bent ahead of the pelvis put the COM, and
    # so the ZMP, 5.5 mm ahead of the pelvis centre.
    still = slice(0, 500)
    zmp = masses.zmp_m(1e-3, walk.joints.q[still], walk.r_ankle_m[still])
    plant = MujocoPlant(model, JOINTS, spatial10_motors(), 1e-3, "voltage")
    data = mujoco.MjData(model)
    data.qpos[:3] = walk.pelvis_m[0]
    data.qpos[plant.qpos_index] = walk.joints.q[0]
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    com = data.subtree_com[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "pelvis")]
    np.testing.assert_allclose(zmp, np.tile(com[:2], (500, 1)), rtol=0, atol=1e-9)
    assert 0.004 < zmp[0, 0] - walk.pelvis_m[0, 0] < 0.007


def test_one_second_stage_pass_makes_the_models_zmp_follow_the_plan() -> None:
    model = mujoco.MjModel.from_xml_string(spatial10_mjcf())
    masses = Spatial10MassModel.from_model(model, ROBOT)
    gait = brisk_gait(6)
    thesis = plan_walk(ROBOT, gait)
    before = masses.zmp_m(gait.dt_s, thesis.joints.q, thesis.r_ankle_m) - thesis.com.zmp
    walk = plan_walk(ROBOT, gait, masses.zmp_m, 1)
    assert walk.model_zmp_m is not None
    after = walk.model_zmp_m - walk.com.zmp
    # Measured: 13.5 mm -> 0.67 mm largest (0.05 mm after two passes), 5.5 -> 0.39 mm RMS.
    assert np.abs(before).max() > 0.01
    assert np.abs(after).max() < 0.07 * np.abs(before).max()
    assert walk.summary.zmp_passes == 1
    assert walk.summary.max_model_zmp_error_m == pytest.approx(np.abs(after).max(), rel=1e-12)
    # The planned ZMP itself is the first stage's, so the margins are unchanged.
    np.testing.assert_array_equal(walk.com.zmp, thesis.com.zmp)
    np.testing.assert_array_equal(walk.stability_margin_m, thesis.stability_margin_m)


def test_zmp_passes_must_be_a_positive_count() -> None:
    model = mujoco.MjModel.from_xml_string(spatial10_mjcf())
    masses = Spatial10MassModel.from_model(model, ROBOT)
    with pytest.raises(ValidationError) as caught:
        plan_walk(ROBOT, brisk_gait(3), masses.zmp_m, 0)
    assert caught.value.field == "zmp_passes"
