"""The reproduce rows computed from the theses' text alone: seed 000's hip (Figs. 4.9-4.10) and
singular knee angle (Figs. 4.19-4.22), seed 001's PID at the T its voltage range fixes."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from biped.jobs.reproduce import ReproduceOptions, run_reproduce
from biped.report.reproduce import Row, Status
from biped.robots import theses
from biped.robots.planar6.reproduce_ch4 import hip_closed_form, singular_knee_deg


def _row(row_id: str) -> Row:
    (row,) = run_reproduce(ReproduceOptions(only=(row_id,), figures=False)).rows
    return row


def _printed_but(changes: dict[tuple[str, str], float]) -> Callable[[str, str], float]:
    def printed(name: str, key: str) -> float:
        return changes.get((name, key), theses.printed(name, key))

    return printed


def test_the_hip_cubic_of_4_25_4_26_meets_its_constraints() -> None:
    spline, v, t_c = hip_closed_form()
    assert (v, t_c) == (0.4, 1.0)  # D_s / T_c of Table 4.1

    def x(t: float, nu: int = 0) -> float:
        return float(spline(t, nu)) + (v * t if nu == 0 else v if nu == 1 else 0.0)

    # (4.25): K D_s + x_ed, (K + 1) D_s - x_sd, (K + 1) D_s + x_ed with x_sd = x_ed = 0.18 m.
    assert [x(0.0), x(0.2), x(1.0)] == pytest.approx([0.18, 0.22, 0.58], abs=1e-15)
    # (4.26): speed and acceleration the same at both ends; C2 at T_d.
    assert x(0.0, 1) == pytest.approx(x(1.0, 1), abs=1e-12)
    assert x(0.0, 2) == pytest.approx(x(1.0, 2), abs=1e-12)
    # Closed form of the two cubics: the speed spans 0.175 to 0.55 m/s (mean 0.4 m/s).
    speeds = [x(t, 1) for t in np.linspace(0.0, 1.0, 100001)]
    assert (min(speeds), max(speeds)) == pytest.approx((0.175, 0.55), abs=1e-9)


def test_the_planners_hip_is_the_thesis_cubic() -> None:
    row = _row("s000.figs_4_9_4_10")
    assert row.status is Status.REPRODUCED
    assert row.values["max_x_error_m"] < 1e-12 and row.values["max_speed_error_m_s"] < 1e-12


def test_the_singular_knee_angle_is_where_the_shank_stands_vertical() -> None:
    # With the foot flat (ankle at l_an = 0.1 m) and the hip at 0.64 m, the shank (0.3 m) is
    # vertical when the thigh (0.3 m) drops 0.24 m: cos θ3 = 0.8.
    assert singular_knee_deg() == pytest.approx(math.degrees(math.acos(0.8)), abs=1e-12)
    row = _row("s000.figs_4_19_4_22")
    assert row.values["singular_knee_deg"] == pytest.approx(-36.8699, abs=1e-4)
    assert row.status is Status.UNEXPLAINED  # printed -37.8861°: 1.016° apart
    assert "-37.8861" in row.thesis_value


def test_the_pid_is_judged_at_the_t_its_printed_voltage_range_fixes(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from biped.robots.spatial10 import reproduce_pid

    sweep = reproduce_pid.pid_sweep()
    assert sweep.sample_time_s == pytest.approx(2.4997e-4, rel=1e-3)
    assert sweep.step_rad == pytest.approx(1.452, abs=2e-3)
    assert sweep.unbounded is not None and sweep.bounded is not None
    # At that T and step the unbounded range is the printed one by construction.
    assert sweep.unbounded[2:] == pytest.approx((-2000.0, 4100.0), rel=1e-5)
    overshoots = [o for o in sweep.overshoot_pct if o is not None]
    assert min(overshoots) == pytest.approx(52.6, abs=0.1)  # never near the printed 11.5 %
    unbounded = _row("s001.sec_5_1_5.pid_unbounded")
    assert unbounded.status is Status.UNEXPLAINED
    bounded = _row("s001.sec_5_1_5.pid_bounded")
    assert bounded.values["overshoot_pct"] == pytest.approx(33.9, abs=0.1)  # 40 % printed
    assert bounded.status is Status.REPRODUCED
    # A printed overshoot of 20 % instead of 40 % puts ours outside ±30 %.
    monkeypatch.setattr(
        reproduce_pid,
        "printed",
        _printed_but({("s001_sec_5_1_5", "bounded_overshoot"): 20.0}),
    )
    assert _row("s001.sec_5_1_5.pid_bounded").status is Status.UNEXPLAINED


def test_the_zigzag_reference_of_section_4_3() -> None:
    from biped.robots.spatial10.reproduce_zigzag import zigzag_from_text

    t = np.array([-1.0, 0.0, 2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 30.0])
    z = zigzag_from_text(t, 0.0, 3, 10.0, 5.0, 0.2, 0.2)
    assert np.isnan(z[0]).all() and np.isnan(z[-1]).all()  # outside the steps
    # Step 1: from between the feet to the right foot (0, -0.1); step 2: on to the left
    # foot (0.2, 0.1), halfway at 12.5 s.
    np.testing.assert_allclose(
        z[1:-1],
        [
            [0.0, 0.0],
            [0.0, -0.05],
            [0.0, -0.1],
            [0.0, -0.1],
            [0.0, -0.1],
            [0.1, 0.0],
            [0.2, 0.1],
            [0.2, 0.1],
        ],
        atol=1e-15,
    )


def test_the_planners_zigzag_is_the_texts(monkeypatch: pytest.MonkeyPatch) -> None:
    from biped.robots.spatial10 import reproduce_zigzag

    row = _row("s001.fig_4_9")
    assert row.status is Status.REPRODUCED and row.values["max_y_error_m"] < 1e-12
    # A reference with its footprints 1 cm further apart across y is not the planner's.
    original = reproduce_zigzag.zigzag_from_text

    def wider(*args: float) -> np.ndarray:
        return original(*args[:-1], args[-1] + 0.01)  # type: ignore[arg-type]

    monkeypatch.setattr(reproduce_zigzag, "zigzag_from_text", wider)
    moved = _row("s001.fig_4_9")
    assert moved.status is Status.UNEXPLAINED
    assert moved.values["max_y_error_m"] == pytest.approx(0.005, abs=1e-12)
