"""``biped gait planar6`` end to end: files, JSON, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from biped import __version__
from biped.cli.app import main
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.pattern import Planar6GaitParams


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"biped {__version__}"


def test_json_summary_matches_the_library(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["gait", "planar6", "--steps", "3", "--rate", "200", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams.load(steps=3, rate_hz=200.0))
    assert summary["samples"] == walk.joints.t.size
    assert summary["max_joint_speed_deg_s"] == pytest.approx(
        np.degrees(np.abs(walk.joints.dq).max()), rel=1e-12
    )
    assert summary["reach_margin_mm"] == pytest.approx(walk.summary.reach_margin_mm, rel=1e-12)
    assert set(summary["joints"]) == set(JOINTS)


def test_out_folder_holds_csv_plots_and_gif(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "walk"
    assert (
        main(
            [
                "gait",
                "planar6",
                "--steps",
                "2",
                "--step-period",
                "0.8",
                "--step-length",
                "0.3",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert "planar6 walk" in capsys.readouterr().out
    header = (out / "joints.csv").read_text().splitlines()[0].split(",")
    assert header == ["t"] + [f"q_{j}" for j in JOINTS] + [f"dq_{j}" for j in JOINTS]
    table = np.loadtxt(out / "joints.csv", delimiter=",", skiprows=1)
    walk = plan_walk(
        Planar6Params.load(),
        Planar6GaitParams.load(steps=2, period_s=0.8, step_length_m=0.3, rate_hz=100.0),
    )
    np.testing.assert_allclose(table[:, 1:7], walk.joints.q, rtol=0, atol=1e-15)
    np.testing.assert_allclose(table[:, 7:], walk.joints.dq, rtol=0, atol=1e-15)
    task = np.loadtxt(out / "task_space.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(task[:, 1:3], walk.pattern.pose.hip_xz, atol=1e-15)
    assert len(list((out / "plots").glob("*.png"))) == 13
    with Image.open(out / "walk.gif") as gif:
        assert gif.n_frames == pytest.approx(walk.joints.t[-1] * 20, abs=2)
    assert json.loads((out / "summary.json").read_text())["samples"] == walk.joints.t.size
    assert not list(out.glob(".*"))  # no temporary files left behind


def test_params_file_overrides_table_4_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    params = tmp_path / "robot.toml"
    params.write_text("[geometry]\nl1 = 0.32\nl2 = 0.32\n[gait]\nhip_height = 0.66\n")
    assert main(["gait", "planar6", "--steps", "2", "--params", str(params), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["samples"] == 221


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--step-length", "0.9"], "step_length = 0.9 is invalid: must be at most"),
        (["--toe-off-deg", "95"], "toe_off_angle"),
        (["--step-period", "-1"], "period = -1.0 is invalid"),
        (["--step-period", "1", "--period", "1"], "former name of --step-period"),
        (["--rate", "0"], "rate = 0.0 is invalid"),
        (["--steps", "x"], "--steps"),
        (["--hip-height", "0.9"], "cannot reach"),
        (["--params", "/nonexistent/robot.toml"], "parameter file"),
        (["--double-support-ratio", "0.7"], "T_d must end before T_m"),
    ],
)
def test_bad_input_gives_one_line_and_status_2(
    argv: list[str], fragment: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["gait", "planar6", "--steps", "2", *argv]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("biped: error:")
    assert fragment in lines[0]
    assert "Traceback" not in captured.err + captured.out


def test_period_still_works_as_the_former_name_of_step_period(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # Old scripts pass --period: the same plan as --step-period, with a note on stderr.
    assert main(["gait", "planar6", "--steps", "2", "--step-period", "0.8", "--json"]) == 0
    new = capsys.readouterr()
    assert main(["gait", "planar6", "--steps", "2", "--period", "0.8", "--json"]) == 0
    old = capsys.readouterr()
    planned = Planar6GaitParams.load(steps=2, period_s=0.8).plan_size().samples
    assert old.out == new.out and json.loads(new.out)["samples"] == planned != 221
    assert new.err == ""
    assert old.err == "biped: --period is deprecated; use --step-period\n"
    assert main(["gait", "planar6", "--help"]) == 0
    shown = capsys.readouterr().out
    assert "--step-period" in shown and "--period" not in shown.replace("--step-period", "")


def test_out_that_is_a_file_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "taken"
    blocker.write_text("not a folder")
    assert main(["gait", "planar6", "--steps", "2", "--out", str(blocker)]) == 2
    assert "--out" in capsys.readouterr().err
    assert blocker.read_text() == "not a folder"


@pytest.mark.parametrize("command", [["gait", "planar6", "--steps", "3"], ["zmp", "compare"]])
def test_an_output_folder_is_written_whole_or_refused(
    command: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan"
    out.mkdir()
    (out / "from_an_earlier_run.csv").write_text("1\n")
    extra = ["--no-plots", "--no-gif"] if command[0] == "gait" else []
    assert main([*command, *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--overwrite" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]
    assert main([*command, *extra, "--out", str(out), "--overwrite"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert "from_an_earlier_run.csv" not in names and names  # replaced whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]  # no temporary left


def test_an_output_folder_that_cannot_be_made_is_one_line(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["gait", "planar6", "--steps", "3", "--out", "/proc/biped-plan"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "biped: error: --out = '/proc/biped-plan' is invalid: must be a folder this user can "
        "write (No such file or directory)"
    ]


@pytest.mark.parametrize("robot", ["planar6", "spatial10"])
def test_too_few_steps_name_the_option_the_minimum_and_why(
    robot: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["gait", robot, "--steps", "1"]) == 2
    assert capsys.readouterr().err == (
        "biped: error: --steps = 1 is invalid: must be an integer >= 2 (a walk is at least a "
        "half step out of standstill and a closing half step)\n"
    )
