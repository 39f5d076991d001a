"""A walk takes its robot's whole parameter set: overrides of gains reach the controllers,
the report records every parameter, and bad overrides are named before anything runs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from biped.cli.app import main
from biped.errors import ValidationError
from biped.jobs.walk import PARAMETERS_FILE, WalkOptions, run_walk
from biped.robots import registry

pytest.importorskip("mujoco")

HUNG = {"robot": "planar6", "hung": True, "controller": "pid_II", "steps": 3}


def test_a_gain_override_reaches_the_walk_and_the_report_records_it(tmp_path: Path) -> None:
    base = run_walk(WalkOptions(**HUNG))  # type: ignore[arg-type]
    softer = (
        registry.get("planar6")
        .parameters()
        .with_overrides({"gains_pid_II": {"kp1": 25}}, origin="test")
    )
    options = WalkOptions(**HUNG, params=softer)  # type: ignore[arg-type]
    mine = run_walk(options, tmp_path / "out", video=False)
    errors = mine.summary["max_steady_state_error_deg"]
    shipped = base.summary["max_steady_state_error_deg"]
    # kp1 is the right ankle's (joint 1 of eq. 5.4). A quarter of it changes that joint's
    # steady-state error by well over 0.5 deg (measured: 3.49 -> 1.83 deg; behind the 10 ms
    # delay the softer ankle rings less). Had the override not reached the controller, the
    # deterministic runs would agree to the last digit.
    assert abs(errors["r_ankle"] - shipped["r_ankle"]) > 0.5
    recorded = json.loads((tmp_path / "out" / PARAMETERS_FILE).read_text(encoding="utf-8"))
    assert recorded["file"] == "planar6.toml"
    assert recorded["overridden"] == ["gains_pid_II.kp1"]
    assert recorded["sections"]["gains_pid_II"]["kp1"] == {
        "value": 25,
        "unit": "%/rad",
        "source": "test",
    }
    assert recorded["sections"]["gains_pid_II"]["kp2"]["value"] == 180.0
    # The page names the library call and the change, shipped value and new.
    assert mine.summary["command"] == (
        "called from Python: run_walk(WalkOptions(robot='planar6', hung=True, "
        "controller='pid_II', steps=3, params=<planar6.toml with 1 entry overridden>))"
    )
    assert base.summary["report"] is None and mine.summary["report"] == str(tmp_path / "out")
    page = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    old = registry.get("planar6").parameters().sections["gains_pid_II"]["kp1"]
    assert f"| gains_pid_II.kp1 | {old.value_as_written:g} %/rad | 25 %/rad | test |" in page
    written = (tmp_path / "out" / "summary.json").read_text(encoding="utf-8")
    assert json.loads(written) == mine.summary


def test_walk_params_refuses_a_unit_of_another_kind_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('[geometry]\nl1 = { value = 17, unit = "deg" }\n', encoding="utf-8")
    argv = ["walk", "--robot", "planar6", "--hung", "--steps", "3", "--params", str(path)]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert "geometry.l1 = 17 deg is invalid: must be a length in m, mm or cm" in err
    assert not (tmp_path / "out").exists()


def test_walk_params_names_what_it_overrides(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "gains.toml"
    path.write_text("[control]\nkp = 25\n", encoding="utf-8")
    out = tmp_path / "out"
    argv = ["walk", "--robot", "planar6", "--hung", "--steps", "3", "--no-video"]
    assert main([*argv, "--params", str(path), "--out", str(out)]) == 0
    assert f"{path} overrides control.kp" in capsys.readouterr().err
    recorded = json.loads((out / PARAMETERS_FILE).read_text(encoding="utf-8"))
    assert recorded["sections"]["control"]["kp"]["source"] == str(path)


def test_options_refuse_another_robots_parameters() -> None:
    spatial = registry.get("spatial10").parameters()
    with pytest.raises(ValidationError, match="planar6's own set"):
        WalkOptions(robot="planar6", params=spatial)
