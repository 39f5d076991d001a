"""The discrete LQ preview servo (seed 001, §3.4.2): Riccati, gains, online = planning."""

from __future__ import annotations

import numpy as np
import pytest

from biped.control.kernels import lti_states
from biped.control.preview import (
    PreviewController,
    design_preview_servo,
    run_preview,
)
from biped.errors import ValidationError
from biped.gait.lipm import ZmpModel

DT_S = 1e-3


def _zmp_plant(z_c_m: float = 0.6, g: float = 10.0) -> tuple[np.ndarray, ...]:
    return ZmpModel(z_c_m, g).discrete(DT_S)


def _online(servo, reference, x0, u_prev=0.0):  # type: ignore[no-untyped-def]
    """The plain per-sample loop: controller step, then the plant."""
    n_preview = servo.n_preview
    padded = np.concatenate((reference, np.full(n_preview, reference[-1])))
    controller = PreviewController(servo, u_prev=u_prev)
    x = np.array(x0, dtype=float)
    states, inputs = np.empty((reference.size, x.size)), np.empty(reference.size)
    for k in range(reference.size):
        states[k] = x
        inputs[k] = controller.step(x, padded[k : k + n_preview + 1])
        x = servo.a_d @ x + servo.b_d * inputs[k]
    return states, inputs


def _agree(actual: np.ndarray, desired: np.ndarray, tolerance: float = 1e-12) -> None:
    """Equal to ``tolerance`` relative to the signal's scale (absolute below a scale of 1)."""
    scale = max(1.0, float(np.max(np.abs(desired))))
    np.testing.assert_allclose(actual, desired, rtol=0, atol=tolerance * scale)


def _walk_reference(n: int) -> np.ndarray:
    t = np.arange(n) * DT_S
    return np.interp(t, [0.0, 1.0, 3.0, 5.0, 7.0, 9.0, 11.0], [0, 0, 0.1, 0.1, -0.15, -0.15, 0])


def test_riccati_residual_is_tiny() -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=100)
    a_e, g, _ = servo.error_system
    p = servo.riccati
    q = np.zeros_like(p)
    q[0, 0] = 0.1
    pg = p @ g
    # eq. (3.36)
    residual = q + a_e.T @ p @ a_e - np.outer(a_e.T @ pg, pg @ a_e) / (1.0 + g @ pg) - p
    assert np.max(np.abs(residual)) <= 1e-9 * np.max(np.abs(p))


def test_gains_follow_the_recursion_3_44_3_45() -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=50)
    a_e, g, g_r = servo.error_system
    p = servo.riccati
    s = 1.0 + g @ p @ g
    assert servo.k_e == pytest.approx(-(g @ p @ a_e)[0] / s, rel=1e-12)
    f = a_e.T @ (np.eye(4) - np.outer(p @ g, g) / s)
    w = p @ g_r
    for i in range(50):
        assert servo.k_preview[i] == pytest.approx(-(g @ w) / s, rel=1e-10, abs=1e-15)
        w = f @ w
    # The closed loop A_E + G K1 is stable.
    assert np.max(np.abs(np.linalg.eigvals(servo.closed_loop))) < 1.0


def test_error_gain_matches_the_thesis() -> None:
    # §3.5.2 prints K1e = 0.3142 for R = 1 (Q read as Q_e = 0.1) with C_d = [1 0 -0.05].
    servo = design_preview_servo(*_zmp_plant(0.5, 10.0), q_e=0.1, r=1.0, n_preview=0)
    assert servo.k_e == pytest.approx(0.3142, abs=2e-4)
    assert servo.k_preview.shape == (0,)


def test_online_and_planning_agree() -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=1600)
    reference = _walk_reference(12_000)
    states, inputs = _online(servo, reference, [0.0, 0.0, 0.0])
    run = run_preview(servo, reference)
    np.testing.assert_allclose(run.x, states, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.u, inputs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.y, states @ servo.c_d, rtol=0, atol=1e-12)


