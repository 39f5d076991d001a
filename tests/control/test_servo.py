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


def test_closed_loop_is_the_augmented_system_under_its_lq_feedback() -> None:
    # d²/dt² of the closed-loop state [x, ∫e, ∬e] is the augmented state [ẍ, ė, e] of (3.17)
    # (for a ramp, r̈ = 0), so the two matrices are one: A_a - B_a K_c, with K_c the LQ gain
    # of (3.18) that python-control's lqr gives (R_c = 2, not 1, so that R_c⁻¹ is seen).
    import control

    servo = continuous_lq_servo(*ZmpModel(0.6, 9.81).continuous(), q_e=1e8, r=2.0)
    a_a, b_a = servo.augmented
    weight = np.zeros((5, 5))
    weight[-1, -1] = 1e8
    k_c = np.ravel(control.lqr(a_a, b_a[:, None], weight, np.array([[2.0]]))[0])
    np.testing.assert_allclose(-k_c, [*servo.k1, servo.k2, servo.k3], rtol=1e-7)
    a_cl, b_cl = servo.closed_loop
    np.testing.assert_allclose(a_cl, a_a - np.outer(b_a, k_c), rtol=1e-7, atol=1e-9)
    # The reference enters only d/dt ∫e = r - y.
    np.testing.assert_array_equal(b_cl, [0.0, 0.0, 0.0, 1.0, 0.0])


@pytest.mark.parametrize(("name", "value"), [("q_e", 0.0), ("r", float("nan")), ("r", -1.0)])
def test_a_servo_with_a_bad_weight_is_refused(name: str, value: float) -> None:
    import dataclasses

    servo = continuous_lq_servo(*ZmpModel(0.6).continuous(), q_e=1.0, r=1.0)
    with pytest.raises(ValidationError) as raised:
        dataclasses.replace(servo, **{name: value})
    assert raised.value.field == name


def test_simulate_servo_takes_one_sample_and_checks_its_reference() -> None:
    servo = continuous_lq_servo(*ZmpModel(0.6).continuous(), q_e=1e5, r=1.0)
    x0 = np.array([0.01, 0.02, 0.0])
    one = simulate_servo(servo, [0.3], 1e-3, x0=x0)
    # At t = 0 the integrals of the error are zero: u = K1c x(0) (3.21).
    np.testing.assert_allclose(one.u, [servo.k1 @ x0], rtol=1e-14)
    np.testing.assert_array_equal(one.x, [x0])
    assert simulate_servo(servo, np.zeros((4, 0)), 1e-3).u.shape == (4, 0)
    for bad in ([0.0, np.nan], np.zeros(0), np.zeros((3, 2, 1))):
        with pytest.raises(ValidationError) as raised:
            simulate_servo(servo, bad, 1e-3)
        assert raised.value.field == "reference"


@pytest.mark.parametrize("n_samples", [2, 3, 400])
def test_simulation_matches_lsim_from_a_moving_start(n_samples: int) -> None:
    # The reference moves from its first sample on and the plant starts off rest, so the
    # first step (r(0), r(1), x(0)) is seen.
    servo = continuous_lq_servo(*ZmpModel(0.6, 9.81).continuous(), q_e=1e8, r=1.0)
    dt_s = 1e-3
    t = np.arange(n_samples) * dt_s
    reference = 0.1 + 0.5 * t + 0.2 * np.sin(40.0 * t)
    x0 = np.array([0.02, -0.1, 0.5])
    run = simulate_servo(servo, reference, dt_s, x0=x0)
    a_cl, b_cl = servo.closed_loop
    system = scipy.signal.StateSpace(a_cl, b_cl[:, None], np.eye(5), np.zeros((5, 1)))
    _, _, states = scipy.signal.lsim(
        system, reference, t, X0=np.concatenate((x0, [0.0, 0.0])), interp=True
    )
    np.testing.assert_allclose(run.x, states[:, :3], rtol=0, atol=1e-10)


def test_an_unstable_mode_that_b_does_not_reach_is_named() -> None:
    a = np.diag([2.0, -1.0])  # s = 2 is unstable and B does not reach it
    with pytest.raises(ValidationError) as raised:
        continuous_lq_servo(a, [0.0, 1.0], [1.0, 1.0], q_e=1.0, r=1.0)
    assert "mode s = 2" in str(raised.value) and "not reachable" in str(raised.value)


def test_reachability_is_judged_relative_to_the_plant_s_scale() -> None:
    # The same plant in rotated coordinates with B of size 1e8: the rounding left in the PBH
    # pencil (~1e-8) is tiny against its largest singular value (~1e8, the next one is ~1),
    # and the mode is still refused.
    rotation, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(2, 2)))
    a = rotation @ np.diag([2.0, -1.0]) @ rotation.T
    b, c = rotation @ np.array([0.0, 1e8]), np.array([1.0, 1.0]) @ rotation.T
    with pytest.raises(ValidationError) as raised:
        continuous_lq_servo(a, b, c, q_e=1.0, r=1.0)
    assert "not reachable" in str(raised.value)
