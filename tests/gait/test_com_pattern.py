"""COM patterns by ZMP tracking control (seed 001, §3.3-3.5)."""

from __future__ import annotations

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait.com_pattern import plan_com_preview, plan_com_servo
from biped.gait.footsteps import straight_walk
from biped.gait.lipm import zmp_from_com
from biped.gait.zmp import ZmpReference, zmp_reference

DT_S = 1e-3


def _reference(step_period_s: float = 1.0, hold_s: float = 3.0) -> ZmpReference:
    plan = straight_walk(4, 0.2, 0.2, foot_length_m=0.24, foot_width_m=0.18)
    return zmp_reference(plan, step_period_s, 0.3, DT_S, "zigzag", hold_s=hold_s)


def test_preview_zmp_equals_2_44_of_its_com() -> None:
    reference = _reference()
    pattern = plan_com_preview(reference.zmp, DT_S, 0.5, n_preview=1600)
    recomputed = zmp_from_com(pattern.com, pattern.com_acceleration, 0.5, 9.81)
    np.testing.assert_allclose(recomputed, pattern.zmp, rtol=0, atol=1e-13)
    # Velocity and acceleration are the derivatives of the position (exact ZOH, 3.7-3.9).
    dt = DT_S
    predicted = (
        pattern.com[:-1]
        + dt * pattern.com_velocity[:-1]
        + dt**2 / 2 * (pattern.com_acceleration[:-1])
        + dt**3 / 6 * pattern.jerk[:-1]
    )
    np.testing.assert_allclose(pattern.com[1:], predicted, rtol=0, atol=1e-13)


def test_long_preview_tracks_a_brisk_walk_within_a_millimetre() -> None:
    # 1 s steps, 1.6 s of preview (N = 1600 at 1 ms), Kajita-like weights Q_e = 1, R = 1e-6.
    reference = _reference(step_period_s=1.0, hold_s=3.0)
    pattern = plan_com_preview(reference.zmp, DT_S, 0.5, q_e=1.0, r=1e-6, n_preview=1600)
    steady = reference.t > reference.t[-1] - 1.0
    assert np.max(np.abs(pattern.zmp_error[steady])) < 1e-3
    # Transients at the reference's corners stay within a few millimetres.
    assert np.max(np.abs(pattern.zmp_error)) < 5e-3
    np.testing.assert_allclose(pattern.com[-1], reference.zmp[-1], atol=1e-3)


def test_thesis_weights_settle_to_the_reference() -> None:
    reference = _reference(step_period_s=4.0, hold_s=4.0)
    pattern = plan_com_preview(reference.zmp, DT_S, 0.5, g=10.0, n_preview=1600)
    steady = reference.t > reference.t[-1] - 0.5
    assert np.max(np.abs(pattern.zmp_error[steady])) < 1e-3


def test_continuous_servo_pattern_is_consistent() -> None:
    reference = _reference(step_period_s=2.0)
    pattern = plan_com_servo(reference.zmp, DT_S, 0.5, q_e=1e10)
    recomputed = zmp_from_com(pattern.com, pattern.com_acceleration, 0.5, 9.81)
    np.testing.assert_allclose(recomputed, pattern.zmp, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pattern.com[0], reference.zmp[0], atol=1e-15)
    assert np.max(np.abs(pattern.zmp_error[-200:])) < 1e-4


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"z_c_m": 0.0}, "z_c"),
        ({"dt_s": 0.0}, "dt_s"),
        ({"n_preview": -5}, "n_preview"),
        ({"zmp_ref_xy": np.zeros((10, 3))}, "zmp_ref_xy"),
        ({"r": 0.0}, "r"),
    ],
)
def test_bad_input_names_the_value(kwargs: dict[str, object], field: str) -> None:
    given: dict[str, object] = {"zmp_ref_xy": np.zeros((10, 2)), "dt_s": DT_S, "z_c_m": 0.5}
    given.update(kwargs)
    with pytest.raises(ValidationError) as raised:
        plan_com_preview(**given)  # type: ignore[arg-type]
    assert raised.value.field == field