def test_online_and_planning_agree_off_equilibrium_and_several_references() -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=300)
    first = _walk_reference(5_000)
    second = 0.5 * first[::-1]
    x0 = np.array([[0.02, 0.05, 0.0], [-0.01, 0.0, 0.3]])
    run = run_preview(servo, np.column_stack((first, second)), x0=x0, u_prev=0.2)
    for column, reference in enumerate((first, second)):
        states, inputs = _online(servo, reference, x0[column], u_prev=0.2)
        _agree(run.x[:, column], states)
        # Off equilibrium the jerk is large and the summed increments drift by a few 1e-12.
        _agree(run.u[:, column], inputs, 5e-12)


def test_plain_servo_with_n_zero_tracks_steps_on_a_motor_like_plant() -> None:
    # A DC-motor-like plant (angle, speed), T = 1 ms: N = 0 is the LQ servo with one summation.
    a = np.array([[1.0, 9.5e-4], [0.0, 0.9]])
    b = np.array([5e-5, 0.1])
    c = np.array([1.0, 0.0])
    servo = design_preview_servo(a, b, c, q_e=1.0, r=1e-3, n_preview=0)
    reference = np.where(np.arange(6000) * DT_S >= 0.5, 1.0, 0.0)
    run = run_preview(servo, reference)
    states, inputs = _online(servo, reference, [0.0, 0.0])
    _agree(run.x, states)
    # The planner sums 6,000 increments Δu; its u drifts from the loop's by ~2e-12 · |u| here
    # (the loop itself is ~1e-13 off its extended-precision value).
    _agree(run.u, inputs, 5e-12)
    assert abs(run.error[-1]) < 1e-6


def test_lti_kernel_matches_the_python_recursion_on_a_defective_matrix() -> None:
    # A Jordan block has no eigenbasis; the sample loop does not need one.
    jordan = np.array([[0.9, 1.0, 0.0], [0.0, 0.9, 1.0], [0.0, 0.0, 0.9]])
    b = np.array([[0.0], [0.0], [1.0]])
    forcing = np.sin(np.arange(200.0))[:, None, None]
    x0 = np.array([[1.0, -1.0, 0.5]])
    result = lti_states(jordan, b, forcing, x0)
    x = x0[0].copy()
    for j in range(200):
        np.testing.assert_allclose(result[j, 0], x, rtol=0, atol=1e-12)
        x = jordan @ x + b[:, 0] * forcing[j, 0, 0]


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"n_preview": -1}, "n_preview"),
        ({"n_preview": 1.5}, "n_preview"),
        ({"q_e": 0.0}, "q_e"),
        ({"q_e": -1.0}, "q_e"),
        ({"r": 0.0}, "r"),
        ({"r": np.eye(2)}, "r"),
        ({"A": np.eye(3)[:2]}, "A"),
        ({"B": np.ones(2)}, "B"),
        ({"C": np.ones((2, 3))}, "C"),
    ],
)
def test_bad_input_names_the_value(kwargs: dict[str, object], field: str) -> None:
    a, b, c = _zmp_plant()
    given: dict[str, object] = {"A": a, "B": b, "C": c, "q_e": 1.0, "r": 1.0, "n_preview": 10}
    given.update(kwargs)
    with pytest.raises(ValidationError) as raised:
        design_preview_servo(**given)  # type: ignore[arg-type]
    assert raised.value.field == field


def test_unstabilisable_plant_is_refused() -> None:
    a = np.diag([1.0, 1.2])  # the second mode is unstable and B does not reach it
    with pytest.raises(ValidationError) as raised:
        design_preview_servo(a, [1.0, 0.0], [1.0, 1.0], q_e=1.0, r=1.0, n_preview=5)
    assert "not reachable" in str(raised.value)


