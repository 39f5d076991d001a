"""``biped reproduce``: every row's status as recorded, and the headline figures pinned.

The report is computed once for the module (no figures: ``--fast``); the statuses must match
``tests/data/reproduce_status.json``, so that a figure that stops reproducing, or starts to,
fails here. The headline figures docs/physics.md quotes are pinned to tight tolerances. A
second run into the same folder must compute nothing: every row comes from the cache.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from biped.cli.app import main
from biped.errors import ValidationError
from biped.jobs.reproduce import ReproduceOptions, all_row_ids, run_reproduce, write_reproduce
from biped.report.reproduce import Coverage, Row, Status
from biped.report.reproduce_page import ReproduceReport, summary_markdown
from biped.report.run_cache import RunCache, cache_key, dependency_versions, source_hash
from biped.robots.planar6.hung_result import thesis_tables_deg
from biped.robots.planar6.reproduce import tolerance_deg
from biped.robots.planar6.reproduce_ch6 import figure_number
from biped.robots.spatial10.reproduce import printed_plant_servo, project_servo
from biped.robots.theses import inventory, printed

RECORDED = json.loads(
    (Path(__file__).parents[1] / "data" / "reproduce_status.json").read_text(encoding="utf-8")
)


@pytest.fixture(scope="module")
def report() -> ReproduceReport:
    return run_reproduce(ReproduceOptions(figures=False))


@pytest.fixture(scope="module")
def rows(report: ReproduceReport) -> dict[str, Row]:
    return {row.id: row for row in report.rows}


@pytest.mark.slow
def test_the_readme_shows_the_reports_summary(report: ReproduceReport) -> None:
    readme = (Path(__file__).parents[2] / "README.md").read_text(encoding="utf-8")
    assert summary_markdown(report) in readme


def test_every_row_is_recorded() -> None:
    assert list(all_row_ids()) == list(RECORDED)


@pytest.mark.slow
def test_every_row_keeps_its_recorded_status(rows: dict[str, Row]) -> None:
    changed = {
        i: f"{RECORDED[i]} -> {row.status.value}"
        for i, row in rows.items()
        if row.status.value != RECORDED[i]
    }
    assert not changed, changed


@pytest.mark.slow
def test_hung_pid_ii_steady_errors_are_pinned(rows: dict[str, Row]) -> None:
    # Measured (docs/physics.md): ankle 3.5/9.3, knee 8.2/8.2, hip 6.5/6.7 deg.
    values = rows["s000.table_6_2.pid_II"].values
    ours = [
        values[f"{j}_deg"] for j in ("r_ankle", "r_knee", "r_hip", "l_hip", "l_knee", "l_ankle")
    ]
    np.testing.assert_allclose(ours, [3.49, 8.24, 6.49, 6.73, 8.17, 9.34], atol=0.3)


@pytest.mark.slow
def test_hung_computed_torque_errors_are_pinned(rows: dict[str, Row]) -> None:
    values = rows["s000.sec_6_3.computed_torque"].values
    ours = [
        values[f"{j}_deg"] for j in ("r_ankle", "r_knee", "r_hip", "l_hip", "l_knee", "l_ankle")
    ]
    np.testing.assert_allclose(ours, [1.74, 1.85, 1.55, 1.33, 1.67, 1.66], atol=0.3)


@pytest.mark.slow
def test_free_walks_centre_of_pressure_rms_is_pinned(rows: dict[str, Row]) -> None:
    values = rows["s001.sec_4_3.physics"].values
    # Table 4.1's walk: 12.4 mm on the thesis' plan, 4.9 mm with the leg masses corrected;
    # the brisk walk: 9.2 and 2.0 mm.
    assert values["table_4_1_cop_rms_mm"] == pytest.approx(12.45, abs=0.3)
    assert values["table_4_1_corrected_cop_rms_mm"] == pytest.approx(4.93, abs=0.3)
    assert values["brisk_cop_rms_mm"] == pytest.approx(9.25, abs=0.3)
    assert values["brisk_corrected_cop_rms_mm"] == pytest.approx(2.02, abs=0.3)


def test_the_printed_gains_come_from_the_printed_plant_and_q() -> None:
    servo = printed_plant_servo()
    section = "s001_sec_3_5_2"
    assert servo.k_e == pytest.approx(printed(section, "k1e"), abs=5e-5)  # 0.31422
    np.testing.assert_allclose(
        -servo.k_x,
        [144.06, printed(section, "minus_k1x_2"), printed(section, "minus_k1x_3")],
        rtol=2e-5,
    )
    # The earlier reading, Q_e = 0.1 on the exact plant, gives K1e = 0.31432 and a K1x far
    # from the printed one.
    exact = project_servo()
    assert exact.k_e == pytest.approx(0.31432, abs=1e-5)
    np.testing.assert_allclose(-exact.k_x, [235.854, 88.606, 12.072], atol=1e-3)


def test_an_unknown_row_is_refused_with_the_valid_ids() -> None:
    with pytest.raises(ValidationError, match=re.escape("s001.table_4_1")):
        run_reproduce(ReproduceOptions(only=("s001.nope",)))


def test_cli_refuses_an_unknown_row_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["reproduce", "--only", "nope", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("biped: error: --only = 'nope' is invalid")
    assert not (tmp_path / "r").exists()


def test_cli_writes_a_self_contained_page_and_reuses_its_cache(tmp_path: Path) -> None:
    out = tmp_path / "report"
    args = ["reproduce", "--only", "s001.table_4_1", "--only", "s001.fig_3_32", "--out", str(out)]
    assert main(args) == 0
    page = (out / "reproduce.html").read_text(encoding="utf-8")
    assert "data:image/png;base64," in page and 'src="http' not in page
    assert "<h2>Errata</h2>" in page and "144.06" in page
    data = json.loads((out / "reproduce.json").read_text(encoding="utf-8"))
    # Fig. 3.32 differs on the thesis' own servo at 0.1 % of the peak (N = 1571) and is
    # explained by the 1 % reading (N = 1056); Table 4.1 reproduces.
    assert [r["status"] for r in data["rows"]] == [
        Status.EXPLAINED.value,
        Status.REPRODUCED.value,
    ]
    # The run is named: commit, sources, versions, date, CPU.
    run = data["run"]
    assert run["source_hash"] == source_hash() and run["libraries"] == dependency_versions()
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", run["date_utc"])
    assert run["python"] and run["host_cpu"] and run["commit"]
    assert f"sources {source_hash()[:16]}" in page
    assert (out / "figures" / "fig_3_32.png").is_file()
    assert main(args) == 0  # an earlier report is replaced without --overwrite


def test_the_cache_returns_what_it_kept(tmp_path: Path) -> None:
    calls: list[int] = []

    def compute() -> dict[str, np.ndarray]:
        calls.append(1)
        return {"rms": np.array(0.0049)}

    first = RunCache(tmp_path / "a").arrays({"walk": "x"}, compute)
    again = RunCache(tmp_path / "b", earlier=tmp_path / "a").arrays({"walk": "x"}, compute)
    other = RunCache(tmp_path / "b").arrays({"walk": "y"}, compute)
    assert len(calls) == 2 and float(again["rms"]) == float(first["rms"]) == float(other["rms"])
    assert len(list((tmp_path / "b").glob("*.npz"))) == 2  # the earlier entry was carried over


def test_written_markdown_has_the_summary_table(tmp_path: Path) -> None:
    report = run_reproduce(ReproduceOptions(only=("s001.table_3_2",), figures=False))
    write_reproduce(report, tmp_path)
    text = (tmp_path / "reproduce.md").read_text(encoding="utf-8")
    # Three rows reproduce; Q_ec = 1e5's K2c is a misprint (254.75 printed, 354.75 computed).
    assert "| all | 3 | 0 | 1 | 0 | 0 | 0 | 0 | 4 |" in text
    assert "| thesis | reproduced | agrees, by a model with assumed parameters | differs " in text
    assert "## Every numbered figure and table" in text and "Figs. 6.2-6.49" in text


def test_a_second_run_recomputes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    options = ReproduceOptions(only=("s001.fig_3_4", "s001.table_4_1"))
    first_cache = RunCache(tmp_path / "a")
    first = run_reproduce(options, first_cache)
    assert first_cache.hits == [] and len(first_cache.misses) == 4  # 2 rows, 2 theses' errata

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("recomputed")

    # Every library call the two rows and the errata make now fails: they must not run.
    monkeypatch.setattr("biped.gait.zmp_study.load_study_parameters", refuse)
    monkeypatch.setattr("biped.robots.spatial10.reproduce.inverse_kinematics", refuse)
    monkeypatch.setattr("biped.robots.spatial10.reproduce.printed_plant_servo", refuse)
    again_cache = RunCache(tmp_path / "b", earlier=tmp_path / "a")
    again = run_reproduce(options, again_cache)
    assert again_cache.misses == [] and sorted(again_cache.hits) == sorted(first_cache.misses)
    assert again.rows == first.rows and again.errata == first.errata
    assert (first.cached_rows, again.cached_rows) == (0, 2)
    # The cold time is kept with the rows: a cached run reports the first run's.
    assert first.cold_s > 0.0 and again.cold_s == first.cold_s
    assert again.wall_s < first.wall_s
    assert [f.png for f in again.rows[0].figures] == [f.png for f in first.rows[0].figures]
    changed = RunCache(tmp_path / "c", earlier=tmp_path / "a")
    monkeypatch.undo()
    run_reproduce(ReproduceOptions(only=("s001.table_4_1",), figures=False), changed)
    assert len(changed.misses) == 1  # the row without figures is another entry; errata hit


def test_a_cache_key_names_every_input() -> None:
    base = cache_key({"row": "x", "figures": True})
    assert base == cache_key({"figures": True, "row": "x"})  # canonical order
    assert base != cache_key({"row": "x", "figures": False})
    assert len(source_hash()) == 64 and source_hash() == source_hash()
    assert set(dependency_versions()) >= {"numpy", "scipy", "mujoco"}


def test_a_row_survives_its_cache_document() -> None:
    report = run_reproduce(ReproduceOptions(only=("s001.fig_3_4",)))
    row = report.rows[0]
    assert row.figures and Row.from_document(json.loads(json.dumps(row.as_document()))) == row
    with pytest.raises(ValidationError, match="cache entry"):
        Row.from_document({"id": "x"})


def test_every_row_and_every_numbered_figure_is_in_the_inventory() -> None:
    coverage = inventory()
    ids = all_row_ids()
    assert [i for i in ids if not any(c.covers(i) for c in coverage)] == []
    # Every name an item gives is a row (or the prefix of rows); every item without rows
    # says why.
    for item in coverage:
        for name in item.rows:
            assert any(Coverage("", "", "", (name,), "").covers(i) for i in ids), name
        assert item.rows or item.reason
    assert {c.thesis for c in coverage} == {"seed 000", "seed 001"}


def test_chapter_6_figures_are_numbered_as_the_list_of_figures() -> None:
    # List of Figures, seed 000: 6.2 right ankle (I), 6.17 error right knee (II),
    # 6.37 performance left hip (II) of the PID, 6.49 its error.
    assert figure_number("pd", "performance", 0, 0) == 2
    assert figure_number("pd", "error", 1, 1) == 17
    assert figure_number("pid", "performance", 5, 1) == 37
    assert figure_number("pid", "error", 5, 1) == 49
    numbers = [int(i.rsplit("_", 1)[1]) for i in all_row_ids() if i.startswith("s000.fig_6_")]
    assert numbers == list(range(2, 50))
    # The hung rows' tolerance is the thesis' own left/right spread: Table 6.1, PD II hips.
    assert tolerance_deg() == pytest.approx(abs(7.42 - 9.445), abs=1e-12)
    assert thesis_tables_deg()["pid_II"]["knee"] == (17.18, 17.52)


@pytest.mark.slow
def test_the_error_figures_carry_the_tables_values(rows: dict[str, Row]) -> None:
    # Fig. 6.41, the right knee's error under PID set II, is Table 6.2's 17.18°; ours is the
    # table row's right knee.
    row = rows["s000.fig_6_41"]
    assert row.thesis_value.startswith("17.18°")
    table = rows["s000.table_6_2.pid_II"].values
    assert row.values["steady_error_deg"] == table["r_knee_deg"]
    assert rows["s000.fig_6_49"].values["steady_error_deg"] == table["l_hip_deg"]
    # Figs. 5.19-5.28: the emulated stack completes its walk and tracks within a degree.
    for n in range(19, 29):
        values = rows[f"s001.fig_5_{n}"].values
        assert values["completed"] == 1.0 and 0.0 < values["rms_error_deg"] < 1.0, n


def test_json_output_is_only_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["reproduce", "--only", "s001.table_4_1", "--json", "--out", str(tmp_path / "r")]
    assert main(args) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["rows"][0]["id"] == "s001.table_4_1"
    assert captured.err == ""  # no progress bar with --json


@pytest.mark.slow
def test_a_separate_row_comes_back_through_the_cache(tmp_path: Path) -> None:
    # The MuJoCo walks' row is computed in a worker process; here a cheap row takes its way.
    from dataclasses import replace

    from biped.jobs.reproduce import _specs, _Workers
    from biped.report.reproduce import ReproduceContext

    spec = replace(next(s for _, s in _specs() if s.id == "s001.table_4_1"), separate=True)
    cache = RunCache(tmp_path / "cache")
    with _Workers([spec], ReproduceContext(figures=False, cache=cache)) as workers:
        assert workers.wait(spec.id) and not workers.wait("s001.fig_3_32")
    assert cache.has({"row": spec.id, "figures": False}) and cache.misses == []
    here = run_reproduce(ReproduceOptions(only=(spec.id,), figures=False), cache)
    assert cache_key({"row": spec.id, "figures": False}) in cache.hits
    assert len(cache.misses) == 2  # only the two theses' errata were computed here
    assert here.rows[0].status is Status.REPRODUCED
