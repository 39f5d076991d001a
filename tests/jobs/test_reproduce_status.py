"""A reproduce row's status follows its value: an explained row stays explained only within
the band its explanation accounts for."""

from __future__ import annotations

import dataclasses

import pytest

from biped.jobs.reproduce import ReproduceOptions, run_reproduce
from biped.report.reproduce import Row, Status, status_of
from biped.robots.spatial10 import reproduce as spatial10_reproduce

ROW = "s001.sec_3_5_2.gains_exact_plant"


def _row(row_id: str) -> Row:
    (row,) = run_reproduce(ReproduceOptions(only=(row_id,), figures=False)).rows
    return row


def test_status_of_a_value_in_and_out_of_its_bands() -> None:
    assert status_of(True, False) is Status.REPRODUCED
    assert status_of(False, True) is Status.EXPLAINED
    assert status_of(False, False) is Status.UNEXPLAINED


def test_the_exact_plant_gains_are_explained_only_while_their_explanation_holds(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    row = _row(ROW)
    assert row.status is Status.EXPLAINED
    assert row.values["k1e"] == pytest.approx(0.31432026, rel=1e-6)  # 3.8e-4 from 0.3142
    assert row.values["spectral_radius_printed_gains"] > 1.0
    # The same design with the printed Q = 0.12 (K1e = 0.3443, 9.6 % off): the explanation's
    # "K1e = 0.3143, the printed 0.3142 to 3 digits" no longer holds, and the row says so.
    design = spatial10_reproduce.project_servo
    monkeypatch.setattr(
        spatial10_reproduce,
        "project_servo",
        lambda q_e=None, n_preview=0: design(0.12 if q_e is None else q_e, n_preview),
    )
    drifted = _row(ROW)
    assert drifted.values["k1e"] == pytest.approx(0.34426343, rel=1e-6)
    assert drifted.status is Status.UNEXPLAINED


def test_an_explained_row_that_leaves_its_recorded_band_is_unexplained() -> None:
    from biped.jobs.reproduce_bands import explained_values, relative_band, within_band

    row = _row("s000.fig_6_39")  # hung PID II, right ankle: 3.49 deg against the thesis'
    recorded = explained_values(row.id)
    assert row.status is Status.EXPLAINED and recorded is not None
    assert relative_band() == 0.1
    value = recorded["steady_error_deg"]
    assert row.values["steady_error_deg"] == pytest.approx(value, rel=1e-6)
    inside = dataclasses.replace(row, values={"steady_error_deg": value * 1.099})
    assert within_band(inside).status is Status.EXPLAINED
    for drifted in (value * 1.101, value * 0.899, value * 3.0):
        moved = within_band(dataclasses.replace(row, values={"steady_error_deg": drifted}))
        assert moved.status is Status.UNEXPLAINED
        assert "steady_error_deg" in moved.explanation and "left its band" in moved.explanation
    # An explained row with nothing recorded is not explained either.
    unknown = dataclasses.replace(row, id="s000.no_such_row")
    assert within_band(unknown).status is Status.UNEXPLAINED
    # A reproduced row is left as it is whatever its value.
    reproduced = dataclasses.replace(row, status=Status.REPRODUCED, values={})
    assert within_band(reproduced) is reproduced


def test_every_explained_row_is_recorded_with_the_values_it_has() -> None:
    import json
    from pathlib import Path

    from biped.jobs.reproduce_bands import explained_values

    statuses = json.loads(
        (Path(__file__).parents[1] / "data" / "reproduce_status.json").read_text("utf-8")
    )
    explained = [i for i, s in statuses.items() if s == Status.EXPLAINED.value]
    assert len(explained) == 19
    for row_id in explained:
        assert explained_values(row_id), row_id
