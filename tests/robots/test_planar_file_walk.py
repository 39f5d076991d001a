"""Planar robot files walk by seed 000's method: legs read from the model, IK round trip,
bad input refused in one line, and Gymnasium's walker2d walking 10 steps."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from biped.errors import UnreachableError, ValidationError
from biped.gait import planar_ik
from biped.gait.planar_pattern import plan_pattern
from biped.robots.model_file.feedforward3d import DriveTooWeakError
from biped.robots.model_file.file_robot import FileRobot
from biped.robots.model_file.planar_experiment import PlanarFileWalk, PlanarFileWalkOptions
from biped.robots.model_file.planar_legs import PlanarLegs
from biped.robots.model_file.planar_plan import leg_angles, plan_planar
from biped.robots.model_file.planar_walk import run_planar_walk
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.walk_result import SUMMARY_KEYS

mujoco = pytest.importorskip("mujoco")

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"
HAS_GYMNASIUM = importlib.util.find_spec("gymnasium") is not None
NEEDS_GYMNASIUM = pytest.mark.skipif(
    not HAS_GYMNASIUM, reason="the walker2d model comes with the 'models' extra (gymnasium)"
)

# A planar toy written here, with legs of its own lengths (thigh 0.42 m, shank 0.37 m): the
# right leg's hinges turn about +y, the left's about -y (its ranges mirrored), so the joint
# map is read from the axes.
_MJCF = """
<mujoco model="toy2d">
  <worldbody>
    <body name="pelvis" pos="0 0 1">
      <geom type="box" size="0.08 0.12 0.05" mass="6"/>
      {legs}
    </body>
  </worldbody>
</mujoco>
"""
_LEG = """
      <body name="{s}_thigh" pos="0 {y} -0.02">
        <joint name="{s}_hip" axis="0 {a} 0" range="-1 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.42" size="0.03" mass="1.2"/>
        <body name="{s}_shank" pos="0 0 -0.42">
          <joint name="{s}_knee" axis="{kx} {a} 0" range="{knee}"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.37" size="0.025" mass="0.8"/>
          <body name="{s}_foot" pos="0 0 -0.37">
            <joint name="{s}_ankle" axis="0 {a} 0" range="-0.8 0.8"/>
            <geom name="{s}_sole" type="box" size="0.1 0.04 0.015" pos="0.04 0 -0.05" mass="0.4"/>
          </body>
        </body>
      </body>"""

_TOML = """
[robot]
name = "toy2d"
model = "toy2d.xml"
planar = true

[trunk]
body = "pelvis"

[legs]
right = ["r_hip", "r_knee", "r_ankle"]
left = ["l_hip", "l_knee", "l_ankle"]

[feet.right]
geom = "r_sole"

[feet.left]
geom = "l_sole"

[drive]
torque_limit = {{ value = {limit}, unit = "N*m" }}
kp = 300
kd = 6