def test_controller_checks_its_window() -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=10)
    controller = PreviewController(servo)
    with pytest.raises(ValidationError):
        controller.step(np.zeros(3), np.zeros(10))
    assert controller.step(np.zeros(3), np.zeros(11)) == 0.0


def test_preview_gains_equal_the_lq_gain_of_the_augmented_system() -> None:
    # An independent derivation of K1 and K2: the error system (3.28) built here from its
    # definition, the N previewed increments appended to its state as a shift register,
    # and python-control's dlqr on that plain LQ problem (cost (3.29), the reference states
    # unweighted). Its gain on the state is K1, on the i-th previewed increment K2(i).
    import control

    a_d, b_d, c_d = _zmp_plant()
    q_e, r, n = 0.1, 1.0, 50
    servo = design_preview_servo(a_d, b_d, c_d, q_e=q_e, r=r, n_preview=n)
    b, c = np.ravel(b_d), np.ravel(c_d)
    dim = a_d.shape[0] + 1
    a_e = np.block([[np.ones((1, 1)), -(c @ a_d)[None, :]], [np.zeros((dim - 1, 1)), a_d]])
    g = np.concatenate(([-(c @ b)], b))  # e = r - y: e(k+1) = e(k) + Δr(k+1) - C Δx(k+1)
    g_r = np.eye(dim)[0]
    for built, used in zip((a_e, g, g_r), servo.error_system, strict=True):
        np.testing.assert_array_equal(built, used)
    a_aug = np.zeros((dim + n, dim + n))
    a_aug[:dim, :dim] = a_e
    a_aug[:dim, dim] = g_r  # Δr(k+1) enters now; the window shifts one sample a step
    a_aug[dim:-1, dim + 1 :] = np.eye(n - 1)
    b_aug = np.concatenate((g, np.zeros(n)))[:, None]
    q_aug = np.zeros_like(a_aug)
    q_aug[0, 0] = q_e
    gain, _, _ = control.dlqr(a_aug, b_aug, q_aug, np.array([[r]]))
    gain = -np.asarray(gain).ravel()  # Δu = -K ξ; the servo's gains add (3.46)
    np.testing.assert_allclose(gain[0], servo.k_e, rtol=1e-9)
    np.testing.assert_allclose(gain[1:dim], servo.k_x, rtol=1e-9)
    scale = np.max(np.abs(servo.k_preview))
    np.testing.assert_allclose(gain[dim:], servo.k_preview, rtol=0, atol=1e-9 * scale)
    # A 1 % change in any K2(i) is far outside that tolerance.
    assert 0.01 * np.min(np.abs(servo.k_preview[:10])) > 1e3 * 1e-9 * scale


def test_reset_starts_again_from_sample_0() -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=5)
    x, refs = np.array([0.01, 0.02, 0.0]), np.linspace(0.0, 0.05, 6)
    controller = PreviewController(servo, u_prev=0.3)
    first = controller.step(x, refs)
    controller.step(2.0 * x, refs)
    controller.reset()  # keeps u(-1) = 0.3
    assert controller.step(x, refs) == first
    controller.reset(u_prev=-0.2)
    assert controller.step(x, refs) == PreviewController(servo, u_prev=-0.2).step(x, refs)
    controller.reset()  # the new u(-1) stays
    assert controller.step(x, refs) == PreviewController(servo, u_prev=-0.2).step(x, refs)


@pytest.mark.parametrize(
    ("reference", "x0", "u_prev", "field"),
    [
        (np.array([0.0, np.nan, 0.0]), None, 0.0, "reference"),
        (np.zeros(0), None, 0.0, "reference"),
        (np.zeros((4, 2, 1)), None, 0.0, "reference"),
        (np.zeros(4), np.array([0.0, np.inf, 0.0]), 0.0, "x0, u_prev"),
        (np.zeros(4), None, np.nan, "x0, u_prev"),
    ],
)
def test_run_preview_checks_its_input(
    reference: np.ndarray, x0: np.ndarray | None, u_prev: float, field: str
) -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=5)
    with pytest.raises(ValidationError) as raised:
        run_preview(servo, reference, x0=x0, u_prev=u_prev)
    assert raised.value.field == field


