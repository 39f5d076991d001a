"""DC motor model against closed forms, and its exact discretisation against expm."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from biped.actuation.motor import DCMotor, Gearhead, GearMotor, discretize, gear_motor_from_section
from biped.errors import ValidationError
from biped.robots.spatial10.params import shipped_parameters as spatial10_parameters


@pytest.fixture
def table51() -> GearMotor:
    return gear_motor_from_section(spatial10_parameters().section("motor"), "spatial10_motor")


def test_table51_values_load_in_si(table51: GearMotor) -> None:
    m = table51.motor
    assert (m.resistance_ohm, m.inductance_h, m.torque_constant_nm_a) == (2.7, 1.4e-3, 5.3e-2)
    assert m.rotor_inertia_kgm2 == pytest.approx(4.9e-6, rel=1e-12)
    assert m.viscous_friction_nms == pytest.approx(2.5e-5, rel=1e-12)


def test_steady_state_speed_matches_the_closed_form(table51: GearMotor) -> None:
    m = table51.motor
    k, r, b = m.torque_constant_nm_a, m.resistance_ohm, m.viscous_friction_nms
    expected = k * 12.0 / (r * b + k * k)
    assert m.steady_state_speed(12.0) == pytest.approx(expected, rel=1e-14)
    # The simulated model settles to it: 0.2 s is > 40 mechanical time constants.
    a, bb, _ = table51.state_space()
    _, gamma = discretize(a, bb[:, 0], 0.2)
    x = gamma * 12.0
    assert x[1] == pytest.approx(expected, rel=1e-9)
    assert x[2] == pytest.approx(b * expected / k, rel=1e-9)  # current that holds friction


def test_time_constants_are_the_roots_of_eq_5_5(table51: GearMotor) -> None:
    m = table51.motor
    lj = m.inductance_h * m.rotor_inertia_kgm2
    c1 = m.inductance_h * m.viscous_friction_nms + m.resistance_ohm * m.rotor_inertia_kgm2
    c0 = m.resistance_ohm * m.viscous_friction_nms + m.torque_constant_nm_a**2
    disc = math.sqrt(c1 * c1 - 4 * lj * c0)
    s_fast, s_slow = (-c1 - disc) / (2 * lj), (-c1 + disc) / (2 * lj)
    fast, slow = table51.time_constants_s()
    assert fast == pytest.approx(-1 / s_fast, rel=1e-12)
    assert slow == pytest.approx(-1 / s_slow, rel=1e-12)
    assert (fast, slow) == pytest.approx((5.9354e-4, 4.01796e-3), rel=1e-4)


def test_thesis_realisation_is_eq_5_6(table51: GearMotor) -> None:
    m = table51.motor
    a, b, c = table51.thesis_state_space()
    lj = m.inductance_h * m.rotor_inertia_kgm2
    expected = np.array(
        [
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [
                0.0,
                -(m.resistance_ohm * m.viscous_friction_nms + m.torque_constant_nm_a**2) / lj,
                -(m.inductance_h * m.viscous_friction_nms + m.resistance_ohm * m.rotor_inertia_kgm2)
                / lj,
            ],
        ]
    )
    np.testing.assert_allclose(a, expected, rtol=1e-10, atol=1e-6)
    np.testing.assert_allclose(b, [0.0, 0.0, m.torque_constant_nm_a / lj], rtol=1e-12)
    np.testing.assert_array_equal(c, [1.0, 0.0, 0.0])


def test_discretisation_matches_expm_and_the_integral(table51: GearMotor) -> None:
    a, b, _ = table51.state_space()
    dt = 1e-3
    phi, gamma = discretize(a, b, dt)
    np.testing.assert_allclose(phi, scipy.linalg.expm(a * dt), rtol=1e-12, atol=1e-15)
    # Every row of Φ and Γ from the exponential of the augmented matrix (Van Loan):
    # expm([[A, B], [0, 0]] T) = [[Φ, Γ], [0, 1]]. (A Γ = (Φ - I) B alone says nothing about
    # Γ's angle row, since A's first column is zero.)
    inputs = np.atleast_2d(b.T).T  # (3, m): voltage, and the load torque where given
    block = np.zeros((3 + inputs.shape[1],) * 2)
    block[:3, :3], block[:3, 3:] = a, inputs
    exp = scipy.linalg.expm(block * dt)
    np.testing.assert_allclose(phi, exp[:3, :3], rtol=1e-12, atol=1e-15)
    gamma_2d = np.atleast_2d(gamma.T).T
    for row in range(3):
        np.testing.assert_allclose(gamma_2d[row], exp[row, 3:], rtol=1e-9, atol=0.0)
    assert np.all(gamma_2d[0] != 0.0)  # the angle row is checked, not zero on both sides


def test_gearhead_reflects_inertia_friction_and_torque() -> None:
    motor = DCMotor(2.0, 1e-3, 0.02, 3e-6, 1e-6, 0.003, 12.0)
    geared = GearMotor(motor, Gearhead(19.5, 0.73, 1e-7))
    assert geared.reflected_inertia_kgm2 == pytest.approx(19.5**2 * 3.1e-6, rel=1e-14)
    assert geared.reflected_viscous_nms == pytest.approx(19.5**2 * 1e-6, rel=1e-14)
    assert geared.coulomb_friction_nm == pytest.approx(19.5 * 0.003, rel=1e-14)
    assert geared.torque_per_amp_nm_a == pytest.approx(0.73 * 19.5 * 0.02, rel=1e-14)
    k_t, k_e = 0.73 * 19.5 * 0.02, 19.5 * 0.02
    expected = k_t * 6.0 / (2.0 * 19.5**2 * 1e-6 + k_t * k_e)
    assert geared.steady_state_speed(6.0) == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"resistance_ohm": 0.0}, "resistance_ohm"),
        ({"resistance_ohm": -1.0}, "resistance_ohm"),
        ({"rotor_inertia_kgm2": 0.0}, "rotor_inertia_kgm2"),
        ({"inductance_h": -1e-3}, "inductance_h"),
    ],
)
def test_non_physical_motor_is_rejected(kwargs: dict[str, float], name: str) -> None:
    values = {
        "resistance_ohm": 2.7,
        "inductance_h": 1.4e-3,
        "torque_constant_nm_a": 0.053,
        "rotor_inertia_kgm2": 4.9e-6,
    }
    values.update(kwargs)
    with pytest.raises(ValidationError, match=name) as error:
        DCMotor(**values)
    assert str(next(iter(kwargs.values()))) in str(error.value)


@pytest.mark.parametrize("ratio", [0.0, -19.0])
def test_non_positive_gear_ratio_is_rejected(ratio: float) -> None:
    with pytest.raises(ValidationError, match="gear ratio") as error:
        Gearhead(ratio)
    assert str(ratio) in str(error.value)


def test_an_incomplete_motor_section_is_named_with_the_key_it_lacks() -> None:
    section = dict(spatial10_parameters().section("motor"))
    del section["torque_constant"]
    with pytest.raises(ValidationError, match=r"\[nema17\].*torque_constant"):
        gear_motor_from_section(section, "nema17")
    with pytest.raises(ValidationError, match="unknown_section"):
        spatial10_parameters().section("unknown_section")


def test_without_a_gearhead_the_model_is_the_bare_motor_of_eqs_5_3_5_4() -> None:
    # The defaults: no friction, 12 V, and a direct drive (N = 1, η = 1, no gear inertia).
    r, l_h, k, j = 2.0, 1e-3, 0.02, 3e-6
    motor = DCMotor(r, l_h, k, j)
    assert (motor.viscous_friction_nms, motor.coulomb_friction_nm) == (0.0, 0.0)
    assert motor.rated_voltage_v == 12.0
    a, b, _ = GearMotor(motor).state_space()
    # J dω/dt = K i and L di/dt = V - R i - K ω, written out.
    np.testing.assert_allclose(a[1], [0.0, 0.0, k / j], rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(a[2], [0.0, -k / l_h, -r / l_h], rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(b[1:], [[0.0, 1.0 / j], [1.0 / l_h, 0.0]], rtol=1e-15, atol=0.0)


def test_a_load_torque_accelerates_the_joint_inertia_and_settles_against_the_back_emf() -> None:
    motor = DCMotor(2.0, 1e-3, 0.02, 3e-6, 1e-6, 0.0, 12.0)
    geared = GearMotor(motor, Gearhead(19.5, 0.73, 1e-7))
    load_kgm2, torque_nm = 2e-3, 0.05
    a, b, _ = geared.state_space(load_kgm2)
    # From rest, with no current, Newton at the joint: dω/dt = τ / J_eq, with
    # J_eq = N² (J + J_g) + J_load.
    j_eq = 19.5**2 * (3e-6 + 1e-7) + load_kgm2
    assert (a @ np.zeros(3) + b[:, 1] * torque_nm)[1] == pytest.approx(torque_nm / j_eq, rel=1e-14)
    # At V = 0 the steady state has R i = -K_e ω and K_t i - N² b ω + τ = 0, so
    # ω = τ / (N² b + K_t K_e / R), whatever the inertia. 20 s is > 100 time constants.
    k_t, k_e = 0.73 * 19.5 * 0.02, 19.5 * 0.02
    speed = torque_nm / (19.5**2 * 1e-6 + k_t * k_e / 2.0)
    _, gamma = discretize(a, b, 20.0)
    np.testing.assert_allclose(
        (gamma[:, 1] * torque_nm)[1:], [speed, -k_e * speed / 2.0], rtol=1e-9
    )


@pytest.mark.parametrize(
    "kwargs",
    [{"viscous_friction_nms": -1e-6}, {"coulomb_friction_nm": -0.01}],
)
def test_negative_friction_is_rejected(kwargs: dict[str, float]) -> None:
    with pytest.raises(ValidationError) as error:
        DCMotor(2.7, 1.4e-3, 0.053, 4.9e-6, **kwargs)
    assert str(next(iter(kwargs.values()))) in str(error.value)


def test_negative_load_inertia_is_rejected(table51: GearMotor) -> None:
    with pytest.raises(ValidationError, match="load_inertia_kgm2"):
        table51.state_space(-1e-4)


@pytest.mark.parametrize("efficiency", [0.0, -0.5, float("nan"), float(np.nextafter(1.0, 2.0))])
def test_gear_efficiency_outside_0_1_is_rejected(efficiency: float) -> None:
    with pytest.raises(ValidationError, match="gear efficiency"):
        Gearhead(19.5, efficiency)
    assert Gearhead(19.5, 1.0).efficiency == 1.0  # the closed end of (0, 1]
