"""Ctrl-C during a command: exit status 130 and one line saying so and what was kept."""

from __future__ import annotations

from pathlib import Path

import pytest

from biped.cli.app import main
from biped.robots.planar6 import cli as planar6_cli
from biped.robots.planar6 import gait as planar6_gait


def _ctrl_c(*args: object, **kwargs: object) -> object:
    raise KeyboardInterrupt


def test_ctrl_c_before_any_output_says_nothing_was_kept(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    monkeypatch.setattr(planar6_gait, "plan_walk", _ctrl_c)
    assert main(["gait", "planar6", "--steps", "2", "--out", str(tmp_path / "g")]) == 130
    captured = capsys.readouterr()
    assert captured.err == "biped: interrupted; nothing was kept (no output had been written)\n"
    assert captured.out == "" and list(tmp_path.iterdir()) == []


def test_ctrl_c_after_some_files_names_where_they_are_kept(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    def write_then_stop(walk: object, folder: Path, *args: object) -> list[Path]:
        (folder / "joints.csv").write_text("t\n0\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(planar6_cli, "write_walk", write_then_stop)
    out = tmp_path / "g"
    assert main(["gait", "planar6", "--steps", "2", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    (kept,) = tmp_path.iterdir()
    assert kept.name.startswith("g.incomplete-") and (kept / "joints.csv").exists()
    assert err == f"biped: interrupted; the unfinished output is kept in {kept}\n"


def test_a_failure_that_is_no_interrupt_still_says_where_its_files_are(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    def write_then_fail(walk: object, folder: Path, *args: object) -> list[Path]:
        (folder / "joints.csv").write_text("t\n0\n")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(planar6_cli, "write_walk", write_then_fail)
    assert main(["gait", "planar6", "--steps", "2", "--out", str(tmp_path / "g")]) == 1
    (kept,) = tmp_path.iterdir()
    assert capsys.readouterr().err.splitlines() == [
        f"biped: the unfinished output is kept in {kept}",
        "biped: error: No space left on device",
    ]
