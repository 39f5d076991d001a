"""``biped motor compare``: table, JSON, plots and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from biped.actuation.study import run_study
from biped.cli.app import main


def test_json_matches_the_library(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["motor", "compare", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    expected = run_study()
    assert set(data["controllers"]) == {"lq_observer", "pid_unbounded", "pid_bounded"}
    for name, figures in data["controllers"].items():
        m = expected.metrics[name]
        assert figures["overshoot_pct"] == pytest.approx(m.overshoot_pct, rel=1e-12)
        assert figures["settling_s"] == pytest.approx(m.settling_s, rel=1e-12)
        assert figures["peak_voltage_v"] == pytest.approx(m.peak_voltage_v, rel=1e-12)
    assert data["observer_convergence_s"] == pytest.approx(expected.observer_convergence_s)


def test_table_and_plots(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    assert main(["motor", "compare", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "lq_observer" in text and "observer convergence" in text
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert "observer_states.png" in pngs and len(pngs) == 7
    assert all((out / name).stat().st_size > 10_000 for name in pngs)


def test_bad_input_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["motor", "compare", "--dt-ms", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "sample_time_s" in err
