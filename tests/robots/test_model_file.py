"""Robot files: a URDF or MJCF plus the TOML that names its parts; bad input named in one line."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.robots import registry
from biped.robots.model_file.description import load_description
from biped.robots.model_file.file_robot import FileRobot

mujoco = pytest.importorskip("mujoco")

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"

# A two-legged toy in MJCF written here: hip, knee and ankle hinges about y, box feet.
_MJCF = """
<mujoco model="toy">
  <worldbody>
    <body name="pelvis" pos="0 0 1">
      <geom type="box" size="0.1 0.15 0.05" mass="5"/>
      {legs}
    </body>
  </worldbody>
</mujoco>
"""
_LEG = """
      <body name="{s}_thigh" pos="0 {y} 0">
        <joint name="{s}_hip" axis="0 1 0" range="-1 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03" mass="1"/>
        <body name="{s}_shank" pos="0 0 -0.4">
          <joint name="{s}_knee" axis="0 1 0" range="0 2"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03" mass="1"/>
          <body name="{s}_foot" pos="0 0 -0.4">
            <joint name="{s}_ankle" axis="0 1 0" range="-1 1"/>
            <geom name="{s}_sole" type="box" size="0.1 0.05 0.02" pos="0.03 0 -0.05" mass="0.5"/>
          </body>
        </body>
      </body>"""

_TOML = """
[robot]
name = "toy"
model = "toy.xml"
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
torque_limit = {{ value = 60, unit = "N*m" }}
kp = 200
kd = {{ value = 5, unit = "N*m*s/rad" }}

