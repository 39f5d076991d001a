"""The help names every robot by what it is and shows the values an option takes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import get_args

import pytest

from biped.actuation.pid import GAIN_SETS
from biped.cli.app import main
from biped.gait.swing import SwingProfile
from biped.hw.emulator import PLANTS
from biped.robots import registry
from biped.robots.hardware import FIRMWARES
from biped.robots.planar6.pattern import FootSpline


def _help(capsys: pytest.CaptureFixture[str], *command: str) -> str:
    assert main([*command, "--help"]) == 0
    # One line per option: the help wraps long lines.
    return " ".join(capsys.readouterr().out.split())


def test_the_description_says_what_each_robot_is_and_where_it_comes_from(
    capsys: pytest.CaptureFixture[str],
) -> None:
    text = _help(capsys)
    for name, entry in registry.registered().items():
        robot = entry.robot
        assert f"{name} {robot.title} {robot.source}" in text


@pytest.mark.parametrize(
    ("command", "option", "values"),
    [
        (
            ("walk",),
            "--robot",
            [n for n in registry.names() if "walk" in registry.get(n).experiments],
        ),
        (("emulate",), "--plant", PLANTS),
        (("emulate",), "--firmware", FIRMWARES),
        (("latency",), "--controller", GAIN_SETS),
        (("gait", "planar6"), "--foot-spline", get_args(FootSpline)),
        (("gait", "spatial10"), "--swing-profile", tuple(SwingProfile)),
    ],
)
def test_an_option_with_a_fixed_set_shows_it(
    command: tuple[str, ...],
    option: str,
    values: Sequence[str],
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert f"{option} <{'|'.join(values)}>" in _help(capsys, *command)


@pytest.mark.parametrize("group", [[], ["gait"], ["motor"]])
def test_no_command_prints_the_help_without_an_error_prefix_and_exits_2(
    group: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    # The help a --help prints (status 0, stdout), here on stderr with status 2: a command
    # line without its command did nothing that was asked.
    assert main([*group, "--help"]) == 0
    shown = capsys.readouterr().out
    assert main(group) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == shown
    assert captured.err.startswith(f"Usage: biped {' '.join(group)}".rstrip() + " [OPTIONS]")
    assert "error" not in captured.err.splitlines()[0]
