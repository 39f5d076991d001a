"""planar6 free in the sagittal plane: planned ZMP, the x_sd / x_ed search, the free walk."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.free_walk import run_planar6_free
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.hip_choice import (
    THESIS_RATIOS,
    choose_hip_ratios,
    free_coordinates,
    planned_zmp,
    zmp_from_base_force,
)
from biped.robots.planar6.model import PLANAR6_FREE_BASE, planar6_mjcf
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.planar6.pattern import Planar6GaitParams

ROBOT = Planar6Params.load()
GRAVITY = 9.81


def _com_x_m(model: mujoco.MjModel, qpos: np.ndarray) -> float:
    """Whole-body COM x: Σ m_i x_i / Σ m_i over the links (closed form)."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    mass = model.body_mass
    return float(mass @ data.xipos[:, 0] / mass.sum())


def test_the_zmp_of_a_static_pose_is_the_com_ground_projection() -> None:
    model = mujoco.MjModel.from_xml_string(planar6_mjcf(free=True))
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    data = mujoco.MjData(model)
    # A crouched, leaning pose: knees bent 40 deg, the trunk pitched 10 deg forward.
    qpos = np.zeros(model.nq)
    qpos[:3] = (0.2, -0.05, 0.17)
    qpos[3:] = (-0.4, 0.7, -0.3, -0.2, 0.5, -0.1)
    data.qpos[:] = qpos
    mujoco.mj_inverse(model, data)
    dofs = [model.jnt_dofadr[model.joint(j).id] for j in PLANAR6_FREE_BASE]
    fx, fz, my = data.qfrc_inverse[dofs]
    hip = np.array([[qpos[0], 0.64 + qpos[1]]])
    zmp = zmp_from_base_force(np.array([fx]), np.array([fz]), np.array([my]), hip)
    assert fz == pytest.approx(model.body_mass.sum() * GRAVITY, rel=1e-3)
    assert abs(fx) < 1e-9
    assert zmp[0] == pytest.approx(_com_x_m(model, qpos), abs=1e-9)


def test_the_planned_zmp_at_rest_is_the_com_projection() -> None:
    # Quintic foot splines: zero acceleration at lift-off, so t = 0 and the end are static.
    walk = plan_walk(ROBOT, Planar6GaitParams.load(steps=3, foot_spline="quintic"))
    xml = planar6_mjcf(free=True)
    model = mujoco.MjModel.from_xml_string(xml)
    qpos, _, _ = free_coordinates(walk, model)
    zmp = planned_zmp(walk, model)
    # t = 0 and the end: standing still, both feet flat.
    for k in (0, -1):
        assert zmp.zmp_x_m[k] == pytest.approx(_com_x_m(model, qpos[k]), abs=1e-6)
        assert zmp.feet_down[k].all()
        assert zmp.support_m[k, 1] - zmp.support_m[k, 0] == pytest.approx(
            ROBOT.l_af + ROBOT.l_ab, abs=1e-9
        )


def test_the_margin_search_beats_the_thesis_choice() -> None:
    gait = Planar6GaitParams.load(steps=4)
    choice = choose_hip_ratios(planar6_parameters(), gait, grid_step=0.05, refine_step=0.05)
    assert choice.min_margin_m >= choice.thesis_min_margin_m
    assert choice.min_margin_m == pytest.approx(float(np.nanmax(choice.grid_margin_m)))
    thesis = np.argmin(np.abs(choice.grid_x_sd - THESIS_RATIOS[0]))
    assert choice.grid_margin_m[thesis, thesis] == pytest.approx(choice.thesis_min_margin_m)
    # The thesis' 0.45 / 0.45 puts the ZMP far behind the heel; the best point keeps it in.
    assert choice.thesis_min_margin_m < -0.15
    assert choice.min_margin_m > 0.0


def test_the_default_choice_matches_the_documented_numbers() -> None:
    choice = choose_hip_ratios(planar6_parameters(), Planar6GaitParams.load(steps=10))
    assert (choice.x_sd_ratio, choice.x_ed_ratio) == pytest.approx((0.32, 0.40))
    assert choice.min_margin_m == pytest.approx(0.0207, abs=5e-4)
    assert choice.thesis_min_margin_m == pytest.approx(-0.1677, abs=5e-4)


def test_the_chosen_hip_walks_free() -> None:
    gait = Planar6GaitParams.load(steps=4, x_sd_ratio=0.32, x_ed_ratio=0.40)
    result = run_planar6_free(gait)
    assert not result.fell
    assert result.steps_completed == result.steps_planned == 4
    assert result.distance_m == pytest.approx(result.plan.walk.summary.distance_m, abs=0.05)
    assert result.max_tracking_error_deg < 5.0
    assert result.zmp_rms_error_m < 0.06
    assert np.degrees(np.abs(result.trunk[:, 2])).max() < 5.0
    assert result.slip_m < 0.005
    assert (
        math.isfinite(result.real_time_factor) and result.real_time_factor > 0.0
    )  # speed: make bench


def _assert_fall_matches_the_log(result: object) -> None:
    from biped.robots.planar6.free_walk import Planar6FreePlan
    from biped.sim.walk_result import WalkResult

    assert isinstance(result, WalkResult) and isinstance(result.plan, Planar6FreePlan)
    assert result.fell and result.fall_time_s is not None
    tilt = math.radians(30.0)
    pitch = np.abs(result.trunk[:, 2])
    assert pitch[-1] > tilt  # the last logged sample is the one that tripped the detector
    assert np.all(pitch[:-1] <= tilt)
    assert result.t[-1] == pytest.approx(result.fall_time_s)
    flat = [float(k.t_s[-1]) for k in result.plan.walk.pattern.foot_knots]
    assert result.steps_completed == sum(t <= result.fall_time_s for t in flat)


def test_the_thesis_hip_falls_after_one_step() -> None:
    result = run_planar6_free(Planar6GaitParams.load(steps=10))
    _assert_fall_matches_the_log(result)
    assert result.fall_time_s == pytest.approx(1.92, abs=0.05)
    assert result.steps_completed == 1


def test_the_thesis_drive_cannot_carry_the_robot() -> None:
    gait = Planar6GaitParams.load(steps=4, x_sd_ratio=0.32, x_ed_ratio=0.40)
    result = run_planar6_free(gait, drive="thesis")
    _assert_fall_matches_the_log(result)
    assert result.fall_time_s is not None and result.fall_time_s < 0.5
    assert result.steps_completed == 0
    assert result.most_saturated_joint in ("r_knee", "l_knee")
