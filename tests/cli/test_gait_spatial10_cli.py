"""``biped gait spatial10`` end to end: files, JSON, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from biped.cli.app import main
from biped.robots.spatial10 import JOINTS, Spatial10Params
from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk

BRISK = ["--steps", "3", "--step-period", "1.0", "--double-support", "0.3"]


def test_json_summary_matches_the_library(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["gait", "spatial10", *BRISK, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    walk = plan_walk(
        Spatial10Params.load(),
        Spatial10GaitParams.load(steps=3, step_period_s=1.0, double_support_s=0.3),
    )
    assert summary["samples"] == walk.joints.t.size
    assert summary["max_zmp_error_m"] == pytest.approx(walk.summary.max_zmp_error_m, rel=1e-12)
    assert summary["min_stability_margin_m"] == pytest.approx(
        walk.summary.min_stability_margin_m, rel=1e-12
    )
    assert set(summary["joints"]) == set(JOINTS)


def test_out_folder_holds_csv_plots_and_gif(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "s10"
    assert main(["gait", "spatial10", *BRISK, "--out", str(out)]) == 0
    assert "spatial10 walk" in capsys.readouterr().out
    header = (out / "joints.csv").read_text().splitlines()[0].split(",")
    assert header == ["t"] + [f"q_{j}" for j in JOINTS] + [f"dq_{j}" for j in JOINTS]
    walk = plan_walk(
        Spatial10Params.load(),
        Spatial10GaitParams.load(steps=3, step_period_s=1.0, double_support_s=0.3),
    )
    table = np.loadtxt(out / "joints.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 1:11], walk.joints.q, rtol=0, atol=1e-15)
    com = np.loadtxt(out / "com_zmp.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(com[:, 5:7], walk.com.com, rtol=0, atol=1e-15)
    assert len(list((out / "plots").glob("*.png"))) == 9
    with Image.open(out / "walk.gif") as gif:
        assert gif.n_frames == 120


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--double-support", "20"], "double_support_s = 20.0 is invalid"),
        (["--preview", "-5"], "n_preview = -5 is invalid"),
        (["--swing-profile", "hop"], "swing_profile = 'hop' is invalid"),
        (["--step-length", "0.9"], "cannot reach"),
    ],
)
def test_bad_input_gives_one_line_and_status_2(
    argv: list[str], fragment: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["gait", "spatial10", *BRISK, *argv]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("biped: error:")
    assert fragment in lines[0]
