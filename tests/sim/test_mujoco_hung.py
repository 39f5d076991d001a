"""planar6 hung from its track (seed 000, chapter 6): the thesis' sets and better control."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from biped.robots.planar6.hung import error_table, run_hung, thesis_tables_deg


@pytest.fixture(scope="module")
def runs() -> dict[str, object]:
    return {name: run_hung(name, steps=10) for name in ("pid_II", "pid_ff", "computed_torque")}


def test_computed_torque_tracks_within_the_measured_bound(runs: dict) -> None:
    best = runs["computed_torque"]
    # Measured on Table 4.1's 10-step walk: 1.3-3.2 deg per joint, limited by the 3 A bridge
    # limit on the right hip (13 % of the time) and the stance leg's closed chain.
    assert best.max_steady_error_deg.max() < 3.5
    assert best.max_steady_error_deg.min() > 0.5  # real motors: not an ideal tracker
    assert best.trunk_x_m[-1] == pytest.approx(3.6, abs=0.01)  # 9 strides of D_s = 0.4 m


def test_thesis_gain_sets_give_errors_of_the_thesis_order(runs: dict) -> None:
    pid = runs["pid_II"]
    thesis = thesis_tables_deg()["pid_II"]
    worst_thesis = max(max(v) for v in thesis.values())
    # Tables 6.1-6.2 report 5.1-17.5 deg for set II; our plant gives 3.5-9.3 deg.
    assert 5.0 < pid.max_steady_error_deg.max() < 2.0 * worst_thesis
    assert pid.max_steady_error_deg.min() > 2.0


def test_better_controllers_rank_as_expected(runs: dict) -> None:
    worst = {name: float(r.max_steady_error_deg.max()) for name, r in runs.items()}
    # Computed torque is the best by far; the feed-forward PID (one voltage gain set for all
    # joints) is worse in steady state than the thesis' tuned set II (20.6 vs 9.3 deg).
    assert worst["computed_torque"] < 0.25 * min(worst["pid_ff"], worst["pid_II"])
    assert worst["pid_ff"] > worst["pid_II"]


def test_error_table_has_the_thesis_layout(runs: dict) -> None:
    table = error_table([runs["pid_II"], runs["computed_torque"]])
    lines = table.strip().splitlines()
    assert [line.split("|")[1].strip() for line in lines[2:]] == ["Ankle", "Knee", "Hip"]
    assert "(5.75)" in lines[2] and "(17.18)" in lines[3]
    value = float(lines[4].split("|")[-2])
    assert value == pytest.approx(
        float(np.round(runs["computed_torque"].max_steady_error_deg[3], 2))
    )
