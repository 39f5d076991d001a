"""The stabilizer's laws on the linear inverted pendulum: closed forms, signs, bounds, gains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.control.stabilizer import (
    StabilizerGains,
    com_shift,
    dcm_zmp_shift,
    load_length_rate,
)
from biped.errors import ValidationError
from biped.params import Quantity

G = 9.81
Z_C = 0.8
OMEGA = math.sqrt(G / Z_C)


def _lipm_error(e0: float, v0: float, rate: float, t_end: float, dt: float) -> tuple[float, float]:
    """COM error and rate of the LIPM error dynamics ``ë = ω² (e - Δp)`` under the law,
    integrated by RK4 (the plan's ZMP cancels against its own COM)."""

    def derivative(state: np.ndarray) -> np.ndarray:
        e, v = state
        shift = float(dcm_zmp_shift(e, v, OMEGA, rate))
        return np.array([v, OMEGA**2 * (e - shift)])

    state = np.array([e0, v0])
    for _ in range(round(t_end / dt)):
        k1 = derivative(state)
        k2 = derivative(state + dt / 2 * k1)
        k3 = derivative(state + dt / 2 * k2)
        k4 = derivative(state + dt * k3)
        state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return float(state[0]), float(state[1])


@pytest.mark.parametrize("rate", [5.0, 20.0])
def test_the_dcm_error_decays_at_the_designed_rate(rate: float) -> None:
    e0, v0, t = 0.02, 0.05, 0.3
    e, v = _lipm_error(e0, v0, rate, t, 1e-4)
    xi0 = e0 + v0 / OMEGA
    # ξ_e(t) = ξ_e(0) exp(-k t) ...
    assert e + v / OMEGA == pytest.approx(xi0 * math.exp(-rate * t), rel=1e-9, abs=1e-12)
    # ... and ė = ω (ξ_e - e): e(t) = e0 exp(-ω t) + ω ξ0 (exp(-k t) - exp(-ω t)) / (ω - k).
    closed = e0 * math.exp(-OMEGA * t) + OMEGA * xi0 * (
        math.exp(-rate * t) - math.exp(-OMEGA * t)
    ) / (OMEGA - rate)
    assert e == pytest.approx(closed, rel=1e-9)


def test_with_a_zero_rate_the_dcm_error_is_held() -> None:
    # k = 0 gives Δp = ξ_e: ξ̇_e = 0, the DCM error neither grows nor decays, while the COM
    # error converges onto it: e(t) = ξ0 + (e0 - ξ0) exp(-ω t).
    e, v = _lipm_error(0.01, 0.02, 0.0, 0.5, 1e-4)
    xi0 = 0.01 + 0.02 / OMEGA
    assert e + v / OMEGA == pytest.approx(xi0, rel=1e-9)
    assert e == pytest.approx(xi0 + (0.01 - xi0) * math.exp(-OMEGA * 0.5), rel=1e-9)


def test_a_com_ahead_moves_the_zmp_forward_and_the_pelvis_back() -> None:
    gains = StabilizerGains(enabled=True)
    ahead = np.array([0.01, -0.005])
    shift = dcm_zmp_shift(ahead, np.zeros(2), OMEGA, gains.dcm_rate_1_s)
    assert shift == pytest.approx((1 + 20.0 / OMEGA) * ahead, rel=1e-12)
    assert shift[0] > 0.0 > shift[1]
    pelvis = com_shift(ahead, np.zeros(2), gains)
    assert pelvis == pytest.approx(-0.3 * ahead, rel=1e-12)
    # The integral alone: 0.01 m·s over T_I = 1 s asks 10 mm back; the bound caps it at 50 mm.
    assert com_shift(np.zeros(2), [0.01, 0.2], gains) == pytest.approx([-0.01, -0.05], rel=1e-12)


def test_the_load_loop_lengthens_the_leg_that_carries_too_little() -> None:
    gains = StabilizerGains(enabled=True)
    # The right sole carries 10 % less than planned, the left 10 % more: s_e = 0.2.
    assert load_length_rate(0.2, 0.0, gains) == pytest.approx(0.01 / 0.0375 * 0.2, rel=1e-12)
    # With no error the correction decays with T_d: Δż = -Δz / T_d.
    assert load_length_rate(0.0, 0.002, gains) == pytest.approx(-0.02, rel=1e-12)


def test_the_gains_come_from_a_section_in_si() -> None:
    section = {
        "enabled": Quantity(1.0, "count", "robot file"),
        "dcm_time_constant": Quantity(0.1, "ms", "robot file"),
        "com_gain": Quantity(0.5, "ratio", "robot file"),
        "ankle_joints": Quantity(1.0, "count", "robot file"),
    }
    gains = StabilizerGains.from_section(section)
    assert gains.enabled and gains.ankle_joints == 1
    assert gains.dcm_rate_1_s == pytest.approx(10.0, rel=1e-12)
    assert gains.com_gain == 0.5
    assert gains.load_time_s == StabilizerGains().load_time_s
    assert not StabilizerGains.from_section({}).enabled


def test_bad_gains_are_refused_by_name() -> None:
    with pytest.raises(ValidationError, match=r"stabilizer\.dcm_time_constant_s"):
        StabilizerGains(dcm_time_constant_s=0.0)
    with pytest.raises(ValidationError, match=r"stabilizer\.com_gain"):
        StabilizerGains(com_gain=-1.0)
    with pytest.raises(ValidationError, match=r"stabilizer\.ankle_joints"):
        StabilizerGains(ankle_joints=4)
    with pytest.raises(ValidationError, match="dcm_gain"):
        StabilizerGains.from_section({"dcm_gain": Quantity(1.0, "1", "x")})
