"""The single-joint study of seed 001, section 5.1.5, and its figures of merit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.actuation.study import StudyConfig, overshoot_pct, run_study, settling_time_s
from biped.errors import ValidationError


def test_figures_of_merit_on_a_known_response() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    wn, zeta = 30.0, 0.3
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (
        np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)
    )
    expected = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    assert overshoot_pct(y, 0.0, 1.0) == pytest.approx(expected, rel=1e-4)
    settle = settling_time_s(t, y, 0.0, 1.0)
    assert abs(y[t >= settle] - 1).max() <= 0.02
    assert abs(y[np.searchsorted(t, settle) - 1] - 1) > 0.02


def test_study_numbers() -> None:
    result = run_study()
    lq = result.metrics["lq_observer"]
    # Observer poles |z| <= 0.5 at 1 ms: 2 % of the initial error within 10 samples.
    assert result.observer_convergence_s is not None
    assert 0.003 <= result.observer_convergence_s <= 0.01
    assert lq.stable and lq.overshoot_pct is not None and lq.settling_s is not None
    assert 0.0 < lq.overshoot_pct < 15.0
    assert lq.settling_s < 0.08
    assert lq.peak_voltage_v is not None and lq.peak_voltage_v < 30.0
    unbounded, bounded = result.metrics["pid_unbounded"], result.metrics["pid_bounded"]
    assert unbounded.peak_voltage_v is not None and unbounded.peak_voltage_v > 1000.0
    assert bounded.peak_voltage_v == pytest.approx(24.0, rel=1e-12)
    # The observer's estimate meets the motor's state after convergence.
    run = result.observer_run
    assert run.estimate is not None
    np.testing.assert_allclose(run.estimate[-1], run.state[-1], rtol=1e-6, atol=1e-6)


def test_pid_at_1_ms_is_reported_unstable() -> None:
    result = run_study(StudyConfig.load(pid_sample_time_s=1e-3))
    assert not result.metrics["pid_unbounded"].stable
    assert result.metrics["pid_unbounded"].overshoot_pct is None


def test_bad_study_settings() -> None:
    with pytest.raises(ValidationError, match="sample_time_s"):
        StudyConfig.load(sample_time_s=0.0)
