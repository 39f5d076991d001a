"""A robot-file biped that falls says so, as the built-ins do: exit status 4, ``fell`` in the
summary and ``--json`` with the time, the step under way and the foot it moves, the most
saturated joint, and a finished report folder.

Each robot walks 2 steps with its drive's torque limit cut to 10 N*m (walker2d, planar) or
40 N*m (GR1T2, 3D): enough to stand, too little to walk, so a joint saturates and the robot
falls within its first step. The plan's feed-forward torque is then over a limit, which the
walk refuses before simulating (checked here too); ``--force`` simulates it.
"""

from __future__ import annotations

import csv
import importlib.util
import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"

pytestmark = pytest.mark.slow


@pytest.fixture(autouse=True)
def _registry_as_it_was() -> Iterator[None]:
    """The robot files a test loads leave the registry (they join it for the process)."""
    from biped.robots import registry

    robots = registry._load()[0]
    before = dict(robots)
    yield
    robots.clear()
    robots.update(before)


def _weak(tmp_path: Path, example: str, limit_nm: float) -> Path:
    """The example robot file with every leg joint's torque limit set to ``limit_nm``."""
    text = (EXAMPLES / example).read_text(encoding="utf-8")
    head, rest = text.split("[drive]\n", 1)
    # Kept below any [drive.<joint>] table, which takes [drive]'s limit.
    kept = [line for line in rest.splitlines(keepends=True) if not line.startswith("torque_limit")]
    path = tmp_path / example
    path.write_text(f"{head}[drive]\ntorque_limit = {limit_nm:g}\n{''.join(kept)}", "utf-8")
    return path


def _fall(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], example: str, robot: str, limit_nm: float
) -> tuple[dict[str, object], str, Path]:
    """Walk 2 steps by the CLI with ``--json``: the summary printed, stderr, the folder."""
    from biped.cli.app import main

    out = tmp_path / "out"
    args = ["walk", "--robot-file", str(_weak(tmp_path, example, limit_nm)), "--robot", robot]
    status = main(
        [*args, "--steps", "2", "--video", "none", "--json", "--out", str(out), "--force"]
    )
    printed = capsys.readouterr()
    assert status == 4, printed.err
    return json.loads(printed.out), printed.err.strip(), out


def _check_report(
    summary: dict[str, object], error: str, out: Path, robot_file: str, limit_nm: float
) -> None:
    """What every fall of a robot file reports (module notes)."""
    assert summary["fell"] is True and summary["verdict"]["status"] == "fell"  # type: ignore[index]
    time_s, step, foot = summary["fall_time_s"], summary["fall_step"], summary["fall_foot"]
    assert isinstance(time_s, float) and 0.0 < time_s == summary["sim_time_s"]
    assert round(time_s / 0.01) == pytest.approx(time_s / 0.01, abs=1e-9)  # a logged sample
    assert step == summary["steps_completed"] + 1  # type: ignore[operator]
    assert foot in ("right", "left")
    # The most saturated joint, named, at its limit for part of the walk.
    shares = summary["saturated_pct"]
    assert isinstance(shares, dict)
    joint = summary["most_saturated_joint"]
    assert joint == max(shares, key=shares.__getitem__) and shares[joint] > 0.0
    # The one-line message printed and kept in the summary says all of it.
    assert error.count("\n") == 0 and error == f"biped: {summary['error']}"
    assert f"fell at t = {time_s:.2f} s ({summary['fall_reason']})" in error
    assert f"in step {step}, which moves the {foot} foot" in error
    assert f"most saturated joint: {joint} ({shares[joint]:.1f} % of the time" in error
    # The folder is finished under its own name: nothing beside it but the robot file.
    assert sorted(p.name for p in out.parent.iterdir()) == sorted([out.name, robot_file])
    for name in ("summary.json", "summary.md", "index.html", "parameters.json", "log.csv"):
        assert (out / name).is_file(), name
    assert json.loads((out / "summary.json").read_text(encoding="utf-8")) == summary
    page = (out / "summary.md").read_text(encoding="utf-8")
    assert f"**Verdict: fell** — it fell at t = {time_s:.2f} s" in page
    assert f"in step {step}, which moves the {foot} foot." in page
    # The torques logged are those applied: never past the limit, at it when saturated.
    with (out / "log.csv").open(encoding="utf-8") as stream:
        rows = list(csv.DictReader(stream))
    torques = np.array([[float(r[f"{j}_torque_nm"]) for j in shares] for r in rows])
    assert np.abs(torques).max() <= limit_nm
    assert np.abs(torques[:, list(shares).index(joint)]).max() == limit_nm


