"""Observer by Ackermann, the LQ servo with N = 0, and the PID forms."""

from __future__ import annotations

import numpy as np
import pytest

from biped.actuation.lq_servo import LQServoController, LQServoDesign, design_lq_servo
from biped.actuation.motor import DCMotor, Gearhead, GearMotor, discretize, gear_motor_from_section
from biped.actuation.observer import UnobservableError, design_observer
from biped.actuation.pid import (
    GAIN_SETS,
    DiscretePID,
    DiscretePIDController,
    DutyPID,
    DutyPIDGains,
    load_gain_set,
)
from biped.actuation.study import overshoot_pct, settling_time_s
from biped.errors import ValidationError
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.spatial10.params import shipped_parameters as spatial10_parameters

POLES = (0.5, 0.375 + 0.32j, 0.375 - 0.32j)


@pytest.fixture
def sampled() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a, b, c = gear_motor_from_section(
        spatial10_parameters().section("motor"), "spatial10_motor"
    ).thesis_state_space()
    phi, gamma = discretize(a, b, 1e-3)
    return phi, gamma, c


def test_observer_eigenvalues_are_the_requested_poles(sampled: tuple[np.ndarray, ...]) -> None:
    phi, gamma, c = sampled
    observer = design_observer(phi, gamma, c, POLES)
    eig = np.sort_complex(np.linalg.eigvals(observer.error_matrix))
    np.testing.assert_allclose(eig, np.sort_complex(np.array(POLES)), rtol=0, atol=1e-9)


def test_observer_error_decays_as_its_poles_say(sampled: tuple[np.ndarray, ...]) -> None:
    phi, gamma, c = sampled
    observer = design_observer(phi, gamma, c, (0.2, 0.1, 0.3))
    x, x_hat = np.zeros(3), np.array([0.1, 5.0, -300.0])
    for k in range(40):
        u = np.sin(0.3 * k)
        x_hat = observer.step(x_hat, u, c @ x)
        x = phi @ x + gamma * u
    assert np.abs(x_hat - x).max() < 1e-9 * 300.0


def test_unobservable_pair_is_rejected() -> None:
    phi = np.diag([0.9, 0.8, 0.7])
    with pytest.raises(UnobservableError, match="rank 2 of 3"):
        design_observer(phi, [1.0, 1.0, 1.0], [1.0, 1.0, 0.0], (0.1, 0.2, 0.3))


@pytest.mark.parametrize("pole", [1.0, 1.2, -1.5])
def test_poles_outside_the_unit_circle_are_rejected(
    sampled: tuple[np.ndarray, ...], pole: float
) -> None:
    phi, gamma, c = sampled
    with pytest.raises(ValidationError, match="unit circle") as error:
        design_observer(phi, gamma, c, (0.5, 0.4, pole))
    assert repr(complex(pole)) in str(error.value)


def test_lq_servo_is_the_preview_servo_with_n_0_and_tracks_a_step(
    sampled: tuple[np.ndarray, ...],
) -> None:
    phi, gamma, c = sampled
    design = design_lq_servo(phi, gamma, c, 1.0, 1.0 / 24**2, POLES, 1e-3)
    assert design.servo.n_preview == 0
    # The closed loop of the servo on the true state is stable.
    assert np.abs(np.linalg.eigvals(design.servo.closed_loop)).max() < 1.0
    controller = LQServoController(design)
    controller.reset(np.zeros(3))
    x = np.zeros(3)
    for _ in range(300):
        v = controller.step(np.array([1.0]), x[:1])[0]
        x = phi @ x + gamma * v
    assert x[0] == pytest.approx(1.0, abs=1e-9)  # integral action: no steady-state error


def test_lq_state_space_matches_the_stepped_controller(sampled: tuple[np.ndarray, ...]) -> None:
    phi, gamma, c = sampled
    design = design_lq_servo(phi, gamma, c, 1.0, 1.0 / 24**2, POLES, 1e-3)
    a_c, b_r, b_y, c_c, d_r, d_y = design.state_space()
    controller = LQServoController(design)
    x_hat0 = np.array([0.1, 0.0, 0.0])
    controller.reset(x_hat0)
    z = np.concatenate((x_hat0, [-design.k_x @ x_hat0]))
    rng = np.random.default_rng(3)
    for _ in range(50):
        r, y = rng.normal(size=2)
        v_ss = c_c @ z + d_r * r + d_y * y
        assert controller.step(np.array([r]), np.array([y]))[0] == pytest.approx(v_ss, rel=1e-12)
        z = a_c @ z + b_r * r + b_y * y


