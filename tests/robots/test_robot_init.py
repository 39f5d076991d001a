"""``biped robot init`` and ``biped robot check``: what the survey reads from a model, the
values init chooses and their reasons, and the acceptance walks of the two example models."""

from __future__ import annotations

import importlib.util
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from biped.cli.app import main
from biped.robots.model_file.init import (
    A_MAX,
    B_MAX,
    _sole,
    draft_robot_file,
    model_entry,
    pd_spectral_radius,
)
from biped.robots.model_file.survey import SurveyError, survey_model

mujoco = pytest.importorskip("mujoco")


def _package_file(package: str, inside: str) -> Path:
    spec = importlib.util.find_spec(package)
    if spec is None or spec.origin is None:
        pytest.skip(f"{package} comes with the 'models' extra")
    return Path(spec.origin).parent / inside


def walker2d() -> Path:
    return _package_file("gymnasium", "envs/mujoco/assets/walker2d_v5.xml")


def fourier(name: str) -> Path:
    return _package_file("fourier_robot_descriptions", f"assets/base_urdf/{name}.urdf")


# --- the survey ---------------------------------------------------------------------------


def test_walker2d_survey_finds_its_planar_legs_and_capsule_feet() -> None:
    survey = survey_model(walker2d())
    assert survey.trunk == "torso" and survey.planar
    assert survey.base_joints == ("rootx", "rootz", "rooty")
    right, left = survey.legs
    assert right.names == ("thigh_joint", "leg_joint", "foot_joint")
    assert left.names == ("thigh_left_joint", "leg_left_joint", "foot_left_joint")
    assert [j.role for j in right.joints] == ["hip_pitch", "knee", "ankle_pitch"]
    assert all(j.gear_nm == pytest.approx(100.0) and j.effort_nm is None for j in right.joints)
    # The foot capsule: centre (-0.1, 0, 0.1) in the foot's frame, half-length 0.1 along x,
    # radius 0.06; the ankle at (-0.2, 0, 0.1).
    foot = right.foot
    assert foot.body == "foot" and foot.geoms == ("foot_geom",)
    np.testing.assert_allclose(foot.lower_m, (-0.26, -0.06, 0.04), atol=1e-9)
    np.testing.assert_allclose(foot.upper_m[:2], (0.06, 0.06), atol=1e-9)
    np.testing.assert_allclose(foot.ankle_m, (-0.2, 0.0, 0.1), atol=1e-9)


