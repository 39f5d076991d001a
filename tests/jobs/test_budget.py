"""The estimates every command checks: the walks' sample counts, and peaks measured on small
runs against the estimates (each estimate at least the measured peak, at most twice it)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from biped.actuation.study import StudyConfig
from biped.jobs.budget import (
    costs,
    gait_estimate,
    motor_study_estimate,
    walk_plan_estimate,
    zmp_study_estimate,
)
from biped.resources import Estimate
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.animation import MAX_FRAMES, frame_count
from biped.robots.planar6.gait import plan_walk as plan_planar6
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.gait import Spatial10GaitParams
from biped.robots.spatial10.gait import plan_walk as plan_spatial10

FACTOR = 2.0
"""An estimate is at least the measured peak and at most FACTOR times it."""


@pytest.mark.parametrize(
    ("steps", "rate_hz", "period_s"), [(2, 100.0, 1.0), (7, 333.0, 0.8), (3, 1000.0, 1.3)]
)
def test_planar6_samples_are_those_planned(steps: int, rate_hz: float, period_s: float) -> None:
    gait = Planar6GaitParams.load(steps=steps, rate_hz=rate_hz, period_s=period_s)
    assert gait.samples == plan_planar6(Planar6Params.load(), gait).joints.t.size


@pytest.mark.parametrize(
    ("steps", "dt_s", "hold_s", "period_s"),
    [(2, 0.01, 2.0, 10.0), (5, 0.005, 0.5, 1.0), (3, 0.003, 0.7, 1.5), (4, 0.01, 0.0, 2.5)],
)
def test_spatial10_samples_are_those_planned(
    steps: int, dt_s: float, hold_s: float, period_s: float
) -> None:
    gait = Spatial10GaitParams.load(
        steps=steps,
        dt_s=dt_s,
        hold_s=hold_s,
        step_period_s=period_s,
        double_support_s=0.4 * period_s,
        n_preview=100,
    )
    assert gait.samples == plan_spatial10(Spatial10Params.load(), gait).joints.t.size


def test_memory_grows_by_the_measured_line_per_sample() -> None:
    table = costs()
    margin = 1.25
    short, long = (Planar6GaitParams.load(steps=k) for k in (10, 1010))
    per_step = gait_estimate(long).memory_bytes - gait_estimate(short).memory_bytes
    # 1000 steps of 100 samples, 720 B each, with the margin.
    assert per_step / 1000 == pytest.approx(margin * 100 * table["planar6_plan"].bytes_per_unit)
    assert table["planar6_plan"].bytes_per_unit == pytest.approx(720.0)
    a, b = (Spatial10GaitParams.load(steps=k) for k in (10, 20))
    ten_steps = gait_estimate(b).memory_bytes - gait_estimate(a).memory_bytes
    assert ten_steps == pytest.approx(margin * 100_000 * 640.0)  # 10 s a step at 1 kHz


def test_streamed_csv_does_not_grow_and_decimation_shortens_it() -> None:
    gait = Spatial10GaitParams.load(steps=40)
    plan = gait_estimate(gait)
    with_csv = gait_estimate(gait, out=True, plots=False, gif=False)
    tenth = gait_estimate(gait, out=True, plots=False, gif=False, decimate=10)
    assert with_csv.memory_bytes - plan.memory_bytes == pytest.approx(1.25 * 15e6)
    assert tenth.memory_bytes == with_csv.memory_bytes
    csv_s = with_csv.time_s - plan.time_s
    assert tenth.time_s - plan.time_s == pytest.approx(1.8 + (csv_s - 1.8) / 10, rel=1e-3)


def test_the_planar6_animation_holds_at_most_its_frames() -> None:
    assert frame_count(1021, 0.01) == 205  # the default walk: every 5th sample, as before
    assert frame_count(100_001, 0.01) == MAX_FRAMES
    assert frame_count(10**9, 0.001) <= MAX_FRAMES
    long = Planar6GaitParams.load(steps=100_000)
    gif = gait_estimate(long, out=True, plots=False, gif=True)
    no_gif = gait_estimate(long, out=True, plots=False, gif=False)
    assert gif.time_s - no_gif.time_s < 0.3 * MAX_FRAMES + 1.0  # bounded however long


_MEASURE = textwrap.dedent(
    """
    import contextlib, io, json, sys
    from biped.cli.app import main
    from biped.resources import measure

    # What the commands import when they run, not at start-up (so that --help stays quick):
    # imported before the fork, so that each figure is what the run adds, as the estimates
    # price it (the memory check itself comes after these imports).
    import rich.console, rich.table
    import biped.actuation.study, biped.gait.zmp_study, biped.jobs.budget, biped.report.files
    import biped.robots.planar6.gait, biped.robots.spatial10.gait

    def command(argv):
        def run():
            with contextlib.redirect_stdout(io.StringIO()):
                assert main(argv) == 0
        return run

    def walk_plan(steps):
        import mujoco
        from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk
        from biped.robots.spatial10 import Spatial10Params
        from biped.robots.spatial10.model import spatial10_mjcf
        from biped.robots.spatial10.mass_model import Spatial10MassModel
        robot = Spatial10Params.load()
        xml = spatial10_mjcf()
        masses = Spatial10MassModel.from_model(mujoco.MjModel.from_xml_string(xml), robot)
        gait = Spatial10GaitParams.load(steps=steps)
        return lambda: plan_walk(robot, gait, masses.zmp_m, 1)

    cases = json.loads(sys.argv[1])
    out = {}
    for name, argv in cases.items():
        run = walk_plan(int(argv[1])) if argv[0] == "walk-plan" else command(argv)
        out[name] = measure(run).memory_bytes
    print(json.dumps(out))
    """
)


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="measures through /proc, fork")
def test_estimates_are_within_a_factor_of_two_above_measured_peaks(tmp_path: Path) -> None:
    out = str(tmp_path / "csv")
    cases: dict[str, tuple[list[str], Estimate]] = {
        "planar6 plan": (
            ["gait", "planar6", "--steps", "1000"],
            gait_estimate(Planar6GaitParams.load(steps=1000)),
        ),
        "planar6 csv": (
            ["gait", "planar6", "--steps", "1000", "--out", out, "--no-plots", "--no-gif"],
            gait_estimate(Planar6GaitParams.load(steps=1000), True, False, False),
        ),
        "spatial10 plan": (
            ["gait", "spatial10", "--steps", "10"],
            gait_estimate(Spatial10GaitParams.load(steps=10)),
        ),
        "motor": (
            ["motor", "compare", "--pid-dt-ms", "0.02"],
            motor_study_estimate(StudyConfig.load(pid_sample_time_s=2e-5)),
        ),
        "walk plan": (
            ["walk-plan", "5"],
            walk_plan_estimate(Spatial10GaitParams.load(steps=5), zmp_passes=1),
        ),
    }
    environment = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, json.dumps({k: v[0] for k, v in cases.items()})],
        capture_output=True,
        text=True,
        timeout=600,
        env=environment,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    measured = json.loads(done.stdout.strip().splitlines()[-1])
    ratios = {name: cases[name][1].memory_bytes / measured[name] for name in cases}
    assert all(1.0 <= ratio <= FACTOR for ratio in ratios.values()), ratios


def test_fixed_size_studies_have_fixed_estimates() -> None:
    assert zmp_study_estimate().memory_bytes == pytest.approx(1.25 * 195e6)
    assert zmp_study_estimate(plots=True).memory_bytes == pytest.approx(1.25 * (195e6 + 160e6))
    coarse = motor_study_estimate(StudyConfig.load())
    fine = motor_study_estimate(StudyConfig.load(pid_sample_time_s=1e-5))
    # 4 PID runs of 30000 samples instead of 3000, 75 B each.
    assert fine.memory_bytes - coarse.memory_bytes == pytest.approx(1.25 * 4 * 27_000 * 75.0)