[walk]
com_height = 0.82
step_length = {step}
step_period = 1.0
double_support = 0.2
foot_lift = 0.04
"""


def _toy(tmp_path: Path, step: float = 0.15, limit: float = 80.0, knee_axis_x: int = 0) -> Path:
    legs = _LEG.format(s="r", y=-0.1, a=1, kx=knee_axis_x, knee="0 2") + _LEG.format(
        s="l", y=0.1, a=-1, kx=0, knee="-2 0"
    )
    (tmp_path / "toy2d.xml").write_text(_MJCF.format(legs=legs), encoding="utf-8")
    path = tmp_path / "toy2d.toml"
    path.write_text(_TOML.format(step=step, limit=limit), encoding="utf-8")
    return path


def _legs(path: Path) -> tuple[FileRobot, WalkModel, PlanarLegs]:
    robot = FileRobot.from_file(path)
    walk, legs = PlanarFileWalk(robot).walk_model(robot.parameters())
    return robot, walk, legs


def test_the_legs_are_read_from_the_model(tmp_path: Path) -> None:
    _, _, legs = _legs(_toy(tmp_path))
    assert legs.thigh_m == pytest.approx((0.42, 0.42), abs=1e-12)
    assert legs.shank_m == pytest.approx((0.37, 0.37), abs=1e-12)
    # The sole box: 3 cm + 1.5 cm below the ankle, 0.14 m ahead of it, 0.06 m behind.
    assert (legs.feet.l_an, legs.feet.l_af, legs.feet.l_ab) == pytest.approx(
        (0.065, 0.14, 0.06), abs=1e-12
    )
    np.testing.assert_array_equal(legs.sign, [1, 1, 1, -1, -1, -1])
    np.testing.assert_allclose(legs.offset_rad, 0.0, atol=1e-12)
    assert legs.knee_sign == (1, 1)


def _round_trip(robot: FileRobot, walk: WalkModel, legs: PlanarLegs, pitch_rad: float) -> None:
    """Random leg angles → the model's FK → the analytic IK → the same ankles, to 1e-9 m."""
    model = walk.model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    lower = np.maximum(legs.lower_rad, -1.0)
    upper = np.minimum(legs.upper_rad, 1.0)
    ids = [model.joint(j).id for j in legs.joints]
    soles = [model.geom(s).id for s in walk.names.soles]
    for _ in range(50):
        q_model = rng.uniform(lower + 0.1 * (upper - lower), upper - 0.1 * (upper - lower))
        data.qpos[:] = model.qpos0
        data.qpos[legs.base_qpos_index[2]] += legs.pitch_sign * pitch_rad
        data.qpos[legs.qpos_index] = q_model
        mujoco.mj_kinematics(model, data)
        hip = data.xanchor[ids[0]][[0, 2]][None, :]
        q = np.empty(6)
        for side in (0, 1):
            ankle = data.xanchor[ids[3 * side + 2]][[0, 2]][None, :]
            x_axis = data.geom_xmat[soles[side]].reshape(3, 3)[:, 0]
            foot = np.array([math.atan2(-x_axis[2], x_axis[0])])
            q[3 * side : 3 * side + 3] = planar_ik.leg_angles(
                legs.thigh_m[side],
                legs.shank_m[side],
                legs.knee_sign[side],
                hip,
                ankle,
                foot,
                np.array([pitch_rad]),
                np.zeros(1),
                "leg",
            )[0]
        ankles = data.xanchor[[ids[2], ids[5]]].copy()
        data.qpos[legs.qpos_index] = legs.to_model(q[None, :])[0]
        mujoco.mj_kinematics(model, data)
        np.testing.assert_allclose(data.xanchor[[ids[2], ids[5]]], ankles, rtol=0, atol=1e-9)
        np.testing.assert_allclose(legs.to_model(q[None, :])[0], q_model, rtol=0, atol=1e-9)


def test_the_analytic_ik_inverts_the_models_own_kinematics(tmp_path: Path) -> None:
    robot, walk, legs = _legs(_toy(tmp_path))
    _round_trip(robot, walk, legs, pitch_rad=0.2)


@NEEDS_GYMNASIUM
def test_the_analytic_ik_inverts_walker2ds_kinematics() -> None:
    robot, walk, legs = _legs(EXAMPLES / "walker2d.toml")
    assert legs.thigh_m == pytest.approx((0.45, 0.45), abs=1e-12)
    assert legs.shank_m == pytest.approx((0.5, 0.5), abs=1e-12)
    np.testing.assert_array_equal(legs.sign, -np.ones(6))  # every hinge turns about -y
    _round_trip(robot, walk, legs, pitch_rad=math.radians(-35.0))


def test_legs_out_of_the_plane_are_refused(tmp_path: Path) -> None:
    robot = FileRobot.from_file(_toy(tmp_path, knee_axis_x=1))
    with pytest.raises(ValidationError, match=r"legs\.right = 'r_knee \(axis 0\.707, 0\.707, 0\)"
                       r"' is invalid: must be hip, knee and ankle hinges about y"):  # fmt: skip
        PlanarFileWalk(robot).walk_model(robot.parameters())


def test_legs_of_other_than_three_hinges_are_refused(tmp_path: Path) -> None:
    path = _toy(tmp_path)
    text = path.read_text(encoding="utf-8").replace('"r_knee", "r_ankle"', '"r_knee"')
    path.write_text(text.replace('"l_knee", "l_ankle"', '"l_knee"'), encoding="utf-8")
    robot = FileRobot.from_file(path)
    with pytest.raises(ValidationError, match=r"legs\.right = \['r_hip', 'r_knee'\] is invalid: "
                       r"must be three hinges for a planar robot: hip, knee, ankle"):  # fmt: skip
        PlanarFileWalk(robot).walk_model(robot.parameters())