@pytest.mark.skipif(
    importlib.util.find_spec("gymnasium") is None,
    reason="the walker2d model comes with the 'models' extra (gymnasium)",
)
def test_a_planar_robot_file_that_falls_says_when_in_which_step_and_why(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    summary, error, out = _fall(tmp_path, capsys, "walker2d.toml", "walker2d", 10.0)
    _check_report(summary, error, out, "walker2d.toml", 10.0)
    assert summary["robot"] == "walker2d" and summary["steps_planned"] == 2
    # It falls in the first step (0.53 s here), which moves the right foot (seed 000's
    # pattern starts on the right).
    assert (summary["fall_step"], summary["fall_foot"]) == (1, "right")


@pytest.mark.skipif(
    importlib.util.find_spec("fourier_robot_descriptions") is None,
    reason="the GR1T2 model comes with the 'models' extra (fourier-robot-descriptions)",
)
def test_a_3d_robot_file_that_falls_says_when_in_which_step_and_why(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    summary, error, out = _fall(tmp_path, capsys, "gr1t2.toml", "gr1t2", 40.0)
    _check_report(summary, error, out, "gr1t2.toml", 40.0)
    assert summary["robot"] == "gr1t2" and summary["steps_planned"] == 2
    # It falls in the first swing (1.2 to 1.8 s; 1.74 s here), on the right foot (the
    # plan's footprint 1): the left foot is moving.
    assert (summary["fall_step"], summary["fall_foot"]) == (1, "left")
    assert summary["fall_time_s"] < 1.8  # type: ignore[operator]


@pytest.mark.parametrize(
    ("example", "robot", "limit_nm", "joint", "peak_nm", "inset"),
    [
        pytest.param(
            "walker2d.toml",
            "walker2d",
            25.0,
            "foot_joint",
            30.4,
            "",
            marks=pytest.mark.skipif(
                importlib.util.find_spec("gymnasium") is None,
                reason="the walker2d model comes with the 'models' extra (gymnasium)",
            ),
        ),
        pytest.param(
            "gr1t2.toml",
            "gr1t2",
            40.0,
            "right_knee_pitch_joint",
            68.8,
            ", for an ankle a larger [walk] zmp_inset",
            marks=pytest.mark.skipif(
                importlib.util.find_spec("fourier_robot_descriptions") is None,
                reason="the GR1T2 model comes with the 'models' extra (fourier-robot-descriptions)",
            ),
        ),
    ],
)
def test_a_plan_over_a_torque_limit_is_refused_before_simulating(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    example: str,
    robot: str,
    limit_nm: float,
    joint: str,
    peak_nm: float,
    inset: str,
) -> None:
    from biped.cli.app import main
    from biped.sim import walk_runner

    def simulated(*args: object, **kwargs: object) -> None:
        raise AssertionError("the refused walk was simulated")

    # Nothing may be simulated: the refusal comes after the plan, before the episode.
    monkeypatch.setattr(walk_runner, "run_episode", simulated)
    out = tmp_path / "out"
    args = ["walk", "--robot-file", str(_weak(tmp_path, example, limit_nm)), "--robot", robot]
    status = main([*args, "--steps", "2", "--video", "none", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert status == 2
    # The joint most over its limit (with one limit for all, the one of largest peak: GR1T2's
    # knee, not its hip roll), its 2-step plan's peak, the limit, what to change; one line.
    ratio = round(100 * peak_nm / limit_nm)
    assert err == (
        f"biped: error: {robot}'s plan needs {peak_nm:.1f} N*m of {joint}, over its "
        f"{limit_nm:.1f} N*m torque limit ({ratio} %): plan less (a longer --step-period, a "
        f"shorter --step-length, another [walk] com_height{inset}), or raise "
        f"[drive.{joint}] torque_limit if the motor can; --force goes on with it anyway"
    )
    # No report folder, finished or not: nothing beside the robot file.
    assert sorted(p.name for p in tmp_path.iterdir()) == [example]