def test_discrete_pid_is_eq_5_14() -> None:
    pid = DiscretePID(417.7, 21915.4, 0.6, 1e-3)
    ctrl = pid.controller()
    v0 = ctrl.step(np.array([1.0]), np.array([0.0]))[0]
    v1 = ctrl.step(np.array([1.0]), np.array([0.0]))[0]
    assert v0 == pytest.approx(417.7 + 0.6 / 1e-3 + 21915.4 * 1e-3, rel=1e-12)
    assert v1 == pytest.approx(417.7 + 2 * 21915.4 * 1e-3, rel=1e-12)
    bounded = DiscretePID(417.7, 21915.4, 0.6, 1e-3, voltage_bound_v=24.0).controller()
    assert bounded.step(np.array([1.0]), np.array([0.0]))[0] == 24.0


def test_duty_pid_centres_on_u0_and_saturates() -> None:
    gains = load_gain_set("pid_II", planar6_parameters())
    np.testing.assert_allclose(gains.kp, [1.0, 1.8, 1.5, 1.0, 1.8, 1.5], rtol=1e-12)
    pid = DutyPID(gains, 0.01)
    zero = np.zeros(6)
    np.testing.assert_allclose(pid.step(zero, zero, zero), 0.5, atol=1e-15)
    error = np.full(6, 0.1)
    duty = pid.step(error, zero, zero)
    np.testing.assert_allclose(duty, 0.5 + gains.kp * 0.1 + gains.ki * 0.1 * 0.01, rtol=1e-12)
    assert np.all(pid.step(np.full(6, 5.0), zero, zero) == 1.0)


def test_anti_windup_stops_the_integral_while_saturated() -> None:
    gains = load_gain_set("pid_II", planar6_parameters())
    wound, guarded = DutyPID(gains, 0.01), DutyPID(gains, 0.01, anti_windup=True)
    zero = np.zeros(6)
    for _ in range(100):
        wound.step(np.full(6, 1.0), zero, zero)
        guarded.step(np.full(6, 1.0), zero, zero)
    # Back at zero error the wound-up PID still pushes; the guarded one does not.
    assert np.all(wound.step(zero, zero, zero) > 0.7)
    np.testing.assert_allclose(guarded.step(zero, zero, zero), 0.5, atol=1e-12)


def test_every_gain_set_loads() -> None:
    for name in GAIN_SETS:
        assert load_gain_set(name, planar6_parameters()).kp.shape == (6,)
    with pytest.raises(ValidationError, match="pid_start"):
        load_gain_set("pid_start", planar6_parameters())


def test_filtered_derivative_is_a_first_order_lag_of_the_speed() -> None:
    gains = load_gain_set("pd_II", planar6_parameters())
    plain, filtered = DutyPID(gains, 0.01), DutyPID(gains, 0.01, derivative_filter_s=0.03)
    zero = np.zeros(6)
    plain.step(zero, zero, zero)
    filtered.step(zero, zero, zero)
    ramp = np.full(6, 0.01)  # one sample: measured speed jumps to 1 rad/s
    d_plain = plain.step(zero, zero, ramp) - 0.5 + gains.kp * 0.01
    d_filtered = filtered.step(zero, zero, ramp) - 0.5 + gains.kp * 0.01
    np.testing.assert_allclose(d_plain, -gains.kd * 1.0, rtol=1e-9)
    np.testing.assert_allclose(d_filtered, -gains.kd * 1.0 * 0.01 / 0.04, rtol=1e-9)


def _geared_joint_design(r: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, LQServoDesign]:
    # A 12 V gear-motor joint (the motor example's numbers) sampled at 1 ms.
    motor = GearMotor(DCMotor(2.0, 1.5e-3, 0.02, 3e-6, 1e-6, 0.0, 12.0), Gearhead(50.0, 0.8))
    a, b, c = motor.state_space(2e-3)
    phi, gamma = discretize(a, b[:, 0], 1e-3)
    return phi, gamma, c, design_lq_servo(phi, gamma, c, 1.0, r, [0.4, 0.45, 0.5], 1e-3)


def _bounded_step(bound_v: float | None) -> tuple[np.ndarray, np.ndarray, float]:
    """A 1 rad step through a 12 V drive; returns angles, voltages, worst estimate error."""
    phi, gamma, c, design = _geared_joint_design(1 / 144)  # asks for ~90 V unbounded
    controller = LQServoController(design, bound_v=bound_v)
    controller.reset(np.zeros(3))
    x = np.zeros(3)
    angle, volts, worst = np.empty(800), np.empty(800), 0.0
    for k in range(800):
        angle[k] = c @ x
        volts[k] = np.clip(controller.step([1.0], [angle[k]])[0], -12.0, 12.0)
        x = phi @ x + gamma * volts[k]
        worst = max(worst, float(np.abs(controller.estimate[0] - x).max()))
    return angle, volts, worst


