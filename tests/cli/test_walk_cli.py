"""``biped walk``: JSON keys, the report folder and one-line errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from biped.cli.app import main


def test_spatial10_json_has_the_main_keys(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "walk"
    code = main(
        ["walk", "--gait", "brisk", "--steps", "4", "--no-video", "--json", "--out", str(out)]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    for key in (
        "fell",
        "steps_completed",
        "real_time_factor",
        "max_tracking_error_deg",
        "zmp_rms_error_m",
    ):
        assert key in data
    assert data["fell"] is False
    assert data["verdict"]["status"] == "ok"
    assert data["verdict"]["stable"] is True and data["verdict"]["tracked"] is True
    assert data["min_support_margin_m"] > 0.005  # the CoP well inside the soles' contacts
    assert data["steps_completed"] == 4
    assert data["zmp_passes"] == 1  # the default: the plan corrected for the leg masses
    assert (
        math.isfinite(data["real_time_factor"]) and data["real_time_factor"] > 0.0
    )  # speed: make bench
    assert 0.0 < data["zmp_rms_error_m"] < 0.05
    for name in ("summary.md", "summary.json", "log.csv", "zmp.png", "margin.png"):
        assert (out / name).is_file()


def test_planar6_hung_json_gives_steady_state_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("BIPED_NO_GL", "1")  # the quicker drawing; the MP4 all the same
    code = main(
        ["walk", "--robot", "planar6", "--hung", "--steps", "4", "--json", "--out", str(tmp_path)]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    errors = data["max_steady_state_error_deg"]
    assert set(errors) == {"r_ankle", "r_knee", "r_hip", "l_hip", "l_knee", "l_ankle"}
    assert 0.0 < max(errors.values()) < 5.0
    assert (tmp_path / "walk.mp4").is_file()
    text = (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert "| Knee |" in text
    assert "| video | walk.mp4, " in text and "fps" in text and "x real time" in text
    video = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))["video"]
    assert video["file"] == "walk.mp4" and video["fps"] == 30 and video["frames"] > 1
    assert video["renderer"] == "matplotlib" and video["render_s"] > 0.0


def test_a_bad_video_format_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "walk"
    code = main(["walk", "--robot", "planar6", "--hung", "--video", "avi", "--out", str(out)])
    assert code == 2
    error = capsys.readouterr().err
    assert "--video" in error and "mp4, gif, none" in error
    assert len(error.strip().splitlines()) == 1
    assert not out.exists()


def test_planar6_free_json_has_the_main_keys(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            "walk",
            "--robot",
            "planar6",
            "--steps",
            "4",
            "--no-video",
            "--json",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    for key in (
        "fell",
        "steps_completed",
        "real_time_factor",
        "max_tracking_error_deg",
        "zmp_rms_error_m",
        "distance_m",
        "x_sd_ratio",
        "x_ed_ratio",
    ):
        assert key in data
    assert data["fell"] is False and data["hung"] is False
    assert data["steps_completed"] == 4
    assert data["planned_min_margin_m_chosen"] >= data["planned_min_margin_m_thesis"]
    assert (tmp_path / "zmp.png").is_file()


def test_planar6_free_with_the_thesis_hip_is_refused_before_simulating(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The thesis' x_sd, x_ed put the planned ZMP far outside the planned support.
    out = tmp_path / "walk"
    code = main(["walk", "--robot", "planar6", "--hip", "thesis", "--no-video", "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("biped: error: planar6's plan puts its ZMP ")
    assert "mm outside its own support polygon" in err[0] and "--force" in err[0]
    assert not out.exists()  # nothing simulated, nothing written
    assert list(tmp_path.iterdir()) == []


def test_planar6_free_with_the_thesis_hip_forced_reports_its_fall(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "walk"
    args = ["walk", "--robot", "planar6", "--hip", "thesis", "--force", "--no-video"]
    code = main([*args, "--out", str(out)])
    assert code == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("biped: planar6 fell at t = 1.9")
    assert "after 1 of 10 steps" in err[0]
    assert (out / "summary.json").is_file()  # a fall is a result: its report is written


def test_a_fall_ends_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(
        [
            "walk",
            "--gait",
            "brisk",
            "--steps",
            "6",
            "--preview",
            "0",
            "--force",
            "--no-video",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("biped: spatial10 fell at t = ")
    assert "; no joint saturated; " in err[0]  # not "most saturated: ... (0.0 %)"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--robot", "planar6", "--controller", "pd_I"], "--hung"),
        (["--robot", "planar6", "--hip", "magic"], "--hip"),
        (["--robot", "walker"], "--robot"),
        (["--steps", "1"], "--steps"),
        (["--controller", "magic"], "--controller"),
        (["--zmp-passes", "-1"], "--zmp-passes"),
        (["--zmp-passes", "9"], "--zmp-passes"),
        (["--drive", "thesis"], "--drive"),
        (["--hip", "zmp"], "--hip"),
        (["--robot", "planar6", "--preview", "600"], "--preview"),
        (["--robot", "planar6", "--gait", "brisk"], "--gait"),
        (["--robot", "planar6", "--zmp-passes", "0"], "--zmp-passes"),
        (["--robot", "planar6", "--hung", "--step-length", "0.3"], "--step-length"),
        (["--robot", "planar6", "--hung", "--drive", "geared"], "--drive"),
        (["--step-length", "-0.1"], "--step-length"),
        (["--step-period", "nan"], "--step-period"),
        (["--robot", "planar6", "--step-length", "0.9"], "--step-length = 0.9"),
    ],
)
def test_bad_input_ends_in_one_line(
    args: list[str], needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["walk", *args, "--out", str(tmp_path / "walk")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
    assert list(tmp_path.iterdir()) == []  # refused: no folder, no temporary left


def test_a_walk_too_big_for_the_memory_is_refused_before_anything(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # 100,000 steps of 10 s: about 1e9 samples, terabytes; refused in a moment.
    code = main(["walk", "--steps", "100000", "--no-video", "--out", str(tmp_path / "walk")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("biped: error: --steps 100000 needs about ")
    fits = int(err[0].rsplit("at most ", 1)[1].split()[0])
    assert 2 <= fits < 100000
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_a_terminated_walk_leaves_no_folder(tmp_path: Path) -> None:
    # SIGTERM while it simulates: exit 143, nothing under the name asked for, no temporary.
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "walk"
    command = [sys.executable, "-m", "biped.cli.app", "walk", "--gait", "brisk"]
    command += ["--steps", "40", "--no-video", "--out", str(out)]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    process = subprocess.Popen(command, env=env, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120.0
    while not any(p.name.startswith(".walk.") for p in tmp_path.iterdir()):
        assert process.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(1.0)  # planning or simulating by now
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 143, err
    last = "biped: terminated; nothing was kept (no output had been written)"
    assert err.strip().splitlines()[-1] == last
    left = [p.name for p in tmp_path.iterdir()]
    assert "walk" not in left and not any(name.startswith(".walk.") for name in left)


@pytest.mark.slow
def test_spatial10_writes_the_gif_asked_for_and_states_its_cost(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from PIL import Image

    monkeypatch.setenv("BIPED_NO_GL", "1")
    out = tmp_path / "walk"
    code = main(["walk", "--gait", "brisk", "--steps", "4", "--video", "gif", "--out", str(out)])
    assert code == 0
    assert not (out / "walk.mp4").exists()
    video = json.loads((out / "summary.json").read_text(encoding="utf-8"))["video"]
    assert video["file"] == "walk.gif" and video["fps"] == 10 and video["speedup"] == 1.0
    with Image.open(out / "walk.gif") as gif:
        assert gif.n_frames == video["frames"] and gif.size == (480, 270)
    lines = (out / "summary.md").read_text(encoding="utf-8").splitlines()
    row = next(line for line in lines if line.startswith("| video |"))
    assert f"walk.gif, {video['frames']} frames at 10 fps, 1x real time, rendered in" in row
