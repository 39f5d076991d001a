"""``biped robots`` and ``biped model``, and robots that other packages register."""

from __future__ import annotations

import json
from importlib.metadata import EntryPoint
from pathlib import Path

import numpy as np
import pytest

from biped.cli.app import main
from biped.robots import registry

mujoco = pytest.importorskip("mujoco")

_PLUGIN = """
from biped.robots.planar6.robot import Planar6Robot


class Clone(Planar6Robot):
    name = "planar6_clone"
    title = "a copy of planar6 registered by another package"


ROBOT = Clone()
NOT_A_ROBOT = 42


def broken():
    raise RuntimeError("boom")
"""


@pytest.fixture
def plugins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> list[EntryPoint]:
    """Entry points of the group biped.robots, as an installed package would declare them."""
    (tmp_path / "my_biped_plugin.py").write_text(_PLUGIN, encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    points: list[EntryPoint] = []
    monkeypatch.setattr(registry, "entry_points", lambda group: list(points))
    registry._load.cache_clear()
    yield points
    registry._load.cache_clear()


def test_robots_lists_both_reference_robots(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robots", "--json"]) == 0
    rows = {row["name"]: row for row in json.loads(capsys.readouterr().out)}
    assert rows["planar6"]["dof"] == 6 and rows["planar6"]["planar"] is True
    assert rows["spatial10"]["dof"] == 10 and rows["spatial10"]["joints"][0] == "r_ankle_pitch"
    assert "walk --hung" in rows["planar6"]["experiments"]
    assert rows["spatial10"]["origin"] == "built-in (biped.robots.spatial10)"
    assert main(["robots"]) == 0
    text = capsys.readouterr().out
    # Piped (as here), each robot is its head line and one whole line a field, none wrapped.
    from biped.cli.robots import _FIELDS

    assert len(text.splitlines()) == 2 * (1 + len(_FIELDS))
    assert "planar6  (6 joints, planar)" in text


def test_a_robot_another_package_registers_is_found(
    plugins: list[EntryPoint], capsys: pytest.CaptureFixture[str]
) -> None:
    plugins.append(EntryPoint("clone", "my_biped_plugin:ROBOT", registry.ENTRY_POINT_GROUP))
    assert registry.names() == ("planar6", "spatial10", "planar6_clone")
    assert main(["robots", "--json"]) == 0
    rows = {row["name"]: row for row in json.loads(capsys.readouterr().out)}
    assert rows["planar6_clone"]["origin"].startswith("entry point clone = my_biped_plugin:ROBOT")


def test_a_broken_plugin_is_named_and_hides_no_other_robot(
    plugins: list[EntryPoint], capsys: pytest.CaptureFixture[str]
) -> None:
    group = registry.ENTRY_POINT_GROUP
    plugins.extend(
        [
            EntryPoint("boom", "my_biped_plugin:broken_robot", group),
            EntryPoint("number", "my_biped_plugin:NOT_A_ROBOT", group),
            EntryPoint("missing", "no_such_module_here:ROBOT", group),
            EntryPoint("twin", "biped.robots.planar6.robot:ROBOT", group),
        ]
    )
    assert registry.names() == ("planar6", "spatial10")
    messages = [str(f) for f in registry.failures()]
    assert len(messages) == 4
    assert "AttributeError" in messages[0] and "entry point boom" in messages[0]
    assert "ROBOT is a int, not a biped Robot" in messages[1]
    assert "ModuleNotFoundError" in messages[2]
    assert "the name 'planar6' is taken by built-in (biped.robots.planar6)" in messages[3]
    assert main(["robots"]) == 0
    assert capsys.readouterr().err.count("biped: warning: robot plug-in") == 4


def test_model_writes_mjcf_that_compiles_to_the_runs_model(tmp_path: Path) -> None:
    for robot, flag, njnt in (
        ("planar6", [], 9),
        ("planar6", ["--hung"], 7),
        ("spatial10", [], 11),
        ("spatial10", ["--stand"], 10),
    ):
        out = tmp_path / f"{robot}{''.join(flag)}.xml"
        assert main(["model", robot, *flag, "--out", str(out)]) == 0
        model = mujoco.MjModel.from_xml_path(str(out))
        assert model.njnt == njnt, (robot, flag)
        variant = flag[0][2:] if flag else None
        run = registry.get(robot).model(variant).compile()
        # The very model a run compiles: every number to the last bit.
        for name in (
            "body_pos",
            "body_mass",
            "body_inertia",
            "jnt_range",
            "dof_armature",
            "dof_damping",
            "dof_frictionloss",
            "geom_size",
            "geom_friction",
        ):
            np.testing.assert_array_equal(getattr(model, name), getattr(run, name), name)


def test_model_with_params_uses_them(tmp_path: Path) -> None:
    params = tmp_path / "long.toml"
    params.write_text('[geometry]\nl1 = { value = 330, unit = "mm" }\n', encoding="utf-8")
    out = tmp_path / "long.xml"
    assert main(["model", "spatial10", "--params", str(params), "--out", str(out)]) == 0
    assert main(["model", "spatial10", "--out", str(tmp_path / "default.xml")]) == 0
    long, default = (mujoco.MjModel.from_xml_path(str(p)) for p in (out, tmp_path / "default.xml"))
    foot = mujoco.mj_name2id(long, mujoco.mjtObj.mjOBJ_BODY, "r_foot")
    assert long.body_pos[foot][2] != pytest.approx(default.body_pos[foot][2])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["model", "walker"], "robot = 'walker' is invalid: must be one of planar6, spatial10"),
        (["model", "spatial10", "--hung"], "--hung: spatial10 has no hung model (its models:"),
        (["model", "planar6", "--stand"], "--stand: planar6 has no stand model"),
        (["model", "planar6", "--hung", "--stand"], "at most one of them"),
    ],
)
def test_model_refuses_bad_input_in_one_line(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_model_keeps_an_existing_file_unless_told(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "model.xml"
    out.write_text("mine", encoding="utf-8")
    assert main(["model", "planar6", "--out", str(out)]) == 2
    assert out.read_text(encoding="utf-8") == "mine"
    assert main(["model", "planar6", "--out", str(out), "--overwrite"]) == 0
    assert out.read_text(encoding="utf-8").startswith("<mujoco")