def test_a_bound_aware_lq_servo_rides_the_voltage_bound_without_windup() -> None:
    t = np.arange(800) * 1e-3
    clipped, _, clipped_estimate = _bounded_step(None)
    bounded, volts, estimate = _bounded_step(12.0)
    # Measured: clipped outside 72 % overshoot, 0.63 s; bound-aware 1.9 %, 0.116 s.
    assert overshoot_pct(clipped, 0.0, 1.0) > 50.0
    assert overshoot_pct(bounded, 0.0, 1.0) < 5.0
    assert settling_time_s(t, bounded, 0.0, 1.0) < 0.2
    assert np.abs(volts).max() <= 12.0
    # Fed the applied voltage, the observer keeps the true state; fed the asked one it does not.
    assert estimate < 1e-9 < 1e-3 < clipped_estimate


def test_a_bound_that_is_never_reached_changes_nothing() -> None:
    phi, gamma, c, design = _geared_joint_design(10.0)  # peaks at 8.3 V
    runs = []
    for bound in (None, 12.0):
        controller = LQServoController(design, bound_v=bound)
        controller.reset(np.zeros(3))
        x, volts = np.zeros(3), []
        for _ in range(300):
            volts.append(controller.step([1.0], [c @ x])[0])
            x = phi @ x + gamma * volts[-1]
        runs.append(np.array(volts))
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize("bound", [0.0, -1.0, float("nan")])
def test_a_bad_voltage_bound_is_named(bound: float) -> None:
    design = _geared_joint_design(10.0)[3]
    with pytest.raises(ValidationError) as caught:
        LQServoController(design, bound_v=bound)
    assert caught.value.field == "bound_v"


def test_a_one_state_observer_has_the_closed_form_gain() -> None:
    # x(k+1) = 0.9 x(k), y = 2 x: Φ - L C = 0.9 - 2 L = 0.5 gives L = 0.2.
    observer = design_observer([[0.9]], [1.0], [2.0], [0.5])
    np.testing.assert_allclose(observer.gain, [0.2], rtol=1e-12)


@pytest.mark.parametrize(
    ("phi", "gamma", "c", "field"),
    [
        (np.eye(3)[:2], np.ones(3), np.ones(3), "phi"),
        (np.ones(3), np.ones(3), np.ones(3), "phi"),
        (np.zeros((0, 0)), np.ones(0), np.ones(0), "phi"),
        (0.5 * np.eye(3), np.ones(2), np.ones(3), "gamma, c"),
        (0.5 * np.eye(3), np.ones(3), np.ones(4), "gamma, c"),
    ],
)
def test_observer_shapes_are_checked(
    phi: np.ndarray, gamma: np.ndarray, c: np.ndarray, field: str
) -> None:
    with pytest.raises(ValidationError) as error:
        design_observer(phi, gamma, c, (0.1, 0.2, 0.3))
    assert error.value.field == field


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
def test_unobservable_is_judged_relative_to_the_largest_singular_value(scale: float) -> None:
    # Mode 0.7 is not seen, and mode 0.8 only faintly: the observability matrix has singular
    # values ~ scale·(1, 1e-6, 1e-16) in rotated coordinates (the last one is rounding). The
    # rank test is relative to the largest one, so no scale of C, and no faint second mode,
    # makes the pair look observable.
    rotation, _ = np.linalg.qr(np.random.default_rng(5).normal(size=(3, 3)))
    phi = rotation @ np.diag([0.9, 0.8, 0.7]) @ rotation.T
    c = scale * np.array([1.0, 1e-5, 0.0]) @ rotation.T
    with pytest.raises(UnobservableError, match="rank 2 of 3") as error:
        design_observer(phi, np.ones(3), c, (0.1, 0.2, 0.3))
    singular = error.value.singular_values
    assert singular[1] > 1e-9 * singular[0]  # the faint mode counts: rank 2, not 1


def test_an_lq_controller_is_for_one_joint_by_default(sampled: tuple[np.ndarray, ...]) -> None:
    design = design_lq_servo(*sampled, 1.0, 1.0 / 24**2, POLES, 1e-3)
    controller = LQServoController(design)
    assert controller.estimate.shape == (1, 3)
    assert controller.step([1.0], [0.0]).shape == (1,)
    with pytest.raises(ValidationError, match="joints"):
        LQServoController(design, joints=0)


