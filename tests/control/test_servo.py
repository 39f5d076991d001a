"""The continuous LQ servo with a double integral (seed 001, §3.4.1, Table 3.2)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from biped.control.servo import continuous_lq_servo, simulate_servo
from biped.errors import ValidationError
from biped.gait.lipm import ZmpModel

# Table 3.2 (R_c = 1): -K1c, K2c, K3c. Reproduced with z_c / g = 0.05 (z_c = 0.5, g = 10);
# the printed K2c = 254.75 for Q_ec = 1e5 reads 354.75 (every other digit matches).
TABLE_3_2 = {
    1e5: ([198.98, 74.142, 10.621], 354.75, 316.23),
    1e8: ([2379.6, 616.67, 23.312], 6898.7, 10000.0),
    1e10: ([15848.0, 3713.3, 42.387], 56299.0, 100000.0),
    1e12: ([125690.0, 28452.0, 82.266], 501370.0, 1000000.0),
}


@pytest.mark.parametrize("q_ec", sorted(TABLE_3_2))
def test_gains_reproduce_table_3_2(q_ec: float) -> None:
    servo = continuous_lq_servo(*ZmpModel(0.5, 10.0).continuous(), q_e=q_ec, r=1.0)
    minus_k1, k2, k3 = TABLE_3_2[q_ec]
    np.testing.assert_allclose(-servo.k1, minus_k1, rtol=5e-5)
    assert servo.k2 == pytest.approx(k2, rel=5e-5)
    assert servo.k3 == pytest.approx(k3, rel=5e-5)
    # K3c = sqrt(Q_ec / R_c) exactly for this plant.
    assert servo.k3 == pytest.approx(np.sqrt(q_ec), rel=1e-9)


def test_riccati_residual_is_tiny() -> None:
    servo = continuous_lq_servo(*ZmpModel(0.6, 9.81).continuous(), q_e=1e8, r=1.0)
    a_a, b_a = servo.augmented
    p = servo.riccati
    q = np.zeros_like(p)
    q[-1, -1] = 1e8
    residual = a_a.T @ p + p @ a_a - np.outer(p @ b_a, b_a @ p) + q  # eq. (3.20)
    assert np.max(np.abs(residual)) <= 1e-9 * np.max(np.abs(p))
    assert np.max(np.linalg.eigvals(servo.closed_loop[0]).real) < 0.0


def test_simulation_matches_lsim_and_tracks_ramps() -> None:
    servo = continuous_lq_servo(*ZmpModel(0.6, 9.81).continuous(), q_e=1e10, r=1.0)
    dt_s = 1e-3
    t = np.arange(0.0, 12.0, dt_s)
    reference = np.interp(t, [0.0, 1.0, 5.0, 12.0], [0.0, 0.0, 0.4, 0.4 + 7 * 0.02])
    run = simulate_servo(servo, reference, dt_s)
    a_cl, b_cl = servo.closed_loop
    system = scipy.signal.StateSpace(a_cl, b_cl[:, None], np.eye(5), np.zeros((5, 1)))
    _, _, states = scipy.signal.lsim(system, reference, t, interp=True)
    np.testing.assert_allclose(run.x, states[:, :3], rtol=0, atol=1e-10)
    gains = np.concatenate((servo.k1, [servo.k2, servo.k3]))
    np.testing.assert_allclose(run.u, states @ gains, rtol=1e-9, atol=1e-9)  # eq. (3.21)
    # Two integrators: no steady-state error on the final ramp.
    assert abs(run.error[-1]) < 1e-6


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"q_e": 0.0}, "q_e"), ({"r": -1.0}, "r"), ({"B": np.ones(2)}, "B"), ({"A": np.ones(3)}, "A")],
)
def test_bad_input_names_the_value(kwargs: dict[str, object], field: str) -> None:
    a, b, c = ZmpModel(0.6).continuous()
    given: dict[str, object] = {"A": a, "B": b, "C": c, "q_e": 1.0, "r": 1.0}
    given.update(kwargs)
    with pytest.raises(ValidationError) as raised:
        continuous_lq_servo(**given)  # type: ignore[arg-type]
    assert raised.value.field == field


def test_plant_without_dc_gain_is_refused() -> None:
    # ẋ = u, y = ẋ-free output of an integrator's derivative: y = C x with C A⁻¹ B = 0 blocks ∫e.
    a = np.array([[0.0, 1.0], [0.0, -1.0]])
    with pytest.raises(ValidationError):
        continuous_lq_servo(a, [0.0, 1.0], [0.0, 1.0], q_e=1.0, r=1.0)
    with pytest.raises(ValidationError):
        simulate_servo(
            continuous_lq_servo(*ZmpModel(0.6).continuous(), q_e=1.0, r=1.0), [0.0, 1.0], 0.0
        )
