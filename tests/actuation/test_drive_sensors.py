"""H-bridge duty↔voltage map and the encoder and potentiometer chains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.actuation.drive import HBridge
from biped.actuation.sensors import Potentiometer, QuadratureEncoder
from biped.errors import ValidationError
from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.robots.spatial10.params import shipped_parameters as spatial10_parameters


def test_duty_to_voltage_at_0_50_100_percent() -> None:
    bridge = HBridge.from_section(planar6_parameters().section("h_bridge"))
    np.testing.assert_allclose(bridge.voltage([0.0, 0.5, 1.0]), [-12.0, 0.0, 12.0], atol=1e-15)
    np.testing.assert_allclose(bridge.duty([-12.0, 0.0, 12.0]), [0.0, 0.5, 1.0], atol=1e-15)
    assert bridge.voltage(0.8, brake=True) == 0.0


def test_duty_round_trip_and_pwm_resolution() -> None:
    bridge = HBridge(pwm_bits=8)
    duty = np.linspace(0.0, 1.0, 37)
    np.testing.assert_allclose(bridge.duty(bridge.voltage(duty)), duty, atol=1e-15)
    quantised = bridge.quantize(duty)
    assert np.abs(quantised - duty).max() <= 0.5 / 255 + 1e-15
    np.testing.assert_allclose(quantised * 255, np.rint(quantised * 255), atol=1e-9)


@pytest.mark.parametrize("duty", [-0.01, 1.2, math.nan])
def test_duty_outside_0_1_is_rejected(duty: float) -> None:
    with pytest.raises(ValidationError, match="duty") as error:
        HBridge().voltage([0.5, duty])
    assert repr(duty) in str(error.value) or "nan" in str(error.value)


def test_current_limit_bounds_the_steady_current() -> None:
    bridge = HBridge(current_limit_a=3.0)
    volts = bridge.limit_current(np.array([12.0, -12.0, 1.0]), np.array([2.0, 0.0, 0.0]), 2.5)
    np.testing.assert_allclose(volts, [9.5, -7.5, 1.0], atol=1e-15)


def test_one_count_is_360_over_500_gear_at_the_joint() -> None:
    encoder = QuadratureEncoder.from_section(planar6_parameters().section("encoder"), 19.5)
    assert math.degrees(encoder.count_rad) == pytest.approx(360.0 / (500 * 19.5), rel=1e-14)


def test_counts_of_a_known_motion_are_exact_to_one_count() -> None:
    encoder = QuadratureEncoder(500, 19.0)
    t = np.linspace(0.0, 2.0, 20001)
    angle = 0.6 * np.sin(2 * np.pi * 1.5 * t) + 0.2 * t
    counts = encoder.count_path(angle)
    exact = angle / encoder.count_rad
    assert np.abs(counts - exact).max() <= 1.0
    # Forward moves count on whole pulses, backward on the half-pulse edge: hysteresis.
    assert np.all(counts >= np.floor(exact)) and np.all(counts <= np.floor(exact + 0.5))
    # A full motor turn forward is exactly 500 counts.
    turn = encoder.count_path(np.linspace(0.0, 2 * np.pi / 19.0, 1001))
    assert int(turn[-1] - turn[0]) == 500


def test_potentiometer_resolution_and_round_trip() -> None:
    pot = Potentiometer.from_section(spatial10_parameters().section("potentiometer"))
    assert pot.codes == 1023
    assert pot.resolution_rad == pytest.approx(math.radians(300.0) / 1023, rel=1e-14)
    q = np.linspace(-2.0, 2.0, 101)
    assert np.abs(pot.read(q) - q).max() <= 0.5 * pot.resolution_rad + 1e-12
    assert pot.code(10.0) == 1023 and pot.code(-10.0) == 0
