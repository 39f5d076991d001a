"""DC motor model against closed forms, and its exact discretisation against expm."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from biped.actuation.motor import DCMotor, Gearhead, GearMotor, discretize, load_gear_motor
from biped.errors import ValidationError


@pytest.fixture
def table51() -> GearMotor:
    return load_gear_motor("spatial10_motor")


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


def test_unknown_motor_name() -> None:
    with pytest.raises(ValidationError, match="nema17"):
        load_gear_motor("nema17")
