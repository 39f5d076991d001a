"""A walk's report folder holds the MuJoCo model the walk ran on, to open again."""

from __future__ import annotations

from pathlib import Path

import mujoco
import pytest

from biped.jobs.walk import MODEL_FILE, WalkOptions, run_walk
from biped.robots.planar6.model import planar6_mjcf
from biped.robots.spatial10.model import spatial10_mjcf
from biped.sim.walk_result import SUMMARY_KEYS


@pytest.mark.slow
def test_the_spatial10_walk_writes_its_model_and_the_page_names_it(tmp_path: Path) -> None:
    out = tmp_path / "out"
    options = WalkOptions(robot="spatial10", gait="brisk", steps=2)
    outcome = run_walk(options, out, video=False)
    written = (out / MODEL_FILE).read_text(encoding="utf-8")
    assert written == spatial10_mjcf(options.parameters)  # the model the walk compiled
    assert out / MODEL_FILE in outcome.report
    model = mujoco.MjModel.from_xml_string(written)
    assert model.nq == 7 + 10  # the free base and the ten joints
    assert MODEL_FILE in (out / "summary.md").read_text(encoding="utf-8")
    assert f'href="{MODEL_FILE}"' in (out / "index.html").read_text(encoding="utf-8")


@pytest.mark.slow
def test_the_hung_planar6_walk_writes_its_hung_model(tmp_path: Path) -> None:
    out = tmp_path / "out"
    options = WalkOptions(robot="planar6", hung=True, controller="computed_torque", steps=3)
    outcome = run_walk(options, out, video=False)
    written = (out / MODEL_FILE).read_text(encoding="utf-8")
    assert written == planar6_mjcf(options.parameters)  # planar6's hung model, as walked
    # Its summary is every walk's one schema: what a hung walk does not measure is None.
    summary = outcome.summary
    assert list(summary)[: len(SUMMARY_KEYS)] == list(SUMMARY_KEYS)
    assert summary["zmp_max_error_m"] is None and summary["foot_slip_m"] is None
    assert summary["steps_planned"] == summary["steps_completed"] == 3
    assert summary["most_saturated_joint"] in summary["saturated_pct"]  # type: ignore[operator]
    assert 'model="planar6_hung"' in written
    assert mujoco.MjModel.from_xml_string(written).nq == 6 + 1  # the legs and the track
