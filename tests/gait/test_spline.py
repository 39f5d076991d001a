"""Splines against the thesis' matrix forms (4.11) and (4.12), seed 000."""

from __future__ import annotations

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.gait import spline


def thesis_clamped_coefficients(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Solve eqs. (4.5), (4.7), (4.9), (4.10) for c_k1, c_k2, c_k3; shape (n-1, 3)."""
    n = x.size
    h, f = np.diff(x), np.diff(y)
    m = 3 * (n - 1)
    a, b = np.zeros((m, m)), np.zeros(m)
    row = 0
    a[row, 0] = 1.0  # (4.10) first slope is zero
    row += 1
    for k in range(n - 1):
        c = 3 * k
        a[row, c : c + 3] = [h[k], h[k] ** 2, h[k] ** 3]  # (4.5)
        b[row] = f[k]
        row += 1
        if k < n - 2:
            a[row, c : c + 4] = [1.0, 2 * h[k], 3 * h[k] ** 2, -1.0]  # (4.7)
            row += 1
            a[row, c + 1 : c + 3] = [2.0, 6 * h[k]]  # (4.9)
            a[row, c + 4] = -2.0
            row += 1
    a[row, m - 3 : m] = [1.0, 2 * h[-1], 3 * h[-1] ** 2]  # (4.10) last slope is zero
    return np.linalg.solve(a, b).reshape(n - 1, 3)


def thesis_hip_coefficients(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Solve eq. (4.12) (its 3h_1^3 read as 3h_1^2, the slope of a cubic); shape (2, 3)."""
    h1, h2 = np.diff(x)
    f1, f2 = np.diff(y)
    a = np.array(
        [
            [h1, h1**2, h1**3, 0, 0, 0],
            [1, 2 * h1, 3 * h1**2, -1, 0, 0],
            [0, 2, 6 * h1, 0, -2, 0],
            [0, 0, 0, h2, h2**2, h2**3],
            [-1, 0, 0, 1, 2 * h2, 3 * h2**2],
            [0, -2, 0, 0, 2, 6 * h2],
        ],
        dtype=float,
    )
    return np.linalg.solve(a, [f1, 0, 0, f2, 0, 0]).reshape(2, 3)


def ppoly_coefficients(poly: spline.PPoly) -> np.ndarray:
    # PPoly rows are (t - t_k)^3, ^2, ^1, ^0: c_k3, c_k2, c_k1, y_k.
    return poly.c[:3][::-1].T


@pytest.mark.parametrize("n", [4, 5, 7])
def test_clamped_spline_equals_the_thesis_matrix_solution(n: int) -> None:
    rng = np.random.default_rng(n)
    x = np.cumsum(rng.uniform(0.1, 0.5, n))
    y = rng.uniform(-1.0, 1.0, n)
    poly = spline.clamped_spline(x, y)
    np.testing.assert_allclose(
        ppoly_coefficients(poly), thesis_clamped_coefficients(x, y), rtol=1e-10, atol=1e-10
    )
    np.testing.assert_allclose(poly(x), y, atol=1e-12)
    np.testing.assert_allclose(poly(x[[0, -1]], 1), 0.0, atol=1e-12)


def test_drifting_periodic_spline_equals_the_thesis_hip_spline() -> None:
    x = np.array([0.0, 0.2, 1.0])
    y = np.array([0.18, 0.22, 0.58])
    poly = spline.drifting_periodic_spline(x, y)
    np.testing.assert_allclose(
        ppoly_coefficients(poly), thesis_hip_coefficients(x, y), rtol=1e-10, atol=1e-12
    )
    np.testing.assert_allclose(poly(x), y, atol=1e-12)
    for nu in (1, 2):
        assert poly(x[0], nu) == pytest.approx(float(poly(x[-1], nu)), abs=1e-10)


def test_quintic_spline_has_zero_slope_and_curvature_at_both_ends() -> None:
    x = np.array([0.0, 0.2, 0.55, 1.0, 1.2])
    y = np.array([0.0, 0.03, 0.38, 0.77, 0.8])
    poly = spline.quintic_clamped_spline(x, y)
    np.testing.assert_allclose(poly(x), y, atol=1e-12)
    for nu in (1, 2):
        np.testing.assert_allclose(poly(x[[0, -1]], nu), 0.0, atol=1e-10)
    inner = x[1:-1]
    for nu in range(5):  # C⁴ inside
        np.testing.assert_allclose(
            poly(inner - 1e-12, nu), poly(inner + 1e-12, nu), rtol=1e-6, atol=1e-6
        )


def test_hermite_quintic_meets_both_end_states() -> None:
    poly = spline.hermite_quintic(1.0, 2.5, [0.1, -0.2, 0.3], [1.0, 0.5, -0.4])
    for nu, (start, end) in enumerate(zip([0.1, -0.2, 0.3], [1.0, 0.5, -0.4], strict=True)):
        assert poly(1.0, nu) == pytest.approx(start, abs=1e-12)
        assert poly(2.5, nu) == pytest.approx(end, abs=1e-12)


def test_concatenate_joins_pieces_and_refuses_gaps() -> None:
    joined = spline.concatenate(
        [spline.constant(0.0, 1.0, 2.0), spline.clamped_spline([1.0, 2.0], [2.0, 3.0])]
    )
    np.testing.assert_allclose(joined([0.5, 1.0, 2.0]), [2.0, 2.0, 3.0], atol=1e-12)
    with pytest.raises(ValidationError):
        spline.concatenate([spline.constant(0.0, 1.0, 2.0), spline.constant(1.5, 2.0, 2.0)])


def test_knots_must_increase() -> None:
    with pytest.raises(ValidationError, match="strictly increasing"):
        spline.clamped_spline([0.0, 1.0, 1.0], [0.0, 1.0, 2.0])


@pytest.mark.parametrize("x", [[0.5, 0.9, 1.3], [2.0, 2.3, 4.5]])
def test_drifting_periodic_spline_off_the_unit_interval(x: list[float]) -> None:
    # The thesis' hip spline on intervals that neither start at 0 nor last 1 s.
    knots = np.array(x)
    y = np.array([0.18, 0.22, 0.58])
    poly = spline.drifting_periodic_spline(knots, y)
    np.testing.assert_allclose(
        ppoly_coefficients(poly), thesis_hip_coefficients(knots, y), rtol=1e-10, atol=1e-12
    )
    np.testing.assert_allclose(poly(knots), y, atol=1e-12)


def test_two_knot_quintic_is_the_minimum_jerk_polynomial() -> None:
    # Zero slope and curvature at both ends of one interval: y0 + Δy (10 s³ - 15 s⁴ + 6 s⁵).
    poly = spline.quintic_clamped_spline([1.0, 3.0], [0.2, -0.4])
    t = np.linspace(1.0, 3.0, 9)
    s = (t - 1.0) / 2.0
    np.testing.assert_allclose(poly(t), 0.2 - 0.6 * (10 * s**3 - 15 * s**4 + 6 * s**5), atol=1e-12)


def test_splines_of_several_columns_are_the_splines_of_each_column() -> None:
    x = np.array([0.0, 0.2, 0.55, 1.0, 1.2])
    y = np.column_stack(([0.0, 0.03, 0.38, 0.77, 0.8], [0.1, -0.2, 0.0, 0.4, 0.3]))
    t = np.linspace(0.0, 1.2, 25)
    for build in (spline.clamped_spline, spline.quintic_clamped_spline):
        both = build(x, y)
        assert both(t).shape == (25, 2)
        for j, column in enumerate(spline.split(both)):
            np.testing.assert_allclose(column(t), build(x, y[:, j])(t), rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("build", "t", "y"),
    [
        (spline.clamped_spline, [0.0, 1.0, 2.0], [0.0, 1.0]),
        (spline.clamped_spline, [[0.0, 1.0], [2.0, 3.0]], [[0.0, 1.0], [2.0, 3.0]]),
        (spline.clamped_spline, [0.0], [1.0]),
        (spline.quintic_clamped_spline, [0.0], [1.0]),
        (spline.drifting_periodic_spline, [0.0, 1.0], [0.0, 1.0]),
    ],
)
def test_knots_need_matching_times_and_enough_of_them(
    build: object, t: list[float], y: list[float]
) -> None:
    with pytest.raises(ValidationError, match="spline knots"):
        build(t, y)  # type: ignore[operator]


def test_concatenate_keeps_every_break_of_every_piece() -> None:
    first = spline.clamped_spline([0.0, 0.5, 1.0], [0.0, 1.0, 2.0])
    joined = spline.concatenate([first, spline.constant(1.0, 2.0, 2.0)])
    np.testing.assert_array_equal(joined.x, [0.0, 0.5, 1.0, 2.0])
    np.testing.assert_allclose(joined([0.25, 0.5, 1.5]), [first(0.25), 1.0, 2.0], atol=1e-12)
    with pytest.raises(ValidationError, match="contiguous"):
        spline.concatenate([first, spline.constant(0.5, 2.0, 2.0)])  # starts at an inner break


def test_shifted_is_the_same_curve_later_and_offset() -> None:
    poly = spline.clamped_spline([0.0, 0.4, 1.0], [0.0, 0.3, -0.1])
    later = spline.shifted(poly, 0.75, dy=0.2)
    t = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(later(t + 0.75), poly(t) + 0.2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(later(t + 0.75, 1), poly(t, 1), rtol=0, atol=1e-12)


def test_the_closed_form_quintic_is_the_bernstein_one() -> None:
    rng = np.random.default_rng(7)
    for _ in range(200):
        t0 = float(rng.uniform(-5.0, 5.0))
        t1 = t0 + float(rng.uniform(0.2, 5.0))
        start, end = list(rng.normal(size=3)), list(rng.normal(size=3))
        exact = spline.hermite_quintic(t0, t1, start, end)
        closed = spline.hermite_quintic_closed(t0, t1, start, end)
        t = np.linspace(t0, t1, 41)
        for nu in range(3):
            scale = max(1.0, float(np.max(np.abs(exact(t, nu)))))
            np.testing.assert_allclose(closed(t, nu), exact(t, nu), rtol=0.0, atol=1e-11 * scale)
        for nu, (a, b) in enumerate(zip(start, end, strict=True)):
            assert closed(t0, nu) == pytest.approx(a, abs=1e-12)
            assert closed(t1, nu) == pytest.approx(b, abs=1e-10)
    with pytest.raises(ValidationError):
        spline.hermite_quintic_closed(1.0, 1.0, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0])
