"""Every command refuses, before any work, what would not fit in memory, and says what fits;
``--decimate`` keeps every N-th sample of the CSV files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from biped import resources
from biped.cli.app import main
from biped.jobs.budget import gait_estimate
from biped.robots.plan_size import PlannedGait
from biped.robots.planar6 import gait as gait_planar6
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10 import gait as gait_spatial10
from biped.robots.spatial10.gait import Spatial10GaitParams

GIB = 2**30


@pytest.fixture
def machine_of_8_gib(monkeypatch: pytest.MonkeyPatch) -> int:
    """A machine with 8 GiB available: one run may take 4 GiB."""
    monkeypatch.setattr(resources, "available_memory_bytes", lambda: 8 * GIB)
    return 4 * GIB


def _no_planning(*args: object, **kwargs: object) -> object:
    raise AssertionError("planned although the run does not fit")


def test_planar6_refuses_a_billion_steps_and_names_the_largest_that_fits(
    machine_of_8_gib: int, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(gait_planar6, "plan_walk", _no_planning)
    assert main(["gait", "planar6", "--steps", "1000000000"]) == 2
    message = capsys.readouterr().err.strip()
    gait = Planar6GaitParams.load()

    def memory(steps: int) -> float:
        return gait_estimate(gait.with_options(steps=steps)).memory_bytes

    largest = int(message.split("at most ")[1].split()[0])
    assert memory(largest) <= machine_of_8_gib < memory(largest + 1)
    assert message.startswith("biped: error: --steps 1000000000 needs about ")
    assert "TiB of memory; this machine can give 4 GiB (50% of the 8 GiB available)" in message
    assert message.endswith(f"at most {largest} steps fit")
    # The line of the estimate: 100 samples a step at 100 Hz, about 0.9 kB each.
    assert 30_000 < largest < 60_000


def test_planar6_writing_its_files_fits_fewer_steps(
    machine_of_8_gib: int, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert main(["gait", "planar6", "--steps", "1000000", "--out", str(tmp_path / "o")]) == 2
    with_files = int(capsys.readouterr().err.split("at most ")[1].split()[0])
    assert main(["gait", "planar6", "--steps", "1000000"]) == 2
    plan_only = int(capsys.readouterr().err.split("at most ")[1].split()[0])
    assert with_files < plan_only / 2  # the plots take more than the plan
    assert not (tmp_path / "o").exists()


def test_a_rate_too_high_for_any_walk_names_the_smallest_and_what_else_to_change(
    machine_of_8_gib: int, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["gait", "planar6", "--steps", "3", "--rate", "1e9"]) == 2
    assert capsys.readouterr().err.strip().endswith("not even --steps 2 fits; lower --rate")


def test_spatial10_refuses_a_million_steps_before_planning(
    machine_of_8_gib: int, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(gait_spatial10, "plan_walk", _no_planning)
    assert main(["gait", "spatial10", "--steps", "1000000"]) == 2
    message = capsys.readouterr().err.strip()
    largest = int(message.split("at most ")[1].split()[0])
    gait = Spatial10GaitParams.load()
    memory = [
        gait_estimate(gait.with_options(steps=k)).memory_bytes for k in (largest, largest + 1)
    ]
    assert memory[0] <= machine_of_8_gib < memory[1]
    assert message.startswith("biped: error: --steps 1000000 needs about ")
    assert "this machine can give 4 GiB" in message


def test_motor_refuses_a_sampling_time_too_short_and_names_the_shortest_that_fits(
    machine_of_8_gib: int, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["motor", "compare", "--pid-dt-ms", "1e-7"]) == 2
    message = capsys.readouterr().err.strip()
    assert message.startswith("biped: error: --pid-dt-ms 1e-07 needs about ")
    shortest = float(message.split("; --pid-dt-ms ")[1].split()[0])
    assert message.endswith("or more fits")
    assert 1e-7 < shortest < 1e-3


def test_zmp_and_run_refuse_on_a_machine_without_room(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(resources, "available_memory_bytes", lambda: 2**20)
    assert main(["zmp", "compare"]) == 2
    assert capsys.readouterr().err.startswith("biped: error: biped zmp compare needs about ")
    # Refused before the ports are opened: these do not exist.
    ports = ["--port", "/nonexistent/a", "--port", "/nonexistent/b"]
    assert main(["run", "planar6", *ports, "--steps", "3600"]) == 2
    message = capsys.readouterr().err
    assert message.startswith("biped: error: --steps 3600 needs about ")
    assert message.strip().endswith("not even --steps 2 fits; free memory first")


def test_decimate_keeps_every_nth_row_and_the_summary_of_every_sample(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base = ["gait", "planar6", "--steps", "2", "--no-plots", "--no-gif", "--json"]
    assert main([*base, "--out", str(tmp_path / "all")]) == 0
    assert main([*base, "--out", str(tmp_path / "third"), "--decimate", "3"]) == 0
    capsys.readouterr()
    for name in ("joints.csv", "task_space.csv"):
        full = (tmp_path / "all" / name).read_text().splitlines()
        third = (tmp_path / "third" / name).read_text().splitlines()
        assert third == [full[0], *full[1:][::3]]
        assert len(full) - 1 == Planar6GaitParams.load(steps=2).samples
    summary = [json.loads((tmp_path / f / "summary.json").read_text()) for f in ("all", "third")]
    assert summary[0] == summary[1]


def test_spatial10_decimate_keeps_every_nth_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base = ["gait", "spatial10", "--steps", "2", "--dt", "0.01", "--preview", "120"]
    base += ["--no-plots", "--no-gif", "--json"]
    assert main([*base, "--out", str(tmp_path / "all")]) == 0
    assert main([*base, "--out", str(tmp_path / "tenth"), "--decimate", "10"]) == 0
    capsys.readouterr()
    for name in ("joints.csv", "com_zmp.csv", "feet.csv"):
        full = (tmp_path / "all" / name).read_text().splitlines()
        tenth = (tmp_path / "tenth" / name).read_text().splitlines()
        assert tenth == [full[0], *full[1:][::10]]


@pytest.mark.parametrize("value", ["0", "-3"])
def test_a_bad_decimate_is_refused_before_planning(
    value: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(gait_planar6, "plan_walk", _no_planning)
    assert main(["gait", "planar6", "--decimate", value]) == 2
    assert f"--decimate = {value}" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "gait"),
    [
        (["planar6", "--steps", "2"], Planar6GaitParams.load(steps=2)),
        (
            ["spatial10", "--steps", "2", "--dt", "0.01", "--preview", "120"],
            Spatial10GaitParams.load(steps=2, dt_s=0.01, n_preview=120),
        ),
    ],
)
def test_a_gait_counts_the_csv_values_it_writes(
    argv: list[str], gait: PlannedGait, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan"
    assert main(["gait", *argv, "--no-plots", "--no-gif", "--json", "--out", str(out)]) == 0
    capsys.readouterr()
    values = sum(len(f.read_text().splitlines()[1].split(",")) for f in out.glob("*.csv"))
    size = gait.plan_size()
    assert values == size.csv_values
    assert len((out / "joints.csv").read_text().splitlines()) - 1 == size.samples


def test_a_preview_horizon_is_priced_per_previewed_sample() -> None:
    # budget.toml's [preview]: 220 B per previewed sample, times the margin of 1.25; the
    # plan's own samples do not change with N.
    gait = Spatial10GaitParams.load(steps=2)
    base = gait_estimate(gait.with_options(n_preview=0)).memory_bytes
    grown = gait_estimate(gait.with_options(n_preview=1_000_000)).memory_bytes
    assert grown - base == pytest.approx(1.25 * 220 * 1_000_000, rel=1e-12)
    assert gait.with_options(n_preview=10**6).plan_size().samples == gait.plan_size().samples


def _largest_preview(message: str) -> int:
    return int(message.split("at most ")[1].split()[0])


def test_a_preview_of_1e8_in_a_params_file_is_one_line_naming_the_entry(
    machine_of_8_gib: int,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    monkeypatch.setattr(gait_spatial10, "plan_walk", _no_planning)
    params = tmp_path / "f.toml"
    params.write_text("[gait]\nn_preview = 1e8\n")
    assert main(["gait", "spatial10", "--params", str(params)]) == 2
    captured = capsys.readouterr()
    message = captured.err.strip()
    assert captured.out == "" and "\n" not in message
    assert message.startswith("biped: error: gait.n_preview 100000000 needs about 25.")
    assert message.endswith(" preview samples fit")
    largest = _largest_preview(message)
    gait = Spatial10GaitParams.load()

    def memory(n: int) -> float:
        return gait_estimate(gait.with_options(n_preview=n)).memory_bytes

    assert memory(largest) <= machine_of_8_gib < memory(largest + 1)
    # The same horizon from the command line is named by its option.
    assert main(["gait", "spatial10", "--preview", "100000000"]) == 2
    message = capsys.readouterr().err.strip()
    assert message.startswith("biped: error: --preview 100000000 needs about ")
    assert _largest_preview(message) == largest


def test_a_walk_with_a_preview_of_1e8_is_refused_before_planning(
    machine_of_8_gib: int,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    pytest.importorskip("mujoco")
    from biped.jobs import walk as walk_job

    monkeypatch.setattr(walk_job, "run_walk", _no_planning)
    params = tmp_path / "f.toml"
    params.write_text("[gait]\nn_preview = 1e8\n")
    out = tmp_path / "walk"
    args = ["walk", "--robot", "spatial10", "--params", str(params), "--out", str(out)]
    assert main(args) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert error[0].endswith("overrides gait.n_preview")
    assert error[1].startswith("biped: error: gait.n_preview 100000000 needs about ")
    assert error[1].endswith(" preview samples fit") and len(error) == 2
    assert not out.exists()


def test_a_walk_too_long_from_the_params_file_names_the_entries_it_set(
    machine_of_8_gib: int,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    monkeypatch.setattr(gait_spatial10, "plan_walk", _no_planning)
    params = tmp_path / "f.toml"
    params.write_text('[gait]\nhold = 900000\ndt = { value = 0.5, unit = "ms" }\n')
    assert main(["gait", "spatial10", "--params", str(params)]) == 2
    message = capsys.readouterr().err.strip()
    assert message.startswith("biped: error: --steps 10 needs about ")
    assert message.endswith(
        "not even --steps 2 fits; raise --dt or shorten the walk "
        "(--params sets gait.dt = 0.5 ms, gait.hold = 900000)"
    )


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (
            "serial_delay = 1e9",
            "experiment.serial_delay = 1000000000.0 ms is invalid: must be at most the step "
            "period T_c = 1 s",
        ),
        (
            "control_period = 5000",
            "experiment.control_period = 5000 ms is invalid: must be a whole fraction of the "
            "step period T_c = 1 s",
        ),
        (
            "control_period = 300",
            "experiment.control_period = 300 ms is invalid: must be a whole fraction",
        ),
        (
            "transient_steps = 3",
            "experiment.transient_steps = 3 is invalid: must be at most --steps - 1 = 2",
        ),
    ],
)
def test_a_hung_walk_refuses_an_experiment_timing_it_cannot_run_before_any_work(
    entry: str,
    message: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    # A delay of 1e6 s asked for a 4.5 GiB buffer (ArrayMemoryError); a control period that
    # puts no sample on a step's end left the steady window empty (ValueError).
    pytest.importorskip("mujoco")
    from biped.jobs import walk as walk_job

    monkeypatch.setattr(walk_job, "run_walk", _no_planning)
    params = tmp_path / "f.toml"
    params.write_text(f"[experiment]\n{entry}\n")
    argv = ["walk", "--robot", "planar6", "--hung", "--steps", "3", "--params", str(params)]
    assert main([*argv, "--out", str(tmp_path / "w")]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 2 and error[1].startswith(f"biped: error: {message}")
    assert not (tmp_path / "w").exists()
