"""A reproduce row's status follows its value: an explained row stays explained only within
the band its explanation accounts for."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import pytest

from biped.jobs.reproduce import ReproduceOptions, run_reproduce
from biped.jobs.reproduce_bands import within_band
from biped.report.reproduce import Row, Status, misprint_status, model_status, status_of
from biped.robots import theses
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

    row = _row("s001.fig_3_32")  # the thesis' servo settles at N = 1571 (0.1 %), 1056 (1 %)
    recorded = explained_values(row.id)
    assert row.status is Status.EXPLAINED and recorded is not None
    assert relative_band() == 0.1
    key = "n_settled_printed_plant"
    value = recorded[key]
    assert row.values[key] == value == 1571.0
    inside = dataclasses.replace(row, values={**recorded, key: value * 1.099})
    assert within_band(inside).status is Status.EXPLAINED
    for drifted in (value * 1.101, value * 0.899, value * 3.0):
        moved = within_band(dataclasses.replace(row, values={**recorded, key: drifted}))
        assert moved.status is Status.UNEXPLAINED
        assert key in moved.explanation and "left its band" in moved.explanation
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
    # Fig. 3.32 (the 1 % reading) and the exact plant's gains (its two claims checked).
    assert explained == ["s001.sec_3_5_2.gains_exact_plant", "s001.fig_3_32"]
    for row_id in explained:
        assert explained_values(row_id), row_id


def test_the_misprint_rule() -> None:
    # One value of three or more outside, the others within: a misprint.
    assert misprint_status([True, False, True]) is Status.MISPRINT
    assert misprint_status([True, True, True, True, False]) is Status.MISPRINT
    assert misprint_status([True, True, True]) is Status.REPRODUCED
    # Two outside, or one of two: the design does not match, nothing says which is wrong.
    assert misprint_status([False, False, True, True]) is Status.UNEXPLAINED
    assert misprint_status([True, False]) is Status.UNEXPLAINED
    assert misprint_status([True, False], explained=True) is Status.EXPLAINED
    assert model_status(True) is Status.MODEL and model_status(False) is Status.UNEXPLAINED


def _printed_but(changes: dict[tuple[str, str], float]) -> Callable[[str, str], float]:
    def printed(name: str, key: str) -> float:
        return changes.get((name, key), theses.printed(name, key))

    return printed


def test_a_misprint_row_follows_the_printed_values(monkeypatch: pytest.MonkeyPatch) -> None:
    table = "s001.table_3_2.q_ec_1e5"
    row = _row(table)
    assert row.status is Status.MISPRINT
    assert "k2 is printed 254.75, computed 354.75" in row.explanation
    assert row.thesis_value == "[198.98, 74.142, 10.621, 254.75, 316.23]"
    # Printed as computed, the row reproduces; with a second gain off (K3c), the rule sees
    # two and calls neither a misprint.
    fixed = {("s001_table_3_2", "q1e5_k2"): 354.75}
    monkeypatch.setattr(spatial10_reproduce, "printed", _printed_but(fixed))
    assert _row(table).status is Status.REPRODUCED
    fixed.clear()
    fixed[("s001_table_3_2", "q1e5_k3")] = 300.0
    assert _row(table).status is Status.UNEXPLAINED
    # §3.5.2's gains: the printed 144.6 is read as printed, and is the one misprint.
    monkeypatch.undo()
    gains = _row("s001.sec_3_5_2.gains")
    assert gains.status is Status.MISPRINT and "144.06 where 144.6 is printed" in gains.explanation
    monkeypatch.setattr(
        spatial10_reproduce,
        "printed",
        _printed_but({("s001_sec_3_5_2", "minus_k1x_1"): 144.06}),
    )
    assert _row("s001.sec_3_5_2.gains").status is Status.REPRODUCED


def test_fig_3_32_is_judged_on_the_thesis_servo(monkeypatch: pytest.MonkeyPatch) -> None:
    row = _row("s001.fig_3_32")
    assert row.values["n_settled_printed_plant"] == 1571.0  # +57 %: outside ±25 %
    assert row.values["n_settled_printed_plant_1pct"] == 1056.0  # +6 %: the explanation
    assert row.status is Status.EXPLAINED
    for printed_n, status in ((1400.0, Status.REPRODUCED), (500.0, Status.UNEXPLAINED)):
        monkeypatch.setattr(
            spatial10_reproduce,
            "printed",
            _printed_but({("s001_sec_3_5_2", "k2_settles_n"): printed_n}),
        )
        assert within_band(_row("s001.fig_3_32")).status is status, printed_n


def test_the_observer_is_judged_at_the_sampling_time_of_the_printed_l1(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from biped.robots.spatial10 import reproduce_joint

    row = _row("s001.sec_5_1_5.observer")
    assert row.values["sample_time_for_l1_s"] == pytest.approx(9.374e-3, rel=1e-3)
    assert row.values["convergence_at_l1_s"] == pytest.approx(0.0562, abs=1e-3)
    assert row.values["convergence_s"] == pytest.approx(0.007, abs=1e-9)  # at T = 1 ms
    assert row.status is Status.UNEXPLAINED
    monkeypatch.setattr(
        reproduce_joint,
        "printed",
        _printed_but({("s001_sec_5_1_5", "observer_converges"): 0.05}),
    )
    assert _row("s001.sec_5_1_5.observer").status is Status.REPRODUCED


def test_the_walks_zmp_errors_are_judged_on_the_thesis_servo(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    row = _row("s001.sec_4_3.zmp_errors")
    assert row.values["printed_x_mm"] == pytest.approx(0.1103, abs=1e-4)  # +84 % of 0.06
    assert row.status is Status.UNEXPLAINED
    assert "10 s steps, 5 s single and 5 s double support" in row.explanation
    monkeypatch.setattr(
        spatial10_reproduce,
        "printed",
        _printed_but({("s001_sec_4_3", "max_error_x"): 0.1}),
    )
    assert _row("s001.sec_4_3.zmp_errors").status is Status.REPRODUCED


def test_a_hung_row_agrees_by_a_model_and_says_how_many_values_it_assumes(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from biped.robots.planar6 import reproduce_ch6
    from biped.robots.planar6.reproduce import assumed_parameters, printed_deg

    assert assumed_parameters() == 43
    row = _row("s000.fig_6_38")  # right ankle, PID I: ours 10.67° against 8.682°, ±2.03°
    assert row.status is Status.MODEL and row.values["assumed_parameters"] == 43.0
    assert "43 assumed parameters" in row.tolerance
    ours = row.values["steady_error_deg"]
    # The printed value 3° further from ours: the same model no longer agrees.
    monkeypatch.setattr(
        reproduce_ch6,
        "printed_deg",
        lambda c, j, s: (
            (ours - 3.0, "x") if (c, j, s) == ("pid_I", "ankle", "right") else printed_deg(c, j, s)
        ),
    )
    assert _row("s000.fig_6_38").status is Status.UNEXPLAINED


def test_printed_digits_are_shown_as_printed() -> None:
    assert theses.printed_text("s000_table_6_1", "pd_II_ankle_right") == "5.825"
    assert theses.printed_text("s000_table_6_1", "pd_II_knee_right") == "20.40"
    assert theses.printed_text("s001_table_3_2", "q1e12_k1_1") == "125690"
    row = _row("s000.table_6_1.pd_II")
    assert row.thesis_value == "ankle 5.825 / 6.972, knee 20.40 / 21.35, hip 7.42 / 9.445"
    assert _row("s000.fig_6_17").thesis_value.startswith("20.40°")
