"""The §3.5 studies of seed 001 (Table 3.3, Fig. 3.32)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait.zmp_study import ZmpStudy, load_study_parameters, run_zmp_study


@pytest.fixture(scope="module")
def study() -> ZmpStudy:
    return run_zmp_study()


def test_parameters_come_from_table_3_1() -> None:
    p = load_study_parameters()
    assert (p.step_period_s, p.z_c_m, p.g, p.step_length_m) == (16.0, 0.6, 10.0, 0.2)
    assert p.q_ec == (1e5, 1e8, 1e10, 1e12)
    assert p.n_preview == (0, 10, 500, 1000, 2000)
    assert p.dt_s == pytest.approx(1e-3, rel=1e-15)


def test_table_3_3_trends(study: ZmpStudy) -> None:
    rows = {(row.controller, row.setting): row for row in study.rows}
    continuous = [rows["continuous", f"Q_ec = {q:.0e}"] for q in (1e5, 1e8, 1e10, 1e12)]
    preview = [rows["preview", f"N = {n}"] for n in (0, 10, 500, 1000, 2000)]
    # §3.5.1: a larger Q_ec lowers the overshoot and raises the undercut.
    overshoot = [row.x.overshoot_m for row in continuous]
    undercut = [row.x.undercut_m for row in continuous]
    assert overshoot[0] > overshoot[1] > overshoot[2]
    assert undercut[0] < undercut[1] < undercut[2] < undercut[3]
    # §3.5.2: the error falls as N grows; N >= 1000 tracks the ramps within a millimetre.
    ramp = [row.x.ramp_error_m for row in preview]
    assert ramp[0] > ramp[2] > ramp[3] > ramp[4]
    assert preview[-1].x.ramp_error_m < 1e-3 and preview[-1].y.ramp_error_m < 1e-3
    # Table 3.3: the preview servo's overshoot is much smaller than the continuous servo's.
    for axis in ("x", "y"):
        best_continuous = min(getattr(row, axis).overshoot_m for row in continuous)
        assert getattr(preview[-1], axis).overshoot_m < 0.1 * best_continuous
    # Table 3.3: zero steady-state error for both.
    for row in (*continuous[1:], *preview):
        assert row.x.steady_state_error_m < 1e-6 and row.y.steady_state_error_m < 1e-6


def test_preview_gains_decay_like_fig_3_32(study: ZmpStudy) -> None:
    k2 = study.k_preview
    assert k2.shape == (2000,)
    assert k2[0] == pytest.approx(study.parameters.q_e**0.5, rel=0.01)  # ≈ K1e
    peak = int(np.argmax(k2))
    assert 0 < peak < 500
    # One hump, then the decay of Fig. 3.32: "K2 converges to zero when N > 1000".
    assert k2[peak] > k2[499] > k2[999] > 0
    assert np.max(np.abs(k2[999:])) < 0.1 * k2[peak]
    assert np.max(np.abs(k2[1500:])) < 0.01 * k2[peak]


def test_bad_study_parameters_are_refused() -> None:
    p = load_study_parameters()
    with pytest.raises(ValidationError) as raised:
        dataclasses.replace(p, z_c_m=0.0)
    assert raised.value.field == "z_c"
    with pytest.raises(ValidationError):
        dataclasses.replace(p, n_preview=(-1,))