def test_one_and_two_sample_references_run_as_the_controller_steps() -> None:
    servo = design_preview_servo(*_zmp_plant(), q_e=0.1, r=1.0, n_preview=5)
    x0 = np.array([0.01, 0.02, 0.0])
    one = run_preview(servo, [0.05], x0=x0, u_prev=0.3)
    # Sample 0 has Δx(0) = 0 and, the reference holding its value, no previewed increment.
    expected = 0.3 + servo.k_e * (0.05 - servo.c_d @ x0)
    np.testing.assert_allclose(one.u, [expected], rtol=1e-14)
    step = np.array([0.0, 0.05])
    states, inputs = _online(servo, step, x0, u_prev=0.3)
    two = run_preview(servo, step, x0=x0, u_prev=0.3)
    _agree(two.x, states)
    _agree(two.u, inputs)
    # Its sample 0 previews the step: u(0) = u(-1) + K1e e(0) + K2(1) Δr(1).
    previewed = 0.3 + servo.k_e * (0.0 - servo.c_d @ x0) + servo.k_preview[0] * 0.05
    assert two.u[0] == pytest.approx(previewed, rel=1e-14)


def test_a_one_state_plant_and_column_shaped_b_c_are_designed_like_the_flat_ones() -> None:
    # x(k+1) = 0.9 x + 0.1 u, y = x: the error system's LQ gain by python-control's dlqr.
    import control

    servo = design_preview_servo([[0.9]], [0.1], [1.0], q_e=1.0, r=0.1, n_preview=0)
    a_e = np.array([[1.0, -0.9], [0.0, 0.9]])
    g = np.array([-0.1, 0.1])
    gain, _, _ = control.dlqr(a_e, g[:, None], np.diag([1.0, 0.0]), np.array([[0.1]]))
    np.testing.assert_allclose([servo.k_e, *servo.k_x], -np.ravel(gain), rtol=1e-9)
    a, b, c = _zmp_plant()
    flat = design_preview_servo(a, b, c, q_e=0.1, r=1.0, n_preview=20)
    column = design_preview_servo(a, b[:, None], c[None, :], q_e=0.1, r=1.0, n_preview=20)
    np.testing.assert_array_equal(column.k_preview, flat.k_preview)
    np.testing.assert_array_equal(column.k_x, flat.k_x)


def test_a_mode_within_round_off_of_the_unit_circle_must_be_reachable() -> None:
    # |z| = 1 - 1e-10 counts as on the circle: B does not reach it, so the plant is refused
    # (read as stable, the Riccati equation would have a solution).
    a = np.diag([-(1.0 - 1e-10), 0.5])
    with pytest.raises(ValidationError) as raised:
        design_preview_servo(a, [0.0, 1.0], [1.0, 1.0], q_e=1.0, r=1.0, n_preview=5)
    assert "not reachable" in str(raised.value)


def test_reachability_is_judged_relative_to_the_plant_s_scale() -> None:
    # An unstable mode B does not reach, in rotated coordinates and with B of size 1e8: the
    # rounding left in the PBH pencil (~1e-8) is tiny against its largest singular value
    # (~1e8, the next one is ~1), and the mode is still refused.
    rotation, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(2, 2)))
    a = rotation @ np.diag([-1.2, 0.5]) @ rotation.T
    b, c = rotation @ np.array([0.0, 1e8]), np.array([1.0, 1.0]) @ rotation.T
    with pytest.raises(ValidationError) as raised:
        design_preview_servo(a, b, c, q_e=1.0, r=1.0, n_preview=5)
    assert "not reachable" in str(raised.value)