def test_a_step_the_legs_cannot_reach_names_the_longest_that_fits(tmp_path: Path) -> None:
    _, walk, legs = _legs(_toy(tmp_path))
    robot = FileRobot.from_file(_toy(tmp_path, step=0.9))
    gait = PlanarFileWalkOptions(hip="thesis").gait(robot.parameters(), legs)
    longest = r"at most 0\.4884 m for these legs at hip height 0\.82 m \(right leg cannot"
    with pytest.raises(ValidationError, match=r"step_length = 0\.9 is invalid: must be " + longest):
        plan_planar(walk.model, legs, gait, choose_hip=False)
    # The step named fits; a millimetre more does not.
    leg_angles(legs, plan_pattern(legs.feet, gait.with_options(step_length_m=0.4884)))
    with pytest.raises(UnreachableError):
        leg_angles(legs, plan_pattern(legs.feet, gait.with_options(step_length_m=0.4894)))


def test_drives_that_cannot_hold_the_standing_pose_are_refused(tmp_path: Path) -> None:
    robot, walk, legs = _legs(_toy(tmp_path, limit=0.5))
    params = robot.parameters()
    gait = PlanarFileWalkOptions(hip="thesis").gait(params, legs)
    with pytest.raises(DriveTooWeakError) as caught:
        run_planar_walk(robot.description, walk, legs, gait, params, choose_hip=False)
    error = caught.value
    assert error.available_nm == pytest.approx(0.5, abs=1e-12)
    assert error.needed_nm > 0.5
    assert f"{error.joint} needs {error.needed_nm:.1f} N*m to hold the robot standing" in str(error)


@NEEDS_GYMNASIUM
@pytest.mark.slow
def test_walker2d_walks_ten_steps_with_a_verdict_and_a_report(tmp_path: Path) -> None:
    from biped.jobs.walk import WalkOptions, run_walk
    from biped.robots import registry

    registry.load_file(EXAMPLES / "walker2d.toml")
    # Through the job, which writes the page and the summaries of the experiment's report.
    outcome = run_walk(WalkOptions(robot="walker2d"), tmp_path / "out", video=False)
    summary = outcome.summary
    assert summary["fell"] is False
    assert summary["steps_completed"] == summary["steps_planned"] == 10
    assert summary["sim_time_s"] == pytest.approx(10.2, abs=1e-9)
    # The verdict's limits (model_file.toml [verdict]) and the plan's own margin.
    assert outcome.verdict is not None and outcome.verdict.status == "ok"
    assert summary["max_tracking_error_deg"] < 10.0
    assert summary["zmp_rms_error_m"] < 0.04
    assert summary["min_planned_margin_m"] > 0.0
    assert summary["x_sd_ratio"] < 0.0  # the hip runs ahead of the stance ankle: short heels
    assert summary["planned_min_margin_m_thesis"] < summary["min_planned_margin_m"]
    for key in ("real_time_factor", "min_support_margin_m", "plan_time_share", "foot_slip_m"):
        assert math.isfinite(float(summary[key]))  # type: ignore[arg-type]
    # Every walk's one summary schema; the planned margin is the plan's over every sample,
    # the figure `biped gait file` gives too.
    assert list(summary)[: len(SUMMARY_KEYS)] == list(SUMMARY_KEYS)
    assert summary["min_planned_margin_m"] == float(outcome.result.plan.zmp.margin_m.min())
    names = {path.name for path in outcome.report}
    assert {"summary.json", "summary.md", "index.html", "log.csv", "tracking.png"} <= names
    assert {"tracking_error.png", "zmp.png", "margin.png", "support.png", "trunk.png"} <= names
    written = json.loads((tmp_path / "out" / "summary.json").read_text(encoding="utf-8"))
    assert written["verdict"]["status"] == "ok" and written == summary
    page = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8").splitlines()
    assert page[2] == "**Verdict: ok** — did not fall, stable, tracked its plan."


@NEEDS_GYMNASIUM
@pytest.mark.slow
def test_a_step_too_long_on_the_command_line_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from biped.cli.app import main

    out = tmp_path / "out"
    args = ["walk", "--robot-file", str(EXAMPLES / "walker2d.toml"), "--robot", "walker2d"]
    assert main([*args, "--step-length", "0.9", "--out", str(out)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.count("\n") == 0
    assert "step_length = 0.9 is invalid: must be at most 0.5150 m for these legs" in error
    assert not out.exists()