[walk]
com_height = {{ value = 85, unit = "cm" }}
step_length = 0.2
step_period = 1.0
double_support = {{ value = 200, unit = "ms" }}
foot_lift = 0.04
{extra}
"""


def _toy(tmp_path: Path, extra: str = "", replace: tuple[str, str] | None = None) -> Path:
    legs = _LEG.format(s="r", y=-0.1) + _LEG.format(s="l", y=0.1)
    (tmp_path / "toy.xml").write_text(_MJCF.format(legs=legs), encoding="utf-8")
    text = _TOML.format(extra=extra)
    if replace is not None:
        assert replace[0] in text
        text = text.replace(*replace)
    path = tmp_path / "toy.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_robot_file_reads_to_si_with_its_names(tmp_path: Path) -> None:
    desc = load_description(_toy(tmp_path))
    assert desc.name == "toy" and desc.planar and desc.trunk == "pelvis"
    assert desc.joints == ("r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle")
    assert desc.walk.com_height_m == pytest.approx(0.85, abs=1e-15)
    assert desc.walk.double_support_s == pytest.approx(0.2, abs=1e-15)
    drive = desc.drives["l_knee"]
    assert (drive.torque_limit_nm, drive.kp_nm_rad, drive.kd_nms_rad) == (60.0, 200.0, 5.0)
    assert desc.model_path == (tmp_path / "toy.xml").resolve()


def test_the_loader_adds_a_base_a_floor_and_motors_and_says_so(tmp_path: Path) -> None:
    robot = FileRobot.from_file(_toy(tmp_path))
    built = robot.built()
    assert built.names.base_joints == ("base_x", "base_z", "base_pitch")
    assert built.names.actuators == tuple(f"{j}_motor" for j in robot.joints)
    assert any(line.startswith("floor plane") for line in built.added)
    model = robot.model().compile()
    assert model.nu == 6 and model.opt.timestep == 1e-3
    for name in built.names.actuators:
        np.testing.assert_array_equal(model.actuator(name).ctrlrange, [-60.0, 60.0])
    # The trunk is raised so that at zero angles the soles touch the floor: their underside
    # is 0.8 m of legs + 0.07 m below the hip; the pelvis was at 1 m.
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    sole = model.geom("r_sole").id
    assert data.geom_xpos[sole][2] - 0.02 == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("limit_nm", [60.0, 20.0])
def test_a_files_torque_limit_replaces_the_models_effort_above_it_and_below(
    tmp_path: Path, limit_nm: float
) -> None:
    from biped.sim.torque_plant import TorquePlant

    path = _toy(tmp_path, replace=("value = 60,", f"value = {limit_nm:g},"))
    xml = (tmp_path / "toy.xml").read_text(encoding="utf-8")
    # The model's own effort limit, 30 N*m on every joint (what a URDF's effort becomes).
    (tmp_path / "toy.xml").write_text(
        xml.replace("<joint ", '<joint actuatorfrcrange="-30 30" '), encoding="utf-8"
    )
    robot = FileRobot.from_file(path)
    replaced = f"r_knee: torque limit {limit_nm:g} N*m from the robot file, in place of the "
    assert replaced + "model's effort limit 30 N*m" in robot.built().added
    model = robot.model().compile()
    plant = TorquePlant(model, robot.joints, robot.built().names.actuators, 1e-3)
    np.testing.assert_array_equal(plant.torque_limit_nm, np.full(6, limit_nm))
    plant.reset(np.zeros(6))
    commands = np.array([1e3, -1e3, 1e3, -1e3, 0.5 * limit_nm, -0.5 * limit_nm])
    plant.step(commands)
    # What MuJoCo applied to each joint: the file's limit, not the model's 30 N*m.
    applied = plant.data.qfrc_actuator[plant.dof_index]
    expected = np.clip(commands, -limit_nm, limit_nm)
    np.testing.assert_array_equal(applied, expected)
    np.testing.assert_array_equal(plant.torque_nm, expected)


def test_fk_of_ik_of_the_toy_is_the_identity(tmp_path: Path) -> None:
    robot = FileRobot.from_file(_toy(tmp_path))
    params = robot.parameters()
    q = robot.sample_joint_angles(params, np.random.default_rng(4), 30)
    again = robot.joint_angles(params, robot.task_pose(params, q))
    np.testing.assert_allclose(again, q, atol=robot.ik_tolerance_rad, rtol=0)


@pytest.mark.parametrize(
    ("replace", "message"),
    [
        (
            ('model = "toy.xml"', 'model = "none.xml"'),
            "robot.model = .*none.xml' is invalid: must be an existing URDF or MJCF file",
        ),
        (
            ('body = "pelvis"', 'body = "torso"'),
            "trunk.body = 'torso' is invalid: must be a body "
            "of the model: l_foot, l_shank, l_thigh, pelvis, r_foot",
        ),
        (
            ('"r_knee", "r_ankle"]', '"r_knee", "r_toe"]'),
            "legs.right = 'r_toe' is invalid: must be a joint of the model: l_ankle, l_hip",
        ),
        (
            ('["r_hip", "r_knee", "r_ankle"]', '["r_knee", "r_hip", "r_ankle"]'),
            "legs.right = .* "
            "is invalid: must be a chain from the trunk down: r_hip's body r_thigh is not below "
            "r_shank",
        ),
        (
            ('geom = "r_sole"', 'geom = "r_shoe"'),
            "feet.right.geom = 'r_shoe' is invalid: must be a geom of the model: l_sole, r_sole",
        ),
        (
            ("step_length = 0.2", 'step_length = { value = 20, unit = "deg" }'),
            "walk.step_length = 20 deg is invalid: must be a length in m, mm or cm",
        ),
        (("kp = 200", "kp = -1"), r"drive.kp = -1 N\*m/rad is invalid"),
        (('name = "toy"', 'name = "Toy Robot"'), "robot.name = 'Toy Robot' is invalid"),
        (
            ("planar = true", 'planar = "yes"'),
            "robot.planar = 'yes' is invalid: must be true or false",
        ),
        (
            ('double_support = { value = 200, unit = "ms" }', "double_support = 1.5"),
            "walk.double_support = 1.5 s is invalid: must be shorter than walk.step_period",
        ),
    ],
)
def test_bad_robot_files_are_named_in_one_line(
    tmp_path: Path, replace: tuple[str, str], message: str
) -> None:
    path = _toy(tmp_path, replace=replace)
    with pytest.raises(ValidationError, match=message) as error:
        FileRobot.from_file(path)
    assert "\n" not in str(error.value)


def test_a_stabilizer_section_reaches_the_parameters_with_its_source(tmp_path: Path) -> None:
    extra = (
        "[stabilizer]\nenabled = true\n"
        'dcm_time_constant = { value = 80, unit = "ms", source = "tuned" }\n'
    )
    robot = FileRobot.from_file(_toy(tmp_path, extra=extra))
    section = robot.parameters().section("stabilizer")
    assert section["enabled"].value == 1.0
    entry = section["dcm_time_constant"]
    assert entry.value == pytest.approx(0.08, abs=1e-15) and entry.unit == "ms"
    assert entry.source == "robot file toy.toml: tuned"
    assert section["com_gain"].value == 0.3  # the default of model_file.toml
    # A robot file without the section: the default, off.
    plain = FileRobot.from_file(_toy(tmp_path))
    assert plain.parameters().section("stabilizer")["enabled"].value == 0.0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            "[stabilizer]\ndcm_gain = 3",
            "stabilizer.dcm_gain = 'dcm_gain' is invalid: must be one of",
        ),
        ("[stabilizer]\nenabled = 1", "stabilizer.enabled = 1 is invalid: must be true or false"),
        (
            '[stabilizer]\nload_time = { value = 3, unit = "mm" }',
            "stabilizer.load_time = 3 mm is invalid: must be a time in s or ms",
        ),
    ],
)
def test_a_bad_stabilizer_entry_is_named(tmp_path: Path, extra: str, message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        FileRobot.from_file(_toy(tmp_path, extra=extra))


def test_a_model_mujoco_refuses_passes_its_message_on(tmp_path: Path) -> None:
    path = _toy(tmp_path)
    (tmp_path / "toy.xml").write_text("<mujoco><worldbody><body></mujoco>", encoding="utf-8")
    with pytest.raises(ValidationError, match=r"robot.model = .* must be a URDF or MJCF MuJoCo "
                       r"reads \(.*XML"):  # fmt: skip
        FileRobot.from_file(path)


def test_a_robot_file_joins_the_registry_for_the_session(tmp_path: Path) -> None:
    robot = registry.load_file(_toy(tmp_path))
    assert registry.get("toy") is robot and "toy" in registry.names()
    origin = registry.registered()["toy"].origin
    assert origin == f"robot file {tmp_path / 'toy.toml'}"
    taken = r"robot\.name = 'planar6' is invalid: must be a name not taken"
    with pytest.raises(ValidationError, match=taken):
        registry.load_file(_toy(tmp_path, replace=('name = "toy"', 'name = "planar6"')))


@pytest.mark.skipif(
    importlib.util.find_spec("fourier_robot_descriptions") is None,
    reason="the GR1T2 model comes with the 'models' extra (fourier-robot-descriptions)",
)
def test_gr1t2_takes_its_effort_limits_and_stands_on_the_floor() -> None:
    robot = FileRobot.from_file(EXAMPLES / "gr1t2.toml")
    model = robot.model().compile()
    # The URDF's effort limits: 135 N*m at the knees, 41.67 N*m at the ankles.
    np.testing.assert_allclose(model.actuator("left_knee_pitch_joint_motor").ctrlrange, [-135, 135])
    ankle = model.actuator("right_ankle_roll_joint_motor").ctrlrange
    np.testing.assert_allclose(ankle, [-41.67, 41.67])
    assert model.body_mass.sum() == pytest.approx(54.534, abs=1e-3)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    for sole in robot.built().names.soles:
        assert data.geom_xpos[model.geom(sole).id][2] == pytest.approx(0.01, abs=1e-5)


def test_robots_and_model_take_a_robot_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from biped.cli.app import main

    path = _toy(tmp_path, replace=('name = "toy"', 'name = "toy_cli"'))
    assert main(["robots", "--json", "--robot-file", str(path)]) == 0
    rows = {row["name"]: row for row in json.loads(capsys.readouterr().out)}
    assert rows["toy_cli"]["dof"] == 6 and rows["toy_cli"]["planar"] is True
    assert rows["toy_cli"]["origin"] == f"robot file {path}"
    out = tmp_path / "toy_model.xml"
    assert main(["model", "toy_cli", "--robot-file", str(path), "--out", str(out)]) == 0
    written = mujoco.MjModel.from_xml_path(str(out))
    assert written.nu == 6 and written.joint("base_pitch").type == 3  # a hinge
    assert main(["model", "toy_cli", "--robot-file", str(tmp_path / "none.toml")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(
        "robot file = '"
        + str(tmp_path / "none.toml")
        + "' is invalid: must be an existing TOML file"
    )


def test_a_model_in_a_package_not_installed_says_how_to_get_it(tmp_path: Path) -> None:
    model = 'model = { package = "no_such_models", path = "a.xml" }'
    path = _toy(tmp_path, replace=('model = "toy.xml"', model))
    with pytest.raises(ValidationError, match=r"robot\.model\.package = 'no_such_models' is "
                       r"invalid: must be an installed package \(pip install it; the examples' "
                       r"models come with pip install 'biped\[models\]'\)"):  # fmt: skip
        FileRobot.from_file(path)