def _position_form_pid(
    kp: float, ki: float, kd: float, dt: float, errors: np.ndarray
) -> np.ndarray:
    """V(k) = k_p e(k) + k_i T Σ_{j<=k} e(j) + k_d (e(k) - e(k-1)) / T, e(-1) = 0 (5.14)."""
    previous = np.concatenate(([0.0], errors[:-1]))
    return kp * errors + ki * dt * np.cumsum(errors) + kd * (errors - previous) / dt


def test_discrete_pid_and_its_state_space_are_the_position_form() -> None:
    pid = DiscretePID(417.7, 21915.4, 0.6, 1e-3)
    rng = np.random.default_rng(7)
    reference, measured = rng.normal(size=30), rng.normal(size=30)
    expected = _position_form_pid(417.7, 21915.4, 0.6, 1e-3, reference - measured)
    ctrl = pid.controller()
    stepped = [ctrl.step(reference[k : k + 1], measured[k : k + 1]) for k in range(30)]
    assert all(v.shape == (1,) for v in stepped)  # one joint by default
    assert DiscretePIDController(pid).step([1.0], [0.0]).shape == (1,)
    np.testing.assert_allclose(np.concatenate(stepped), expected, rtol=1e-9, atol=1e-9)
    a, b, c, d = pid.state_space()
    z, lti = np.zeros(3), []
    for e in reference - measured:
        lti.append(c @ z + d * e)
        z = a @ z + b * e
    np.testing.assert_allclose(lti, expected, rtol=1e-9, atol=1e-9)


def test_a_bounded_pid_clips_both_ways() -> None:
    ctrl = DiscretePID(417.7, 21915.4, 0.6, 1e-3, voltage_bound_v=24.0).controller(joints=2)
    np.testing.assert_array_equal(ctrl.step(np.array([1.0, -1.0]), np.zeros(2)), [24.0, -24.0])


@pytest.mark.parametrize(
    "kwargs",
    [{"kp": -1.0}, {"ki": float("nan")}, {"kd": -0.1}, {"dt_s": -1e-3}, {"dt_s": float("inf")}],
)
def test_bad_discrete_pid_values_are_named(kwargs: dict[str, float]) -> None:
    values = {"kp": 417.7, "ki": 21915.4, "kd": 0.6, "dt_s": 1e-3}
    values.update(kwargs)
    with pytest.raises(ValidationError) as error:
        DiscretePID(**values)
    assert error.value.field == next(iter(kwargs))


def test_duty_pid_defaults_and_checks() -> None:
    gains = load_gain_set("pid_II", planar6_parameters())
    assert DutyPID(gains).dt_s == 0.01  # seed 000: 100 Hz
    for kwargs, field in (
        ({"dt_s": -0.01}, "dt_s"),
        ({"dt_s": float("nan")}, "dt_s"),
        ({"u0": 1.005}, "u0"),
        ({"u0": -0.1}, "u0"),
    ):
        with pytest.raises(ValidationError) as error:
            DutyPID(gains, **kwargs)
        assert error.value.field == field
    with pytest.raises(ValidationError) as error:
        DutyPIDGains(np.array([1.0, -1.0]), np.zeros(2), np.zeros(2))
    assert error.value.field == "kp"


def test_duty_pid_speed_is_the_backward_difference_of_the_angle() -> None:
    gains = DutyPIDGains(np.zeros(1), np.array([0.1]), np.zeros(1))
    pid = DutyPID(gains, 0.01)
    pid.step([0.3], [0.0], [0.3])  # the first sample has no previous angle
    # From 0.3 to 0.32 rad in 10 ms: 2 rad/s, against a desired 0: duty 0.5 - 0.1 · 2.
    np.testing.assert_allclose(pid.step([0.32], [0.0], [0.32]), [0.5 - 0.1 * 2.0], rtol=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_anti_windup_does_not_integrate_an_error_that_would_saturate(sign: float) -> None:
    # Integral action only (k_i = 50 /(rad·s)), u0 = 0.5, T = 0.01 s: an error e adds
    # k_i e T to the duty. With k_i e T = ±0.505 the duty would leave [0, 1] by 0.005, so the
    # guarded PID keeps its integral at 0 and gives u0; small errors it integrates.
    gains = DutyPIDGains(np.zeros(1), np.zeros(1), np.array([50.0]))
    guarded = DutyPID(gains, 0.01, anti_windup=True)
    error = sign * 0.505 / (50.0 * 0.01)
    np.testing.assert_allclose(guarded.step([error], [0.0], [0.0]), [0.5], atol=1e-12)
    small = sign * 0.1 / (50.0 * 0.01)
    guarded.step([small], [0.0], [0.0])
    np.testing.assert_allclose(guarded.step([small], [0.0], [0.0]), [0.5 + sign * 0.2], atol=1e-12)
