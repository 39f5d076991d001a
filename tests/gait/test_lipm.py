"""The 3D LIPM (seed 001, eqs. 2.38-2.45) and the ZMP system (3.1-3.9)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from biped.errors import ValidationError
from biped.gait.lipm import (
    ConstraintPlane,
    ZmpModel,
    lipm_free_motion,
    sloped_plane_acceleration,
    zmp_from_com,
)


@pytest.mark.parametrize("dt_s", [1e-3, 5e-3, 0.1])
def test_discretisation_equals_the_matrix_exponential(dt_s: float) -> None:
    model = ZmpModel(0.6, 10.0)
    a, b, c = model.continuous()
    phi, theta, c_d = model.discrete(dt_s)
    block = np.zeros((4, 4))
    block[:3, :3], block[:3, 3] = a * dt_s, b * dt_s
    exact = scipy.linalg.expm(block)
    np.testing.assert_allclose(phi, exact[:3, :3], rtol=0, atol=1e-15)
    np.testing.assert_allclose(theta, exact[:3, 3], rtol=1e-12, atol=0)
    np.testing.assert_array_equal(c_d, c)
    np.testing.assert_allclose(c, [1.0, 0.0, -0.06], rtol=1e-15)  # C of (3.1), Table 3.1


def test_closed_form_matches_numeric_integration() -> None:
    z_c, g, p = 0.8, 9.81, 0.05
    t = np.linspace(0.0, 1.5, 61)
    position, velocity, acceleration = lipm_free_motion(t, 0.02, 0.3, z_c, g, p)
    solution = scipy.integrate.solve_ivp(
        lambda _, s: [s[1], g / z_c * (s[0] - p)],
        (0, 1.5),
        [0.02, 0.3],
        t_eval=t,
        rtol=1e-12,
        atol=1e-13,
        method="DOP853",
    )
    np.testing.assert_allclose(position, solution.y[0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(velocity, solution.y[1], rtol=0, atol=1e-9)
    # The ZMP of the motion is the fixed point p (2.44).
    np.testing.assert_allclose(zmp_from_com(position, acceleration, z_c, g), p, atol=1e-13)


def test_slope_does_not_change_the_torque_free_motion() -> None:
    # With τ = 0 the slope terms of (2.40)-(2.41) cancel: ẍ = (g/z_c) x on any plane.
    plane = ConstraintPlane(0.5, k_x=0.2, k_y=-0.1, g=9.81)

    def rhs(_: float, s: np.ndarray) -> list[float]:
        ddx, ddy = sloped_plane_acceleration(plane, s[0], s[2])
        return [s[1], float(ddx), s[3], float(ddy)]

    t = np.linspace(0.0, 1.0, 21)
    start = [0.03, 0.2, -0.05, 0.1]
    solution = scipy.integrate.solve_ivp(
        rhs, (0, 1.0), start, t_eval=t, rtol=1e-12, atol=1e-13, method="DOP853"
    )
    x, *_ = lipm_free_motion(t, 0.03, 0.2, 0.5, 9.81)
    y, *_ = lipm_free_motion(t, -0.05, 0.1, 0.5, 9.81)
    np.testing.assert_allclose(solution.y[0], x, atol=1e-9)
    np.testing.assert_allclose(solution.y[2], y, atol=1e-9)
    np.testing.assert_allclose(plane.height(x, y), 0.2 * x - 0.1 * y + 0.5, rtol=1e-15)


def test_sloped_plane_accelerations_satisfy_2_40_2_41_with_torque() -> None:
    plane = ConstraintPlane(0.6, k_x=0.15, k_y=0.1)
    x, y, tx, ty, m = 0.04, -0.07, 3.0, -2.0, 20.0
    ddx, ddy = sloped_plane_acceleration(plane, x, y, tx, ty, m)
    cross = x * ddy - ddx * y
    assert ddy == pytest.approx(9.81 / 0.6 * y - 0.15 / 0.6 * cross - tx / (m * 0.6), abs=1e-13)
    assert ddx == pytest.approx(9.81 / 0.6 * x + 0.1 / 0.6 * cross + ty / (m * 0.6), abs=1e-13)


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: ZmpModel(0.0), "z_c"),
        (lambda: ZmpModel(-0.5), "z_c"),
        (lambda: ZmpModel(0.5, g=0.0), "g"),
        (lambda: ZmpModel(0.5).discrete(0.0), "dt_s"),
        (lambda: ConstraintPlane(0.5, k_x=float("nan")), "k_x"),
        (lambda: lipm_free_motion([0.0], 0.0, 0.0, 0.0), "z_c"),
    ],
)
def test_bad_input_names_the_value(build: object, field: str) -> None:
    with pytest.raises(ValidationError) as raised:
        build()  # type: ignore[operator]
    assert raised.value.field == field


def test_vertical_acceleration_is_the_second_derivative_of_the_height() -> None:
    # Along x = sin t, y = t² on the plane, z̈ by a central difference of z(t) (2.39).
    plane = ConstraintPlane(0.5, k_x=0.2, k_y=-0.1)
    t, h = 0.7, 1e-4
    times = np.array([t - h, t, t + h])
    z = plane.height(np.sin(times), times**2)
    second = (z[0] - 2.0 * z[1] + z[2]) / h**2
    assert float(plane.vertical_acceleration(-np.sin(t), 2.0)) == pytest.approx(second, abs=1e-6)


def test_time_constant_is_the_one_of_the_free_motion() -> None:
    # From rest at c0 = 1 above p = 0, c(T_c) = cosh(1) (2.42).
    plane = ConstraintPlane(0.4, g=10.0)
    assert plane.time_constant_s == pytest.approx(0.2, rel=1e-15)
    position, *_ = lipm_free_motion([plane.time_constant_s], 1.0, 0.0, 0.4, 10.0)
    assert float(position[0]) == pytest.approx(np.cosh(1.0), rel=1e-14)


def test_torques_are_per_kilogram_by_default_and_the_mass_is_checked() -> None:
    plane = ConstraintPlane(0.6, k_x=0.15, k_y=0.1)
    per_kg = sloped_plane_acceleration(plane, 0.04, -0.07, 3.0, -2.0)
    np.testing.assert_array_equal(
        per_kg, sloped_plane_acceleration(plane, 0.04, -0.07, 3.0, -2.0, 1.0)
    )
    for mass in (0.0, -1.0, float("nan")):
        with pytest.raises(ValidationError) as raised:
            sloped_plane_acceleration(plane, 0.0, 0.0, mass_kg=mass)
        assert raised.value.field == "mass_kg"


def test_free_motion_of_several_starts_is_each_start_s_motion() -> None:
    t = np.linspace(0.0, 1.0, 11)
    c0, v0, p = np.array([0.02, -0.03]), np.array([0.3, 0.1]), np.array([0.05, 0.0])
    together = lipm_free_motion(t, c0, v0, 0.8, 9.81, p)
    for k in range(2):
        alone = lipm_free_motion(t, c0[k], v0[k], 0.8, 9.81, p[k])
        for both, one in zip(together, alone, strict=True):
            assert both.shape == (11, 2)
            np.testing.assert_allclose(both[:, k], one, rtol=0, atol=1e-15)
