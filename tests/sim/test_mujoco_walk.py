"""spatial10 free on flat ground: Table 4.1's walk, a brisk walk, and a fall detected."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from biped.robots.spatial10.free_walk import brisk_gait, run_free_walk, table_4_1_gait


@pytest.mark.slow
def test_table_4_1_walk_of_ten_steps_completes() -> None:
    result = run_free_walk(table_4_1_gait(10))
    s = result.summary()
    assert not result.fell
    assert result.steps_completed == 10
    # Measured: 0.54 deg, 12.4 mm, 64 mm, 20.8 mm, 2.3 mm, 0.09 mm.
    assert s["max_tracking_error_deg"] < 1.0
    assert s["zmp_rms_error_m"] < 0.02
    assert s["min_margin_in_planned_support_m"] > 0.04
    assert s["com_max_error_m"] < 0.03
    assert s["foot_slip_m"] < 0.005
    assert s["sinking_m"] < 0.001
    assert result.com_m[-1, 0] == pytest.approx(result.plan.com.com[-1, 0], abs=0.03)


@pytest.mark.slow
def test_brisk_walk_of_twenty_steps_completes() -> None:
    gait = brisk_gait(20)
    assert gait.step_period_s <= 1.0
    result = run_free_walk(gait)
    s = result.summary()
    assert not result.fell
    assert result.steps_completed == 20
    # Measured: 0.05 deg, 9.2 mm, 31 mm, 11.3 mm.
    assert s["max_tracking_error_deg"] < 0.5
    assert s["zmp_rms_error_m"] < 0.015
    assert s["min_margin_in_planned_support_m"] > 0.015
    assert s["min_support_margin_m"] > 0.03  # measured 48 mm: in the actual contact polygon
    assert s["com_max_error_m"] < 0.02


def test_fall_is_detected_on_a_gait_without_preview() -> None:
    # No preview: the COM starts moving only when the ZMP reference does, too late.
    result = run_free_walk(brisk_gait(6).with_options(n_preview=0))
    assert result.fell
    assert result.fall_time_s is not None and 3.0 < result.fall_time_s < 6.0
    assert result.steps_completed < 6
    assert result.fall_reason
    assert result.summary()["fell"] is True


@pytest.mark.slow
def test_correcting_the_plan_for_the_leg_masses_brings_the_measured_zmp_to_it() -> None:
    # The same brisk walk planned for massless legs (the thesis) and with one second-stage
    # pass against the model's masses; the measured centre of pressure is compared with the
    # planned ZMP after the first second.
    thesis = run_free_walk(brisk_gait(20)).summary()
    corrected = run_free_walk(brisk_gait(20), zmp_passes=1).summary()
    assert not corrected["fell"]
    # Measured: RMS 9.2 -> 2.0 mm, largest 30.7 -> 11.2 mm, smallest measured margin
    # 31.2 -> 40.2 mm.
    assert float(corrected["zmp_rms_error_m"]) < 0.3 * float(thesis["zmp_rms_error_m"])
    assert float(corrected["zmp_max_error_m"]) < 0.5 * float(thesis["zmp_max_error_m"])
    assert float(corrected["min_margin_in_planned_support_m"]) > float(
        thesis["min_margin_in_planned_support_m"]
    )
