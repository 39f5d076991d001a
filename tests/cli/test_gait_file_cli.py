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


def _independent_torques(planned: Any) -> np.ndarray:
    """walker2d's plan torques from the mass matrix, the bias and the feet's Jacobians.

    Not the walk's path (``mj_inverse`` on a contact-free copy): here the generalised force
    is M(q)·q̈ + c(q, q̇) − passive (``mj_fullM``, ``mj_rne``, ``qfrc_passive`` of the walk
    model; no constraint force enters them), every 10th sample and the last, as the walk
    computes it. The feet down carry the base's three components (x, z, pitch) with wrenches
    (F_x, F_z, M_y at each foot body's origin) of least Σ |F|² / w, w a foot's share: 1 in
    single support, in double support the front foot's the planned ZMP's place between the
    ankles (clipped to 2..98 %; half each side by side); the joints give the rest,
    f − Σ Jᵀ·F.
    """
    import mujoco

    robot = registry.get("walker2d")
    experiment = robot.walk_experiments()["free"]  # type: ignore[attr-defined]
    walk, _ = experiment.walk_model(robot.parameters())  # type: ignore[attr-defined]
    model = walk.model
    data = mujoco.MjData(model)
    # The planar base: slide x, slide z, pitch hinge, dofs 0..2.
    assert [int(model.jnt_type[j]) for j in range(3)] == [2, 2, 3]
    plan = planned.plan
    rows, pose, zmp = plan.rows, plan.pattern.pose, plan.zmp
    ankles = (pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0])
    dofs = [int(model.jnt_dofadr[model.joint(j).id]) for j in planned.joints.joints]
    feet = [int(model.body(f).id) for f in walk.names.feet]
    n = rows.qpos.shape[0]
    samples = sorted({*range(0, n, 10), n - 1})
    mass, bias = np.zeros((model.nv, model.nv)), np.zeros(model.nv)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    out = np.empty((len(samples), len(dofs)))
    for row, k in enumerate(samples):
        data.qpos[:], data.qvel[:] = rows.qpos[k], rows.qvel[k]
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, mass)
        mujoco.mj_rne(model, data, 0, bias)
        force = mass @ rows.qacc[k] + bias - data.qfrc_passive
        down = zmp.feet_down[k]
        share = np.where(down, 1.0, 0.0)
        if down.all():
            rear, front = sorted((0, 1), key=lambda f: ankles[f][k])
            span = ankles[front][k] - ankles[rear][k]
            # Feet side by side (standing): half each.
            along = (zmp.zmp_x_m[k] - ankles[rear][k]) / span if span > 1e-6 else 0.5
            share[front] = np.clip(along, 0.02, 0.98)
            share[rear] = 1.0 - share[front]
        # The feet's wrenches of least Σ |F|² / w that carry the base: with G = F / √w,
        # the least-norm G of Σ √w·J_baseᵀ·G = f_base (the pseudo-inverse's).
        jacs = []
        for body in feet:
            mujoco.mj_jacBody(model, data, jacp, jacr, body)
            jacs.append(np.vstack([jacp[[0, 2]], jacr[[1]]]))
        on = [f for f in (0, 1) if share[f] > 0.0]
        scaled = np.hstack([np.sqrt(share[f]) * jacs[f][:, :3].T for f in on])
        g = np.linalg.pinv(scaled) @ force[:3]
        carried = force.copy()
        for i, f in enumerate(on):
            carried -= jacs[f].T @ (np.sqrt(share[f]) * g[3 * i : 3 * i + 3])
        np.testing.assert_allclose(carried[:3], 0.0, atol=1e-6)  # the base is carried
        out[row] = carried[dofs]
    return out


@NEEDS_WALKER2D
@pytest.mark.slow
def test_walker2d_peak_torques_are_an_independent_inverse_dynamics(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    plans = _planned(monkeypatch)
    out = tmp_path / "walker2d"
    args = ["gait", "file", str(EXAMPLES / "walker2d.toml"), "--steps", "2"]
    assert main([*args, "--out", str(out), "--json"]) == 0
    (planned,) = plans
    printed = json.loads(capsys.readouterr().out)
    summary = json.loads((out / "summary.json").read_text())
    independent = _independent_torques(planned)
    # Linear between the samples: the peak of every sample is the peak of these.
    peaks = np.abs(independent).max(axis=0)
    for j, name in enumerate(planned.joints.joints):
        row = summary["joints"][name]
        assert row == printed["joints"][name]
        assert row["peak_torque_nm"] == pytest.approx(peaks[j], rel=1e-9, abs=1e-9)
        assert row["torque_limit_nm"] == 100.0  # walker2d.toml [drive] torque_limit
        assert row["torque_ratio"] == row["peak_torque_nm"] / 100.0
    # A real load: the stance ankle holds the 24.7 kg body tens of N*m off its ZMP.
    assert 20.0 < peaks.max() < 40.0


@pytest.mark.slow
@pytest.mark.parametrize(
    ("example", "worst", "ratio"),
    [
        pytest.param("walker2d.toml", "foot_joint", 0.3138, marks=NEEDS_WALKER2D),
        pytest.param("gr1t2.toml", "left_hip_roll_joint", 0.707, marks=NEEDS_GR1T2),
    ],
)
def test_the_examples_plan_within_their_torque_limits(
    capsys: pytest.CaptureFixture[str], example: str, worst: str, ratio: float
) -> None:
    # Their 10-step walks, as biped walk plans them: every joint below its limit.
    assert main(["gait", "file", str(EXAMPLES / example), "--json"]) == 0
    joints = json.loads(capsys.readouterr().out)["joints"]
    ratios = {name: row["torque_ratio"] for name, row in joints.items()}
    assert max(ratios, key=ratios.__getitem__) == worst
    assert ratios[worst] == pytest.approx(ratio, abs=5e-4) and ratio < 1.0


@NEEDS_WALKER2D
@pytest.mark.slow
def test_a_plan_over_a_torque_limit_is_refused_unless_forced(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # walker2d with 25 N*m motors: its 2-step plan's ankle needs 30.4 N*m.
    text = (EXAMPLES / "walker2d.toml").read_text(encoding="utf-8")
    limit = 'torque_limit = { value = 100, unit = "N*m", source'
    assert limit in text
    weak = tmp_path / "weak.toml"
    weak.write_text(text.replace(limit, limit.replace("100", "25")), encoding="utf-8")
    args = ["gait", "file", str(weak), "--steps", "2"]
    err = _refused(args, tmp_path / "out", capsys)
    assert err == (
        "biped: error: walker2d's plan needs 30.4 N*m of foot_joint, over its 25.0 N*m torque "
        "limit (122 %): plan less (a longer --step-period, a shorter --step-length, another "
        "[walk] com_height), or raise [drive.foot_joint] torque_limit if the motor can; "
        "--force goes on with it anyway"
    )
    out = tmp_path / "forced"
    assert main([*args, "--force", "--out", str(out), "--json"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    row = summary["joints"]["foot_joint"]
    assert row["torque_limit_nm"] == 25.0
    assert row["torque_ratio"] == row["peak_torque_nm"] / 25.0
    assert round(row["peak_torque_nm"], 1) == 30.4
    assert max(r["torque_ratio"] for r in summary["joints"].values()) == row["torque_ratio"]
