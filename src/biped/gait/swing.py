"""Swing-foot (ankle) trajectories between lift-off and touchdown, vectorised over a time grid.

Seed 001 moves the swinging ankle along an arc of radius 0.1 m, eqs. (4.30)-(4.31)::

    x_aa² + z_aa² = 0.01,  y_aa = l3,  -0.1 <= x_aa <= 0.1

in the frame of the supporting ankle (Σa for the left leg, Σf for the right): a half circle
over the supporting ankle, from 0.1 m behind it to 0.1 m ahead. Here that arc is generalised
to any lift-off point p0 and touchdown point p1: a half ellipse in the vertical plane through
them, centred midway, whose horizontal semi-axis is half the travel and whose height defaults
to the same (the thesis' circle). The thesis gives the path, not its timing; the profiles are:

- :attr:`SwingProfile.ARC`: the arc at a uniform angular rate. The thesis' choice of path;
  it lifts off and touches down with a vertical velocity of π · height / duration.
- :attr:`SwingProfile.ARC_QUINTIC`: the same arc, its angle timed by the quintic
  ``s(τ) = 10τ³ - 15τ⁴ + 6τ⁵``: zero velocity and zero acceleration at lift-off and touchdown.
- :attr:`SwingProfile.QUINTIC`: each coordinate moves from p0 to p1 by ``s(τ)`` and the height
  adds the bump ``64 τ³ (1 - τ)³`` (peak 1 at mid-swing): zero velocity and acceleration at
  both ends, with a flatter, faster-rising path than the arc.

Before lift-off the foot rests at p0, after touchdown at p1 (zero velocity and acceleration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.polynomial import Polynomial
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError

__all__ = ["SwingProfile", "SwingTrajectory", "swing_trajectory"]

Array = NDArray[np.float64]

# Time laws on τ in [0, 1] with zero first and second derivatives at both ends.
_QUINTIC = Polynomial([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
_BUMP = 64.0 * Polynomial([0.0, 1.0]) ** 3 * Polynomial([1.0, -1.0]) ** 3


class SwingProfile(StrEnum):
    """How the swinging ankle moves from lift-off to touchdown (see the module notes)."""

    ARC = "arc"
    ARC_QUINTIC = "arc_quintic"
    QUINTIC = "quintic"


@dataclass(frozen=True)
class SwingTrajectory:
    """A swing-ankle trajectory sampled on a time grid.

    Attributes:
        t_s: Sample times in [s], shape (n,).
        position_m: Ankle position in [m], shape (n, 3).
        velocity_m_s: Ankle velocity in [m/s], shape (n, 3).
        acceleration_m_s2: Ankle acceleration in [m/s²], shape (n, 3).
    """

    t_s: Array
    position_m: Array
    velocity_m_s: Array
    acceleration_m_s2: Array

    def __post_init__(self) -> None:
        n = self.t_s.shape[0]
        if self.t_s.shape != (n,):
            raise ValidationError("t_s", self.t_s.shape, "shape (n,)")
        for name in ("position_m", "velocity_m_s", "acceleration_m_s2"):
            shape = getattr(self, name).shape
            if shape != (n, 3):
                raise ValidationError(name, shape, f"shape ({n}, 3)")

    def __len__(self) -> int:
        return int(self.t_s.shape[0])


def _point(name: str, value: ArrayLike) -> Array:
    point = np.asarray(value, dtype=float)
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise ValidationError(name, value, "a finite point (x, y, z) in [m]")
    return point


def swing_trajectory(
    t_s: ArrayLike,
    start_m: ArrayLike,
    end_m: ArrayLike,
    lift_off_s: float,
    touchdown_s: float,
    profile: SwingProfile | str = SwingProfile.ARC,
    height_m: float | None = None,
) -> SwingTrajectory:
    """Swing-ankle position, velocity and acceleration on a time grid.

    Args:
        t_s: Sample times in [s], shape (n,); any samples, inside the swing or not.
        start_m: Ankle at lift-off p0 in [m], shape (3,).
        end_m: Ankle at touchdown p1 in [m], shape (3,).
        lift_off_s: Lift-off time in [s].
        touchdown_s: Touchdown time in [s], after ``lift_off_s``.
        profile: A :class:`SwingProfile` or its name.
        height_m: Height of the path above the chord p0-p1 at mid-swing in [m]; ``None``
            gives half the horizontal travel, the radius of eq. (4.30) (0.1 m for the
            thesis' 0.2 m swing).

    Returns:
        The trajectory, shape (n, 3) for each quantity.

    Raises:
        ValidationError: A time, point, height or profile is invalid.
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise ValidationError("t_s", np.shape(t_s), "a 1-D array of finite times in [s]")
    start, end = _point("start_m", start_m), _point("end_m", end_m)
    if not (math.isfinite(lift_off_s) and math.isfinite(touchdown_s)):
        raise ValidationError("lift_off_s, touchdown_s", (lift_off_s, touchdown_s), "finite")
    if not touchdown_s > lift_off_s:
        raise ValidationError("touchdown_s", touchdown_s, f"> lift_off_s = {lift_off_s} s")
    try:
        shape = SwingProfile(profile)
    except ValueError:
        raise ValidationError(
            "profile", profile, f"one of {[p.value for p in SwingProfile]}"
        ) from None
    chord = end - start
    if height_m is None:
        height_m = 0.5 * math.hypot(chord[0], chord[1])  # eq. (4.30): radius = half the step
    if not (math.isfinite(height_m) and height_m >= 0.0):
        raise ValidationError("height_m", height_m, "a finite height >= 0 m")

    duration_s = touchdown_s - lift_off_s
    inside = (t >= lift_off_s) & (t <= touchdown_s)
    tau = np.clip((t - lift_off_s) / duration_s, 0.0, 1.0)
    up = np.array([0.0, 0.0, height_m])
    if shape is SwingProfile.QUINTIC:
        s, ds, dds = _QUINTIC(tau), _QUINTIC.deriv(1)(tau), _QUINTIC.deriv(2)(tau)
        b, db, ddb = _BUMP(tau), _BUMP.deriv(1)(tau), _BUMP.deriv(2)(tau)
        position = start + np.outer(s, chord) + np.outer(b, up)
        velocity = (np.outer(ds, chord) + np.outer(db, up)) / duration_s
        acceleration = (np.outer(dds, chord) + np.outer(ddb, up)) / duration_s**2
    else:
        # Arc angle ψ from 0 (lift-off) to π (touchdown) and its rates per unit τ.
        if shape is SwingProfile.ARC:
            psi, dpsi, ddpsi = np.pi * tau, np.full_like(tau, np.pi), np.zeros_like(tau)
        else:
            psi = np.pi * _QUINTIC(tau)
            dpsi, ddpsi = np.pi * _QUINTIC.deriv(1)(tau), np.pi * _QUINTIC.deriv(2)(tau)
        # eq. (4.30) for p0 = (-0.1, l3, 0), p1 = (0.1, l3, 0), height 0.1:
        # x = -0.1 cos ψ, z = 0.1 sin ψ; in general p = p0 + chord (1 - cos ψ)/2 + up sin ψ.
        dp = np.outer(0.5 * np.sin(psi), chord) + np.outer(np.cos(psi), up)
        ddp = np.outer(0.5 * np.cos(psi), chord) - np.outer(np.sin(psi), up)
        position = start + np.outer(0.5 * (1.0 - np.cos(psi)), chord) + np.outer(np.sin(psi), up)
        velocity = dp * dpsi[:, None] / duration_s
        acceleration = (ddp * dpsi[:, None] ** 2 + dp * ddpsi[:, None]) / duration_s**2
    velocity[~inside] = 0.0
    acceleration[~inside] = 0.0
    return SwingTrajectory(
        t_s=t, position_m=position, velocity_m_s=velocity, acceleration_m_s2=acceleration
    )
