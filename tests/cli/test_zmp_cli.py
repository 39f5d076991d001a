"""``biped zmp compare``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from biped.cli.app import main


def test_compare_prints_a_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["zmp", "compare"]) == 0
    output = capsys.readouterr().out
    assert "Q_ec = 1e+10" in output and "N = 2000" in output


@pytest.mark.slow
def test_compare_json_and_plots(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["zmp", "compare", "--json", "--out", str(tmp_path)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert len(summary["rows"]) == 9
    best = summary["rows"][-1]
    assert best["setting"] == "N = 2000"
    assert best["x"]["ramp_error_m"] < 1e-3
    assert (tmp_path / "k2_preview.png").stat().st_size > 0
    assert (tmp_path / "preview_2000_y_zmp_com.png").exists()
    assert len(summary["plots"]) == 9 * 6 + 1


def test_unknown_option_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["zmp", "compare", "--bogus"]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("biped: error:") and "\n" not in error
