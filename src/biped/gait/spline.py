"""Splines for walking patterns (seed 000, section 4.1), built on scipy.interpolate.

- :func:`clamped_spline`: the n-point cubic spline with zero end slopes of eqs. (4.1)-(4.11).
- :func:`quintic_clamped_spline`: beyond the thesis, zero end slope *and* curvature, so a foot
  that starts or stops on the ground has a continuous acceleration there too.
- :func:`drifting_periodic_spline`: the 3-point hip spline of eq. (4.12) — slope and curvature
  equal at the start and end — for any number of points.
- :func:`hermite_quintic`: a quintic matching position, velocity and acceleration at both ends.
- :func:`concatenate`: join pieces that meet end to start into one piecewise polynomial.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import BPoly, CubicSpline, PPoly, make_interp_spline

from biped.errors import ValidationError

__all__ = [
    "clamped_spline",
    "concatenate",
    "constant",
    "drifting_periodic_spline",
    "hermite_quintic",
    "hermite_quintic_closed",
    "quintic_clamped_spline",
    "shifted",
    "split",
]


def _knots(t: ArrayLike, y: ArrayLike, minimum: int) -> tuple[np.ndarray, np.ndarray]:
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.ndim != 1 or y.shape[:1] != t.shape or t.size < minimum:
        raise ValidationError(
            "spline knots",
            (t.shape, y.shape),
            f"times (m,) and values (m, ...) with m >= {minimum}",
        )
    if np.any(np.diff(t) <= 0.0):
        raise ValidationError("spline knot times", t.tolist(), "strictly increasing times")
    return t, y


def clamped_spline(t: ArrayLike, y: ArrayLike) -> PPoly:
    """Cubic spline through (t_k, y_k) with zero slope at both ends (eqs. 4.1-4.11).

    Args:
        t: Knot times, strictly increasing, shape (m,).
        y: Values at the knots, shape (m,) or (m, j): j splines on the same times at once.
    """
    t, y = _knots(t, y, 2)
    return PPoly.construct_fast(*_cubic_coefficients(CubicSpline(t, y, bc_type="clamped")))


def _cubic_coefficients(spline: CubicSpline) -> tuple[np.ndarray, np.ndarray]:
    return np.array(spline.c), np.array(spline.x)


def quintic_clamped_spline(t: ArrayLike, y: ArrayLike) -> PPoly:
    """Quintic spline through (t_k, y_k) with zero slope and curvature at both ends.

    Args:
        t: Knot times, strictly increasing, shape (m,).
        y: Values at the knots, shape (m,) or (m, j).
    """
    t, y = _knots(t, y, 2)
    zero = np.zeros(y.shape[1:])
    ends = [(1, zero), (2, zero)]
    fitted = make_interp_spline(t, y, k=5, bc_type=(ends, ends))
    flat = fitted.c.reshape(fitted.c.shape[0], -1)
    columns = [PPoly.from_spline((fitted.t, flat[:, j], 5)) for j in range(flat.shape[1])]
    coefficients = np.stack([column.c for column in columns], axis=-1)
    return PPoly.construct_fast(
        coefficients.reshape(coefficients.shape[:2] + y.shape[1:]), columns[0].x
    )


def drifting_periodic_spline(t: ArrayLike, y: ArrayLike) -> PPoly:
    """Cubic spline whose slope and curvature agree at its first and last knot (eq. 4.12).

    The values need not repeat: the spline is ``v·(t - t_0) + p(t)`` with ``v`` the mean slope
    and ``p`` a periodic cubic spline (scipy's ``bc_type="periodic"``). Adding a line changes
    neither the knot values nor the equality of end slopes and curvatures, and (4.12) has a
    unique solution, so this is the thesis' spline.

    Args:
        t: Knot times, strictly increasing, at least 3.
        y: Values at the knots.
    """
    t, y = _knots(t, y, 3)
    slope = (y[-1] - y[0]) / (t[-1] - t[0])
    periodic = CubicSpline(t, y - slope * (t - t[0]), bc_type="periodic")
    c, x = _cubic_coefficients(periodic)
    c[2] += slope
    c[3] += slope * (x[:-1] - t[0])
    return PPoly.construct_fast(c, x)


def hermite_quintic(t0: float, t1: float, start: Sequence[float], end: Sequence[float]) -> PPoly:
    """Quintic on [t0, t1] with given (position, velocity, acceleration) at each end.

    Args:
        t0: Start time.
        t1: End time, > t0.
        start: (position, velocity, acceleration) at t0.
        end: (position, velocity, acceleration) at t1.
    """
    if not t1 > t0:
        raise ValidationError("blend interval", (t0, t1), "t1 > t0")
    return PPoly.from_bernstein_basis(BPoly.from_derivatives([t0, t1], [list(start), list(end)]))


def hermite_quintic_closed(
    t0: float, t1: float, start: Sequence[float], end: Sequence[float]
) -> PPoly:
    """:func:`hermite_quintic` in closed form: the same quintic, about 60 times faster.

    It agrees with scipy's Bernstein construction to about 1e-13 relative, not to the last
    bit, so the reference robots keep :func:`hermite_quintic` (their recorded outputs were
    made with it); the searches of other robots use this one.

    Args:
        t0: Start time.
        t1: End time, > t0.
        start: (position, velocity, acceleration) at t0.
        end: (position, velocity, acceleration) at t1.
    """
    if not t1 > t0:
        raise ValidationError("blend interval", (t0, t1), "t1 > t0")
    # In s = t - t0: the first three coefficients are the start state; the last three solve
    # the end state's position, velocity and acceleration left over by them (closed form of
    # the 3x3 system).
    h = t1 - t0
    p0, v0, a0 = (float(x) for x in start)
    p1, v1, a1 = (float(x) for x in end)
    c2 = 0.5 * a0
    dp = p1 - (p0 + v0 * h + c2 * h * h)
    dv = v1 - (v0 + 2.0 * c2 * h)
    da = a1 - 2.0 * c2
    c3 = (20.0 * dp - 8.0 * dv * h + da * h * h) / (2.0 * h**3)
    c4 = (-30.0 * dp + 14.0 * dv * h - 2.0 * da * h * h) / (2.0 * h**4)
    c5 = (12.0 * dp - 6.0 * dv * h + da * h * h) / (2.0 * h**5)
    coefficients = np.array([[c5], [c4], [c3], [c2], [v0], [p0]])
    return PPoly.construct_fast(coefficients, np.array([float(t0), float(t1)]))


def constant(t0: float, t1: float, value: float) -> PPoly:
    """The constant ``value`` on [t0, t1].

    Args:
        t0: Start time.
        t1: End time.
        value: The constant.
    """
    return PPoly.construct_fast(np.array([[value]]), np.array([t0, t1]))


def concatenate(pieces: Sequence[PPoly]) -> PPoly:
    """One piecewise polynomial from pieces whose intervals follow each other.

    Raises:
        ValidationError: A piece does not start where the previous one ends.
    """
    degree = max(piece.c.shape[0] for piece in pieces)
    coefficients, breaks = [], [np.asarray(pieces[0].x[:1])]
    for before, after in itertools.pairwise(pieces):
        if not np.isclose(before.x[-1], after.x[0], rtol=0.0, atol=1e-12):
            raise ValidationError(
                "spline pieces", (before.x[-1], after.x[0]), "contiguous intervals"
            )
    for piece in pieces:
        c = piece.c
        coefficients.append(np.vstack([np.zeros((degree - c.shape[0], c.shape[1])), c]))
        breaks.append(piece.x[1:])
    return PPoly.construct_fast(np.hstack(coefficients), np.concatenate(breaks))


def split(poly: PPoly) -> list[PPoly]:
    """The scalar splines of a spline with one trailing dimension, (k, m, j) → j of (k, m)."""
    return [PPoly.construct_fast(poly.c[:, :, j], poly.x) for j in range(poly.c.shape[2])]


def shifted(poly: PPoly, dt_s: float, dy: float = 0.0) -> PPoly:
    """``poly(t - dt_s) + dy``: the same curve later in time and offset in value.

    Args:
        poly: The curve.
        dt_s: Delay in [s].
        dy: Offset added to the values.
    """
    c = poly.c.copy()
    c[-1] += dy
    return PPoly.construct_fast(c, poly.x + dt_s)
