"""A robot's own commands come from its package through the registry (``biped gait NAME``)."""

from __future__ import annotations

from collections.abc import Iterator
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from biped.cli.app import app, gait_app, robot_app
from biped.cli.robot_commands import robot_commands
from biped.robots import registry

_PLUGIN = """
from biped.robots.planar6.robot import Planar6Robot


class WithGait(Planar6Robot):
    name = "with_gait"
    cli_module = "my_commands_plugin"


class Missing(Planar6Robot):
    name = "missing_commands"
    cli_module = "no_such_commands_module"


class OtherGroup(Planar6Robot):
    name = "other_group"
    cli_module = "my_commands_plugin_dance"


class Bare(Planar6Robot):
    name = "bare"
    cli_module = None


class Taken(Planar6Robot):
    name = "taken"
    cli_module = "biped.robots.planar6.cli"


WITH_GAIT, MISSING, OTHER_GROUP, BARE = WithGait(), Missing(), OtherGroup(), Bare()
TAKEN = Taken()
"""


@pytest.fixture
def plugins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[list[EntryPoint]]:
    (tmp_path / "my_commands_plugin_robots.py").write_text(_PLUGIN, encoding="utf-8")
    (tmp_path / "my_commands_plugin.py").write_text(
        "def gait():\n    pass\n\n\nCOMMANDS = {('gait', 'with_gait'): gait, ('hop',): gait}\n",
        encoding="utf-8",
    )
    (tmp_path / "my_commands_plugin_dance.py").write_text(
        "COMMANDS = {('dance', 'other_group'): print}\n", encoding="utf-8"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    points: list[EntryPoint] = []
    monkeypatch.setattr(registry, "entry_points", lambda group: list(points))
    registry._load.cache_clear()
    yield points
    registry._load.cache_clear()


def test_every_registered_robot_has_its_gait_command() -> None:
    registered = [command.name for command in gait_app.registered_commands]
    assert list(registry.names()) == ["planar6", "spatial10"]
    # Then robot files' own: biped gait file ROBOT_FILE.
    assert registered == ["planar6", "spatial10", "file"]
    assert "latency" in [command.name for command in app.registered_commands]
    assert [command.name for command in robot_app.registered_commands] == ["init", "check"]


def test_a_plugins_commands_are_found_and_a_broken_one_is_left_out(
    plugins: list[EntryPoint], capsys: pytest.CaptureFixture[str]
) -> None:
    group = registry.ENTRY_POINT_GROUP
    for name in ("WITH_GAIT", "MISSING", "OTHER_GROUP", "BARE", "TAKEN"):
        plugins.append(EntryPoint(name.lower(), f"my_commands_plugin_robots:{name}", group))
    found = robot_commands(("gait", "robot"), {("run",)})
    assert list(found) == [
        ("gait", "planar6"),
        ("latency",),
        ("gait", "spatial10"),
        ("gait", "with_gait"),
        ("hop",),
        ("gait", "file"),
        ("robot", "init"),
        ("robot", "check"),
    ]
    assert found[("gait", "with_gait")].__module__ == "my_commands_plugin"
    warnings = capsys.readouterr().err.splitlines()
    assert len(warnings) == 3
    assert "no_such_commands_module (commands of robot missing_commands)" in warnings[0]
    assert "ModuleNotFoundError" in warnings[0]
    assert "no group 'dance'; one of gait, robot" in warnings[1]
    assert "(commands of robot taken)" in warnings[2]
    assert "the command biped gait planar6 is taken" in warnings[2]


def test_a_robot_may_not_take_a_command_biped_has(
    plugins: list[EntryPoint], capsys: pytest.CaptureFixture[str]
) -> None:
    assert ("latency",) not in robot_commands(("gait",), {("latency",)})
    assert "the command biped latency is taken" in capsys.readouterr().err
