"""A walk's report read without the code: plots in the summary's units, figures in words,
the verdict first, the command, versions and changed parameters, and an HTML twin."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from biped.params import ParameterSet
from biped.report.provenance import Provenance, parameter_changes, versions
from biped.report.walk_page import Plot, ReportPage, Table, html_page, markdown_page, video_file
from biped.report.walk_plots import footprint_labels, margin_figure, support_figure, zmp_figure
from biped.report.walk_report import error_grid, joint_grid
from biped.report.walk_words import (
    check_rows,
    length_mm,
    saturation_words,
    speed_words,
    verdict_sentence,
)
from biped.sim.walk_verdict import Check, WalkVerdict

RNG = np.random.default_rng(7)
T = np.linspace(0.0, 2.0, 201)
NAMES = ("a", "b", "c")


def _ok() -> WalkVerdict:
    return WalkVerdict(
        fell=False,
        checks=(
            Check("longest_edge_time_s", "stable", 0.0, 0.05, False),
            Check("foot_slip_m", "stable", 2e-5, 0.02, False),
            Check("zmp_rms_error_m", "tracked", 0.0012, 0.04, False),
            Check("max_tracking_error_deg", "tracked", 0.03, 10.0, False),
        ),
    )


def test_the_error_plot_draws_desired_minus_measured_in_degrees() -> None:
    q_ref = RNG.normal(size=(T.size, 3))
    q = q_ref + 1e-3 * RNG.normal(size=(T.size, 3))
    figure = error_grid(T, q_ref - q, NAMES, "error")
    for j, ax in enumerate(figure.axes[:3]):
        (line,) = [line for line in ax.lines if len(line.get_xdata()) == T.size]
        np.testing.assert_allclose(line.get_ydata(), np.degrees(q_ref - q)[:, j], rtol=0, atol=0)
        largest = float(np.abs(np.degrees(q_ref - q)[:, j]).max())
        assert ax.texts[0].get_text() == f"largest {largest:.3g} deg"
        assert ax.get_ylabel() == f"{NAMES[j]} [deg]"
    assert figure.get_suptitle() == "error"


def test_the_joint_plot_says_which_line_is_which() -> None:
    q = RNG.normal(size=(T.size, 3))
    figure = joint_grid(T, q, q + 0.01, NAMES, "joints")
    labels = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert labels == ["desired (plan)", "measured"]
    np.testing.assert_array_equal(figure.axes[1].lines[1].get_ydata(), np.degrees(q[:, 1] + 0.01))
    assert figure.get_suptitle() == "joints"


def test_the_zmp_plot_is_in_millimetres_with_a_title_and_named_lines() -> None:
    plan = RNG.normal(size=(T.size, 2)) * 0.1
    cop = plan + 0.002
    figure = zmp_figure(T, plan, cop, "zmp title")
    assert figure.get_suptitle() == "zmp title"
    x, y = figure.axes
    assert (x.get_ylabel(), y.get_ylabel()) == ("x [mm]", "y [mm]")
    np.testing.assert_allclose(y.lines[0].get_ydata(), 1000.0 * plan[:, 1], rtol=1e-15)
    np.testing.assert_allclose(x.lines[1].get_ydata(), 1000.0 * cop[:, 0], rtol=1e-15)
    names = [t.get_text() for t in x.get_legend().get_texts()]
    assert names == ["planned ZMP", "measured centre of pressure"]


def test_the_margin_plot_names_each_point_and_polygon() -> None:
    figure = margin_figure(T, T * 0 + 0.1, T * 0 + 0.09, T * 0 + 0.08, "margins")
    (ax,) = figure.axes
    assert ax.get_title() == "margins" and ax.get_ylabel() == "distance inside the edge [mm]"
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert names == [
        "planned ZMP, in the planned support",
        "measured centre of pressure, in the planned support",
        "measured centre of pressure, in the actual contact polygon (stability margin)",
    ]
    np.testing.assert_allclose(ax.lines[2].get_ydata(), 80.0, rtol=1e-12)


def test_the_view_from_above_draws_every_footprint_to_one_scale_in_mm() -> None:
    square = np.array([[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05]])
    prints = [square + np.array(shift) for shift in ([0.0, 0.1], [0.0, -0.1], [0.2, 0.1])]
    path = np.column_stack([np.linspace(0, 0.2, 50), np.zeros(50)])
    figure = support_figure(prints, path, path + 0.001, "above", labels=["L0", "R1", "L2"])
    (ax,) = figure.axes
    assert ax.get_aspect() == 1.0
    assert len(ax.patches) == 3
    np.testing.assert_allclose(ax.patches[2].get_xy()[:4], 1000.0 * prints[2], rtol=1e-15)
    assert [t.get_text() for t in ax.texts] == ["L0", "R1", "L2"]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x, forward [mm]", "y, left [mm]")
    assert footprint_labels(("left", "right", "left")) == ["L0", "R1", "L2"]


def test_speed_and_saturation_are_said_with_their_direction() -> None:
    assert speed_words(2.9) == "simulated 2.9× faster than real time"
    assert speed_words(0.25) == "simulated 4.0× slower than real time"
    assert saturation_words(("a", "b"), [0.0, 0.0]) == "no joint saturated"
    assert saturation_words(("a", "b"), [1.0, 12.34]) == (
        "b, 12.3 % of the control periods at its limit"
    )
    assert length_mm(0.0123) == "12.3 mm" and length_mm(math.nan) == "-"
    assert length_mm(None) == "-" and length_mm(-4e-6) == "0.0 mm"
    assert length_mm(-0.0123, 2) == "-12.30 mm"


def test_the_verdict_sentence_says_what_failed_and_by_how_much() -> None:
    assert verdict_sentence(_ok()) == ("**Verdict: ok** — did not fall, stable, tracked its plan.")
    slipped = WalkVerdict(False, (Check("foot_slip_m", "stable", 0.031, 0.02, False),))
    assert verdict_sentence(slipped) == (
        "**Verdict: unstable** — did not fall, was not stable: largest foot slip while "
        "planned down 31.00 mm, more than the 20.00 mm allowed, tracked its plan."
    )
    drifted = WalkVerdict(False, (Check("zmp_rms_error_m", "tracked", 0.04933, 0.04, False),))
    assert verdict_sentence(drifted) == (
        "**Verdict: off its plan** — did not fall, stable, did not track its plan: RMS "
        "distance of the centre of pressure from the planned ZMP 49.33 mm, more than the "
        "40.00 mm allowed."
    )
    fell = WalkVerdict(True, _ok().checks)
    assert verdict_sentence(fell, "at t = 1.93 s (trunk tilted) after 1 of 10 steps") == (
        "**Verdict: fell** — it fell at t = 1.93 s (trunk tilted) after 1 of 10 steps."
    )
    assert verdict_sentence(None, missing="six controllers compared").startswith(
        "**Verdict: none** — six controllers compared"
    )
    assert check_rows(_ok())[1] == (
        "stable",
        "largest foot slip while planned down",
        "0.02 mm",
        "at most 20.00 mm",
        "pass",
    )
    assert check_rows(slipped)[0][2:] == ("31.00 mm", "at most 20.00 mm", "FAIL")


def _page(verdict: WalkVerdict | None = None) -> ReportPage:
    return ReportPage(
        title="robot walking",
        verdict=verdict if verdict is not None else _ok(),
        figures=(("fell", "no"), ("largest joint tracking error", "0.03 deg")),
        plots=(Plot("tracking.png", "Joint angles", "how to read it"), Plot("zmp.png", "ZMP")),
        data=(("log.csv", "every sample"),),
        tables=(Table.from_markdown("Errors", "| joint [deg] | x |\n|---|---|\n| Knee | 1.0 |\n"),),
    )


def _about(shipped: ParameterSet, used: ParameterSet) -> Provenance:
    return Provenance(
        "biped walk --robot planar6", versions(), used.file, parameter_changes(shipped, used)
    )


def test_summary_md_leads_with_the_verdict_then_command_versions_and_changes() -> None:
    shipped = ParameterSet.shipped("planar6.toml")
    used = shipped.with_overrides({"gains_pid_II": {"kp1": 25}, "geometry": {"l1": 31}}, "mine")
    text = markdown_page(_page(), _about(shipped, used), None)
    lines = text.splitlines()
    assert lines[0] == "# robot walking"
    assert lines[2] == "**Verdict: ok** — did not fall, stable, tracked its plan."
    assert lines[4] == "Made by `biped walk --robot planar6`."
    assert re.fullmatch(
        r"Versions: biped \S+, Python \d+\.\d+\.\d+, MuJoCo \S+, NumPy \S+\.", lines[6]
    )
    assert lines[8] == (
        "Parameters: `planar6.toml` with 2 entries changed from the shipped defaults:"
    )
    kp1 = shipped.sections["gains_pid_II"]["kp1"]
    assert f"| gains_pid_II.kp1 | {kp1.value_as_written:g} {kp1.unit} | 25 {kp1.unit} | mine |" in (
        text
    )
    assert "| geometry.l1 | 0.3 m | 31 m | mine |" in text  # a bare number in the entry's unit
    # The verdict's figure is said once, with its limit; no raw key or Python literal.
    assert text.count("largest joint tracking error") == 1
    assert (
        "| tracked its plan | largest joint tracking error | 0.03 deg | at most 10.00 deg | pass |"
        in text
    )
    for literal in ("None", "True", "False", "_m |", "_deg |"):
        assert literal not in text
    assert "![Joint angles](tracking.png)" in text and "![ZMP](zmp.png)" in text
    assert "- Video: none (not written)" in text
    for name in ("log.csv", "parameters.json", "summary.json"):
        assert f"- [{name}]({name}): " in text
    assert "| Knee | 1.0 |" in text


def test_the_shipped_parameters_are_said_to_be_unchanged() -> None:
    shipped = ParameterSet.shipped("spatial10.toml")
    text = markdown_page(_page(), _about(shipped, shipped), "walk.gif")
    assert "Parameters: `spatial10.toml` as shipped (none overridden)." in text
    assert "- Video: [walk.gif](walk.gif)" in text


def test_index_html_has_the_same_content_and_plays_the_video(tmp_path: Path) -> None:
    shipped = ParameterSet.shipped("planar6.toml")
    used = shipped.with_overrides({"gains_pid_II": {"kp1": 25}}, "mine")
    about = _about(shipped, used)
    assert video_file(tmp_path) is None
    (tmp_path / "walk.gif").write_bytes(b"GIF89a")
    assert video_file(tmp_path) == "walk.gif"
    gif = html_page(_page(), about, video_file(tmp_path))
    assert '<img src="walk.gif" alt="the walk">' in gif and "<video" not in gif
    (tmp_path / "walk.mp4").write_bytes(b"")
    assert video_file(tmp_path) == "walk.mp4"
    page = html_page(_page(), about, video_file(tmp_path))
    assert '<video controls preload="metadata" src="walk.mp4"></video>' in page
    assert '<p class="verdict ok"><strong>Verdict: ok</strong> — did not fall' in page
    assert "<code>biped walk --robot planar6</code>" in page
    assert "<td>gains_pid_II.kp1</td>" in page and "<td>25 %/rad</td>" in page
    images = re.findall(r'<img src="([^"]+)"', page)
    assert images == ["tracking.png", "zmp.png"]
    assert "<td>Knee</td><td>1.0</td>" in page
    failed = WalkVerdict(False, (Check("foot_slip_m", "stable", 0.031, 0.02, False),))
    assert '<p class="verdict failed">' in html_page(_page(failed), about, None)


@pytest.mark.parametrize("robot", ["planar6.toml", "spatial10.toml"])
def test_parameter_changes_name_the_old_and_new_value(robot: str) -> None:
    shipped = ParameterSet.shipped(robot)
    section = "contact"
    key = next(iter(shipped.sections[section]))
    used = shipped.with_overrides({section: {key: {"value": 0.5}}}, "file.toml")
    (change,) = parameter_changes(shipped, used)
    old = shipped.sections[section][key]
    assert change.key == f"{section}.{key}"
    assert (change.old, change.old_unit) == (old.value_as_written, old.unit)
    assert (change.new, change.new_unit, change.source) == (0.5, old.unit, "file.toml")
    assert parameter_changes(shipped, shipped) == ()
