"""``biped gait file``: a robot file's walk planned, not simulated; its files equal its plan.

The two example robot files read their models from the ``models`` extra's wheels; each test
that needs one skips, saying so, where it is absent.
"""

from __future__ import annotations

import importlib.util
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from biped.cli.app import main
from biped.robots import registry

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"

NEEDS_GR1T2 = pytest.mark.skipif(
    importlib.util.find_spec("fourier_robot_descriptions") is None,
    reason="the GR1T2 model comes with the 'models' extra (fourier-robot-descriptions)",
)
NEEDS_WALKER2D = pytest.mark.skipif(
    importlib.util.find_spec("gymnasium") is None,
    reason="the walker2d model comes with the 'models' extra (gymnasium)",
)


@pytest.fixture(autouse=True)
def _registry_as_it_was() -> Iterator[None]:
    """The robot files a test loads leave the registry (they join it for the process)."""
    robots = registry._load()[0]
    before = dict(robots)
    yield
    robots.clear()
    robots.update(before)


def _planned(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """Record the plan the command makes (the command imports the planner when it runs)."""
    from biped.robots.model_file import gait_plan

    plans: list[Any] = []
    plan = gait_plan.plan_file_gait

    def recording(*args: Any) -> Any:
        plans.append(plan(*args))
        return plans[-1]

    monkeypatch.setattr(gait_plan, "plan_file_gait", recording)
    return plans


def _csv(path: Path) -> tuple[list[str], np.ndarray]:
    header = path.read_text().splitlines()[0].split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def _check_files(out: Path, planned: Any, printed: dict[str, Any]) -> dict[str, Any]:
    """The CSV columns are the plan's arrays, the summary its numbers; returns the summary."""
    joints = planned.joints
    header, table = _csv(out / "joints.csv")
    names = list(joints.joints)
    assert header == ["t", *(f"q_{j}" for j in names), *(f"dq_{j}" for j in names)]
    # %.17g round-trips every float exactly.
    np.testing.assert_array_equal(table[:, 0], joints.t)
    np.testing.assert_array_equal(table[:, 1 : 1 + len(names)], joints.q)
    np.testing.assert_array_equal(table[:, 1 + len(names) :], joints.dq)
    header, table = _csv(out / "com_zmp.csv")
    assert header[:7] == ["t", "com_x", "com_y", "com_z", "zmp_x", "zmp_y", "stability_margin"]
    np.testing.assert_array_equal(table[:, 1:4], planned.com_m)
    np.testing.assert_array_equal(table[:, 4:6], planned.zmp_m)
    np.testing.assert_array_equal(table[:, 6], planned.margin_m)
    summary = json.loads((out / "summary.json").read_text())
    assert summary == planned.summary()
    assert {k: v for k, v in printed.items() if k != "files"} == summary
    assert summary["samples"] == joints.t.shape[0]
    assert summary["duration_s"] == float(joints.t[-1])
    assert summary["min_planned_margin_m"] == float(planned.margin_m.min())
    assert summary["plan_wall_s"] == planned.plan.plan_wall_s
    for name in ("joints.png", "zmp.png"):
        assert (out / "plots" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(printed["files"]) == sorted(str(p) for p in out.rglob("*") if p.is_file())
    return summary


@NEEDS_GR1T2
@pytest.mark.slow
def test_gr1t2_plan_files_are_its_plan(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    plans = _planned(monkeypatch)
    out = tmp_path / "gr1t2"
    args = ["gait", "file", str(EXAMPLES / "gr1t2.toml"), "--robot", "gr1t2", "--steps", "2"]
    assert main([*args, "--out", str(out), "--json"]) == 0
    (planned,) = plans
    summary = _check_files(out, planned, json.loads(capsys.readouterr().out))
    plan = planned.plan
    assert summary["planar"] is False and summary["steps"] == 2
    assert summary["ik_ms_per_sample"] == 1000.0 * plan.ik_time_per_sample_s
    assert summary["ik_samples"] == plan.ik_index.shape[0]
    # The plan's own tolerance (issue 11): every IK sample within 1e-4 m and 1e-3 rad.
    assert summary["ik_max_position_residual_m"] <= 1e-4
    assert summary["ik_max_orientation_residual_rad"] <= 1e-3
    # 1 s holds before and after, 2 steps of the file's 0.8 s, the closing 0.2 s double
    # support: 3.8 s at 1 kHz.
    assert summary["samples"] == 3801 and summary["duration_s"] == pytest.approx(3.8, abs=1e-12)
    # The COM from the model's kinematics holds the pattern's height to the IK's tolerance.
    np.testing.assert_allclose(planned.com_m[:, 2], 0.8, atol=1e-4)
    np.testing.assert_allclose(planned.com_m[:, :2], plan.com.com, atol=1e-4)
    assert all(0.5 < ratio < 1.0 for ratio in summary["reach_ratio"])


@NEEDS_WALKER2D
@pytest.mark.slow
def test_walker2d_plan_files_are_its_plan(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    plans = _planned(monkeypatch)
    out = tmp_path / "walker2d"
    args = ["gait", "file", str(EXAMPLES / "walker2d.toml"), "--steps", "3"]
    assert main([*args, "--step-length", "0.12", "--out", str(out), "--json"]) == 0
    (planned,) = plans
    summary = _check_files(out, planned, json.loads(capsys.readouterr().out))
    plan = planned.plan
    assert summary["planar"] is True and summary["steps"] == 3
    assert summary["step_length_m"] == 0.12
    assert summary["x_sd_ratio"] == plan.gait.x_sd_ratio
    assert "ik_ms_per_sample" not in summary  # analytic IK: nothing to time per sample
    np.testing.assert_array_equal(planned.zmp_m[:, 0], plan.zmp.zmp_x_m)
    # A planar walk: the COM stays in its plane.
    assert np.ptp(planned.com_m[:, 1]) == 0.0
    # The reach from the model's joint anchors is the pattern's hip-to-ankle distance over
    # thigh + shank (walker2d's legs are straight at its reference pose).
    pose, legs = plan.pattern.pose, plan.legs
    for side, ankle in enumerate((pose.right_ankle_xz, pose.left_ankle_xz)):
        span = np.linalg.norm(pose.hip_xz - ankle, axis=1).max()
        length = legs.thigh_m[side] + legs.shank_m[side]
        assert summary["reach_ratio"][side] == pytest.approx(span / length, abs=1e-9)
    assert all(0.5 < ratio <= 1.0 for ratio in summary["reach_ratio"])


def _refused(args: list[str], out: Path, capsys: pytest.CaptureFixture[str]) -> str:
    assert main([*args, "--out", str(out)]) == 2
    assert not out.exists()
    assert [p for p in out.parent.iterdir() if p.name.startswith(out.name)] == []
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    return err


def test_a_missing_robot_file_is_refused_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "none.toml"
    err = _refused(["gait", "file", str(missing)], tmp_path / "out", capsys)
    assert err.endswith(f"robot file = '{missing}' is invalid: must be an existing TOML file")


@NEEDS_WALKER2D
def test_bad_options_are_refused_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    walker = ["gait", "file", str(EXAMPLES / "walker2d.toml")]
    err = _refused([*walker, "--robot", "gr1t2"], tmp_path / "a", capsys)
    must = "must be the robot of walker2d.toml, walker2d"
    assert err.endswith(f"--robot = 'gr1t2' is invalid: {must}")
    err = _refused([*walker, "--steps", "1"], tmp_path / "b", capsys)
    assert err.endswith(
        "--steps = 1 is invalid: must be an integer >= 2 (a walk is at least a half step out "
        "of standstill and a closing half step)"
    )
    full = tmp_path / "full"
    full.mkdir()
    (full / "keep.txt").write_text("mine")
    assert main([*walker, "--out", str(full)]) == 2
    assert [p.name for p in full.iterdir()] == ["keep.txt"]


@NEEDS_WALKER2D
@pytest.mark.slow
def test_a_step_walker2d_cannot_reach_names_the_longest_that_fits(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["gait", "file", str(EXAMPLES / "walker2d.toml"), "--steps", "2"]
    err = _refused([*args, "--step-length", "0.8"], tmp_path / "out", capsys)
    assert "step_length = 0.8 is invalid: must be at most 0.5196 m for these legs" in err


@NEEDS_GR1T2
@pytest.mark.slow
def test_a_step_gr1t2_cannot_reach_names_the_sample(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["gait", "file", str(EXAMPLES / "gr1t2.toml"), "--steps", "2"]
    err = _refused([*args, "--step-length", "0.9"], tmp_path / "out", capsys)
    assert "inverse kinematics did not converge at sample" in err
    assert "shorten the step (step_length 0.9 m)" in err
