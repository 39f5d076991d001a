"""``biped emulate``, ``biped run``: one-line errors, and a run through the command line."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from hw_support import planar6_walk

from biped.cli.app import main
from biped.robots.planar6.emulator import Planar6Emulator


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str], text: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and text in err, err


def test_bad_input_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    _one_line_error(capsys, ["emulate", "walker"], "ROBOT")
    _one_line_error(capsys, ["emulate", "planar6", "--baud", "0"], "--baud")
    _one_line_error(capsys, ["emulate", "planar6", "--plant", "rubber"], "--plant")
    _one_line_error(capsys, ["run", "planar6", "--port", "/dev/null"], "two ports")
    _one_line_error(
        capsys,
        ["run", "planar6", "--port", "/nope/a", "--port", "/nope/b"],
        "cannot open port /nope/a",
    )
    _one_line_error(
        capsys,
        ["run", "planar6", "--port", "a", "--port", "b", "--controller", "fuzzy"],
        "--controller",
    )
    # Checked before any port is opened or any walk planned.
    two = ["run", "planar6", "--port", "/nope/a", "--port", "/nope/b"]
    _one_line_error(capsys, [*two, "--limit-deg", "1e9"], "in (0, 90.0] deg")
    _one_line_error(capsys, [*two, "--steps", "100000"], "--steps = 100000")
    _one_line_error(capsys, [*two, "--log", "/proc/none/run.csv"], "--log")
    _one_line_error(capsys, [*two, "--plant-log", "plant.csv"], "given with --log")
    _one_line_error(
        capsys, ["emulate", "spatial10", "--log", "plant.csv", "--duration", "0.1"], "no plant log"
    )
    _one_line_error(capsys, ["run", "planar6", "--port", "/x", "--port", "/x"], "one per board")
    _one_line_error(capsys, ["run", "spatial10", "--port", "/x", "--steps", "8"], "[2, 7]")


def test_mujoco_plant_is_there_or_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    from biped.robots.registry import make_plant

    try:
        plant = make_plant("planar6", "mujoco", 0.01)
    except Exception as error:  # the one-line message the CLI prints
        assert "--plant" in str(error) and "joint" in str(error)
        _one_line_error(
            capsys, ["emulate", "planar6", "--plant", "mujoco", "--duration", "0.1"], "--plant"
        )
    else:
        assert plant.command_kind == "duty" and len(plant.joints) == 6


def test_emulate_prints_its_ports_and_stops_by_itself() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "biped.cli.app", "emulate", "planar6", "--duration", "0.3"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    lines = out.stdout.splitlines()
    assert lines[0].startswith("right-leg controller: /dev/")
    assert lines[1].startswith("left-leg controller: /dev/")


@pytest.mark.slow
def test_run_json_over_the_emulator(capsys: pytest.CaptureFixture[str]) -> None:
    emulator = Planar6Emulator(baud=115200, q0_rad=planar6_walk(2).q[0])
    emulator.start(duration_s=30.0)
    try:
        argv = [
            "run",
            "planar6",
            "--port",
            emulator.ports[0],
            "--port",
            emulator.ports[1],
            "--baud",
            "115200",
            "--steps",
            "2",
            "--json",
        ]
        assert main(argv) == 0
    finally:
        emulator.close()
    data = json.loads(capsys.readouterr().out)
    for key in (
        "ticks",
        "frames_bad_crc",
        "frames_dropped",
        "p99_tick_ms",
        "max_tracking_error_deg",
    ):
        assert key in data
    # The legs sagged while the command started (braked, from the emulator's start): the
    # run homes them to the walk's first pose first, then walks the whole walk.
    # (A loaded machine may skip a tick: each is counted as an overrun.)
    n = planar6_walk(2).t.shape[0]
    assert data["ticks"] + data["counters"]["overruns"] == data["home_ticks"] + n
    assert data["home_ticks"] == 0 or data["home_from_deg"] > 5.0
    assert data["worst_tick_ms"] >= data["p99_tick_ms"] > 0.0
    assert data["frames_bad_crc"] == 0 and 0.0 < data["max_tracking_error_deg"] < 25.0