def test_gr1t2_survey_finds_each_joints_role_from_its_axis_and_place() -> None:
    survey = survey_model(fourier("gr1t2"))
    assert survey.trunk == "base_link" and not survey.planar and survey.base_joints == ()
    roles = ["hip_roll", "hip_yaw", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"]
    for leg in survey.legs:
        assert [j.role for j in leg.joints] == roles
        assert all(j.name.startswith(leg.side) for j in leg.joints)
        assert [j.effort_nm for j in leg.joints] == pytest.approx(
            [84.18, 65.0, 135.0, 135.0, 41.67, 41.67]
        )
        # Two cylinders along x (radius 0.02, length 0.24) at y = +-0.02, centre x 0.05.
        np.testing.assert_allclose(leg.foot.lower_m[:2], (-0.07, -0.04), atol=1e-6)
        np.testing.assert_allclose(leg.foot.upper_m[:2], (0.17, 0.04), atol=1e-6)
        assert leg.foot.lower_m[2] == pytest.approx(-0.055, abs=1e-5)
    assert survey.legs[0].ankle_m[1] < 0 < survey.legs[1].ankle_m[1]  # right is -y


_OBLIQUE = """
<mujoco>
  <worldbody>
    <body name="pelvis" pos="0 0 1">
      <geom type="box" size="0.1 0.15 0.05" mass="10"/>
      {legs}
    </body>
  </worldbody>
</mujoco>
"""
_LEG = """
      <body name="{s}_thigh" pos="0 {y} -0.05">
        <joint name="{s}_hip" axis="0 1 0" range="-1 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.04"/>
        <body name="{s}_shank" pos="0 0 -0.4">
          <joint name="{s}_knee" axis="{knee}" range="-1 1"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03"/>
          <body name="{s}_foot" pos="0 0 -0.4">
            <joint name="{s}_ankle" axis="0 1 0" range="-1 1"/>
            <geom type="box" pos="0.03 0 -0.04" size="0.1 0.05 0.01"/>
          </body>
        </body>
      </body>
"""


def test_a_joint_whose_role_cannot_be_decided_is_named_with_the_line_to_write(
    tmp_path: Path,
) -> None:
    legs = _LEG.format(s="right", y=-0.1, knee="0 0.6 0.8") + _LEG.format(
        s="left", y=0.1, knee="0 1 0"
    )
    model = tmp_path / "oblique.xml"
    model.write_text(_OBLIQUE.format(legs=legs))
    with pytest.raises(SurveyError) as caught:
        survey_model(model)
    message = str(caught.value)
    assert "the role of joint right_knee" in message
    assert "[0.0, 0.6, 0.8]" in message and "more than 35 deg" in message
    assert '[legs] right = ["right_hip", "right_knee", "right_ankle"]' in message


# --- the values init chooses --------------------------------------------------------------


@pytest.mark.parametrize(("a", "b"), [(0.1, 0.01), (0.5, 0.35), (0.9, 0.5)])
def test_pd_roots_of_a_complex_pair_have_modulus_sqrt_of_one_minus_a(a: float, b: float) -> None:
    # z^2 - (2 - a - b) z + (1 - a): complex roots (here) have |z|^2 = 1 - a.
    assert (2 - a - b) ** 2 < 4 * (1 - a)
    assert pd_spectral_radius(a, b) == pytest.approx(math.sqrt(1 - a), rel=1e-12)


def test_pd_stability_ends_where_b_reaches_4_minus_2a() -> None:
    for a in (0.0, 0.5, 1.0, 1.5):
        assert pd_spectral_radius(a, 4 - 2 * a - 1e-6) < 1.0
        assert pd_spectral_radius(a, 4 - 2 * a + 1e-6) > 1.0
    assert pd_spectral_radius(A_MAX, B_MAX) < 0.75  # init's bounds: a wide margin


def test_a_sole_is_clipped_to_the_ankle_budget_and_widened_for_the_inset() -> None:
    leg = survey_model(fourier("gr1t2")).legs[0]
    ankle_x = leg.foot.ankle_m[0]
    size, pos, reason = _sole(leg, 0.06, 0.0)
    assert size == pytest.approx([0.12, 0.08, 0.02], abs=1e-4)  # toe and heel at 0.06 m
    assert pos[0] == pytest.approx(ankle_x, abs=1e-4)
    assert pos[2] == pytest.approx(-0.055 + 0.01, abs=1e-4)  # underside at the cylinders'
    assert "toe and heel clipped to 0.060 m" in reason and "widened" not in reason
    size, _, reason = _sole(leg, 0.2, 0.03)
    assert size == pytest.approx([0.24, 0.1, 0.02], abs=1e-4)  # 0.03 + 0.02 each side
    assert "clipped" not in reason and "widened to 0.100 m" in reason


def test_a_model_inside_a_package_is_named_by_package_and_path(tmp_path: Path) -> None:
    entry = model_entry(walker2d(), tmp_path / "w.toml")
    assert entry == '{ package = "gymnasium", path = "envs/mujoco/assets/walker2d_v5.xml" }'
    own = tmp_path / "models" / "mine.xml"
    own.parent.mkdir()
    own.write_text("<mujoco/>")
    assert model_entry(own, tmp_path / "robots" / "mine.toml") == '"../models/mine.xml"'


@pytest.fixture(scope="module")
def walker2d_draft(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("init") / "walker2d_init.toml"
    draft = draft_robot_file(walker2d(), out, "walker2d_init")
    out.write_text(draft.text)
    return out, draft.text


def test_every_value_init_chooses_carries_its_reason(walker2d_draft: tuple[Path, str]) -> None:
    _, text = walker2d_draft
    raw = tomllib.loads(text)
    chosen = [raw["walk"], raw["drive"]]
    for table in chosen:
        for key, value in table.items():
            if isinstance(value, dict) and "value" in value:
                assert value["source"].startswith("init: "), key
    assert set(raw["walk"]) >= {"com_height", "step_length", "step_period", "foot_lift"}
    assert raw["robot"]["planar"] is True
    # walker2d's hips only extend: init leans the trunk back.
    assert raw["walk"]["trunk_pitch"]["value"] < -20
    assert raw["drive"]["torque_limit"]["value"] == pytest.approx(100.0)


def test_init_refuses_to_overwrite_and_check_prints_the_needs(
    walker2d_draft: tuple[Path, str], capsys: pytest.CaptureFixture[str]
) -> None:
    path, text = walker2d_draft
    assert main(["robot", "init", str(walker2d()), "--out", str(path)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert path.read_text() == text
    assert main(["robot", "check", str(path), "--steps", "2", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["planned"] and summary["shortfalls"] == []
    joints = summary["joints"]
    assert set(joints) == {
        "thigh_joint", "leg_joint", "foot_joint",
        "thigh_left_joint", "leg_left_joint", "foot_left_joint",
    }  # fmt: skip
    for row in joints.values():
        assert 0 < row["peak_torque_nm"] <= 0.8 * row["limit_nm"]
        assert row["torque_ratio"] == pytest.approx(row["peak_torque_nm"] / row["limit_nm"])


def test_a_missing_model_is_one_line_and_status_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["robot", "init", str(tmp_path / "none.urdf"), "--out", "x.toml"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "an existing URDF or MJCF file" in err


def test_check_names_a_torque_the_plan_needs_over_the_limit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # GR1T2's file with its knees limited to 40 N*m: the walk needs about 70.
    text = (Path(__file__).parents[2] / "examples" / "robots" / "gr1t2.toml").read_text()
    fourier("gr1t2")
    text = text.replace('name = "gr1t2"', 'name = "gr1t2_weak"')
    text = text.replace(
        "[drive.right_ankle_pitch_joint]",
        "[drive.right_knee_pitch_joint]\ntorque_limit = 40\n\n[drive.right_ankle_pitch_joint]",
    )
    weak = tmp_path / "weak.toml"
    weak.write_text(text)
    assert main(["robot", "check", str(weak), "--steps", "2"]) == 2
    err = capsys.readouterr().err
    assert "right_knee_pitch_joint: the plan needs" in err and "of its 40.0 N*m limit" in err
    assert "torque_limit" in err


# --- the acceptance walks -----------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("which", ["walker2d", "gr1t2"])
def test_init_files_walk_ten_steps_with_no_edit(
    which: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    model = walker2d() if which == "walker2d" else fourier("gr1t2")
    out = tmp_path / f"{which}.toml"
    name = f"{which}_init"
    assert main(["robot", "init", str(model), "--out", str(out), "--name", name]) == 0
    capsys.readouterr()
    argv = ["walk", "--robot-file", str(out), "--robot", name, "--steps", "10"]
    argv += ["--no-video", "--out", str(tmp_path / "walk"), "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["verdict"]["status"] == "ok"
    assert summary["steps_completed"] == 10 and not summary["fell"]
    assert summary["zmp_rms_error_m"] < 0.04


@pytest.mark.slow
def test_a_robot_whose_motors_cannot_carry_it_is_refused_naming_the_joint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Fourier's GR1T1: hip roll motors of 48 N*m; every planned walk needs about 57 N*m there.
    out = tmp_path / "gr1t1.toml"
    assert main(["robot", "init", str(fourier("gr1t1")), "--out", str(out)]) == 2
    err = capsys.readouterr().err.splitlines()[-1]
    assert "no walk of gr1t1 fits its motors" in err
    assert "hip_roll_joint" in err and "of its 48.0 N*m limit" in err
    assert not out.exists()


# --- messages that say what to change -----------------------------------------------------


def test_a_planar_step_the_legs_cannot_follow_names_what_would_and_by_how_much(
    walker2d_draft: tuple[Path, str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _, text = walker2d_draft
    long_step = tmp_path / "long.toml"
    text = text.replace('name = "walker2d_init"', 'name = "walker2d_long"')
    long_step.write_text(
        text.replace("step_length = { value = 0.15", "step_length = { value = 0.45")
    )
    assert main(["gait", "file", str(long_step), "--steps", "4"]) == 2
    err = capsys.readouterr().err
    assert "none with step length 0.45 m, hip height 0.97 m" in err
    assert "one with step length 0.36 m (now 0.45 m)" in err
    upright = tmp_path / "upright.toml"
    text = text.replace('name = "walker2d_long"', 'name = "walker2d_upright"')
    upright.write_text(text.replace("trunk_pitch = { value = -35", "trunk_pitch = { value = 0"))
    assert main(["gait", "file", str(upright), "--steps", "4"]) == 2
    err = capsys.readouterr().err
    assert "no shorter step, lower hip, lower apex or other period alone makes one" in err
    assert "a trunk lean" in err


def test_an_ik_failure_names_the_joint_at_its_limit_and_the_entry_to_change(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # GR1T2's file with the ZMP under the ankles: its hips roll only 0.09 rad inwards.
    fourier("gr1t2")
    text = (Path(__file__).parents[2] / "examples" / "robots" / "gr1t2.toml").read_text()
    text = text.replace('name = "gr1t2"', 'name = "gr1t2_no_inset"')
    text = text.replace("zmp_inset = { value = 0.03", "zmp_inset = { value = 0.0")
    path = tmp_path / "no_inset.toml"
    path.write_text(text)
    assert main(["gait", "file", str(path), "--steps", "4"]) == 2
    err = capsys.readouterr().err
    assert "inverse kinematics did not converge" in err
    assert "hip_roll_joint at its" in err and "limit (" in err and "5.2 deg)" in err
    assert "[walk] zmp_inset" in err
