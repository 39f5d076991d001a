"""``biped view`` and ``biped walk --view``: refused in one line where there is no display;
under a virtual display (``xvfb-run``) the window opens and the walk writes its report."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

import biped
from biped.cli.app import main


@pytest.fixture
def no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("sys.platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)


@pytest.mark.parametrize(
    ("argv", "start"),
    [
        (["view", "spatial10"], "biped: error: biped view: no display"),
        (["walk", "--view", "--steps", "2"], "biped: error: --view: no display"),
    ],
)
def test_without_a_display_the_viewer_is_refused_in_one_line_before_any_work(
    no_display: None,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    argv: list[str],
    start: str,
) -> None:
    code = main([*argv, *(["--out", str(tmp_path / "w")] if argv[0] == "walk" else [])])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(start) and err.count("\n") == 1, err
    assert not (tmp_path / "w").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["walk", "--view", "--speed", "0"], "--speed = 0.0 is invalid"),
        (["walk", "--view", "--speed", "-2"], "--speed = -2.0 is invalid"),
        (["walk", "--speed", "2"], "--speed = 2.0 is invalid: must be used with --view only"),
        (["view", "spatial10", "--duration", "0"], "--duration = 0.0 is invalid"),
    ],
)
def test_bad_viewer_options_are_refused_naming_the_option(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    message: str,
) -> None:
    monkeypatch.setenv("DISPLAY", ":99")  # a display is there: the options are what is wrong
    code = main([*argv, *(["--out", str(tmp_path / "w")] if argv[0] == "walk" else [])])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "w").exists()


def _under_xvfb(args: list[str], timeout_s: float) -> subprocess.CompletedProcess[str]:
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        pytest.skip("xvfb-run is not installed (Debian: apt-get install xvfb)")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    src = str(Path(biped.__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    command = [xvfb, "-a", "-s", "-screen 0 1024x768x24", sys.executable, "-m", "biped.cli.app"]
    return subprocess.run(
        [*command, *args], capture_output=True, text=True, env=env, timeout=timeout_s, check=False
    )


@pytest.mark.slow
def test_view_opens_a_window_under_a_virtual_display() -> None:
    done = _under_xvfb(["view", "spatial10", "--duration", "1"], 120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("showing spatial10 (free model, standing, physics paused)")


@pytest.mark.slow
def test_a_viewed_walk_writes_its_report_under_a_virtual_display(tmp_path: Path) -> None:
    out = tmp_path / "walk"
    args = ["walk", "--robot", "planar6", "--hung", "--steps", "3", "--no-video", "--json"]
    done = _under_xvfb([*args, "--view", "--speed", "20", "--out", str(out)], 300)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["steps_completed"] == 3 and (out / "summary.json").is_file()
