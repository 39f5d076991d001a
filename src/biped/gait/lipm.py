"""The 3D linear inverted pendulum and its ZMP (seed 001, §2.2, eqs. 2.24-2.45; §3.3, 3.1-3.9).

A point mass m at the centre of mass (COM) ``(x, y, z)`` rides on the constraint plane
``z = k_x x + k_y y + z_c`` (2.38) above the support point, driven by the ankle torques τ_x and
τ_y. Substituting the plane into (2.34)-(2.35) gives (2.40)-(2.41)::

    ÿ = (g/z_c) y - (k_x/z_c)(x ÿ - ẍ y) - τ_x / (m z_c)
    ẍ = (g/z_c) x + (k_y/z_c)(x ÿ - ẍ y) + τ_y / (m z_c)

which are linear in (ẍ, ÿ): :func:`sloped_plane_acceleration` solves the 2×2 system. With no
torque the slope terms cancel and each axis follows ẍ = (g/z_c) x whatever the slope
(:func:`lipm_free_motion`, cosh/sinh). On a horizontal plane (k_x = k_y = 0) the ZMP is
(2.44)-(2.45)::

    x_zmp = x - (z_c/g) ẍ,    y_zmp = y - (z_c/g) ÿ,

and with the jerk u = d³x/dt³ as input each axis is the system (3.1)-(3.2) with state
``[c, ċ, c̈]`` and output the ZMP (:class:`ZmpModel`), discretised exactly with a zero-order
hold (3.5)-(3.9).

g is a parameter: 9.81 m/s² by default; the thesis' §3.5 uses g = 10 m/s² (Table 3.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError

__all__ = [
    "STANDARD_GRAVITY",
    "ConstraintPlane",
    "ZmpModel",
    "lipm_free_motion",
    "sloped_plane_acceleration",
    "zmp_from_com",
]

Array = NDArray[np.float64]

STANDARD_GRAVITY = 9.81
"""Default gravitational acceleration in [m/s²] (the thesis' §3.5 uses 10)."""


def _check_height(z_c_m: float) -> None:
    if not np.isfinite(z_c_m) or z_c_m <= 0.0:
        raise ValidationError("z_c", z_c_m, "a COM height > 0 m above the ground")


def _check_gravity(g: float) -> None:
    if not np.isfinite(g) or g <= 0.0:
        raise ValidationError("g", g, "a gravitational acceleration > 0 m/s²")


@dataclass(frozen=True)
class ConstraintPlane:
    """The plane the COM moves on, z = k_x x + k_y y + z_c (2.38).

    Attributes:
        z_c_m: Height z_c of the plane above the support point at x = y = 0 in [m], > 0.
        k_x: Slope dz/dx of the plane [m/m].
        k_y: Slope dz/dy of the plane [m/m].
        g: Gravitational acceleration in [m/s²], > 0.
    """

    z_c_m: float
    k_x: float = 0.0
    k_y: float = 0.0
    g: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        _check_height(self.z_c_m)
        _check_gravity(self.g)
        for name in ("k_x", "k_y"):
            if not np.isfinite(getattr(self, name)):
                raise ValidationError(name, getattr(self, name), "a finite slope")

    def height(self, x_m: ArrayLike, y_m: ArrayLike) -> Array:
        """COM height z on the plane (2.38) in [m].

        Args:
            x_m: COM x in [m].
            y_m: COM y in [m].
        """
        z: Array = self.k_x * np.asarray(x_m, float) + self.k_y * np.asarray(y_m, float)
        return z + self.z_c_m

    def vertical_acceleration(self, ddx: ArrayLike, ddy: ArrayLike) -> Array:
        """z̈ on the plane (2.39) in [m/s²].

        Args:
            ddx: ẍ in [m/s²].
            ddy: ÿ in [m/s²].
        """
        ddz: Array = self.k_x * np.asarray(ddx, float) + self.k_y * np.asarray(ddy, float)
        return ddz

    @property
    def time_constant_s(self) -> float:
        """T_c = sqrt(z_c / g) in [s], the pendulum's time constant."""
        return float(np.sqrt(self.z_c_m / self.g))


def sloped_plane_acceleration(
    plane: ConstraintPlane,
    x_m: ArrayLike,
    y_m: ArrayLike,
    tau_x_nm: ArrayLike = 0.0,
    tau_y_nm: ArrayLike = 0.0,
    mass_kg: float = 1.0,
) -> tuple[Array, Array]:
    """Horizontal COM accelerations (ẍ, ÿ) on a constraint plane, eqs. (2.40)-(2.41).

    Written as ``M [ẍ, ÿ] = rhs`` with ``M = [[z_c + k_y y, -k_y x], [-k_x y, z_c + k_x x]]``
    and ``rhs = [g x + τ_y/m, g y - τ_x/m]``; det M = z_c · z, so the system is regular while
    the COM is above the ground (z > 0). Vectorised over any broadcastable shapes.

    Args:
        plane: The constraint plane.
        x_m: COM x in [m] relative to the support point.
        y_m: COM y in [m] relative to the support point.
        tau_x_nm: Torque about the x axis in [N·m] (τ_x of 2.34).
        tau_y_nm: Torque about the y axis in [N·m] (τ_y of 2.35).
        mass_kg: Total mass m in [kg], > 0.

    Returns:
        ẍ and ÿ in [m/s²].
    """
    if not np.isfinite(mass_kg) or mass_kg <= 0.0:
        raise ValidationError("mass_kg", mass_kg, "a mass > 0 kg")
    x, y, tx, ty = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (x_m, y_m, tau_x_nm, tau_y_nm))
    )
    z = plane.height(x, y)
    if np.any(z <= 0.0):
        raise ValidationError("z", float(np.min(z)), "a COM above the ground (z > 0 m)")
    zc, kx, ky, g = plane.z_c_m, plane.k_x, plane.k_y, plane.g
    rhs_x = g * x + ty / mass_kg
    rhs_y = g * y - tx / mass_kg
    det = zc * z
    # Cramer's rule on the 2×2 system of (2.40)-(2.41).
    ddx = ((zc + kx * x) * rhs_x + ky * x * rhs_y) / det
    ddy = ((zc + ky * y) * rhs_y + kx * y * rhs_x) / det
    return ddx, ddy


def lipm_free_motion(
    t_s: ArrayLike,
    c0_m: ArrayLike,
    v0_m_s: ArrayLike,
    z_c_m: float,
    g: float = STANDARD_GRAVITY,
    zmp_m: ArrayLike = 0.0,
) -> tuple[Array, Array, Array]:
    """Closed-form LIPM motion about a fixed ZMP: c̈ = (g/z_c)(c - p), eqs. (2.42)-(2.44).

    ``c(t) = p + (c0 - p) cosh(t/T_c) + T_c v0 sinh(t/T_c)`` with ``T_c = sqrt(z_c/g)``.

    Args:
        t_s: Times in [s], shape (n,).
        c0_m: Initial COM position(s) in [m], shape () or (k,).
        v0_m_s: Initial COM velocity(ies) in [m/s], like ``c0_m``.
        z_c_m: COM height in [m], > 0.
        g: Gravitational acceleration in [m/s²].
        zmp_m: The fixed ZMP p in [m], like ``c0_m``.

    Returns:
        Position [m], velocity [m/s] and acceleration [m/s²], each shape (n,) + shape of c0.
    """
    _check_height(z_c_m)
    _check_gravity(g)
    t = np.asarray(t_s, dtype=float)
    c0, v0, p = (np.asarray(v, dtype=float) for v in (c0_m, v0_m_s, zmp_m))
    tc = np.sqrt(z_c_m / g)
    tau = (t / tc).reshape(t.shape + (1,) * c0.ndim)
    ch, sh = np.cosh(tau), np.sinh(tau)
    position = p + (c0 - p) * ch + tc * v0 * sh
    velocity = (c0 - p) * sh / tc + v0 * ch
    acceleration = (position - p) / tc**2
    return position, velocity, acceleration


def zmp_from_com(
    com_m: ArrayLike, com_acc_m_s2: ArrayLike, z_c_m: float, g: float = STANDARD_GRAVITY
) -> Array:
    """ZMP on the floor of a COM on a horizontal plane, eqs. (2.44)-(2.45).

    Args:
        com_m: COM position(s) in [m], any shape (e.g. (n, 2) for x and y).
        com_acc_m_s2: COM acceleration(s) in [m/s²], same shape.
        z_c_m: COM height in [m], > 0.
        g: Gravitational acceleration in [m/s²].

    Returns:
        ZMP position(s) in [m], same shape.
    """
    _check_height(z_c_m)
    _check_gravity(g)
    result: Array = np.asarray(com_m, float) - (z_c_m / g) * np.asarray(com_acc_m_s2, float)
    return result


@dataclass(frozen=True)
class ZmpModel:
    """One axis of the ZMP system with jerk input, eqs. (3.1)-(3.2).

    State ``[c, ċ, c̈]`` (COM position [m], velocity [m/s], acceleration [m/s²]), input the
    jerk u = d³c/dt³ [m/s³], output the ZMP ``c - (z_c/g) c̈`` [m] (2.44).

    Attributes:
        z_c_m: COM height in [m], > 0.
        g: Gravitational acceleration in [m/s²], > 0.
    """

    z_c_m: float
    g: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        _check_height(self.z_c_m)
        _check_gravity(self.g)

    def continuous(self) -> tuple[Array, Array, Array]:
        """(A, B, C) of (3.1)-(3.2): A (3, 3), B (3,), C (3,)."""
        a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
        b = np.array([0.0, 0.0, 1.0])
        return a, b, self.output_row()

    def output_row(self) -> Array:
        """C = [1, 0, -z_c/g] (3.1)."""
        return np.array([1.0, 0.0, -self.z_c_m / self.g])

    def discrete(self, dt_s: float) -> tuple[Array, Array, Array]:
        """Exact zero-order-hold discretisation (3.5)-(3.9): Φ(T) (3, 3), θ(T) (3,), C (3,).

        Args:
            dt_s: Sample period T in [s], > 0.
        """
        if not np.isfinite(dt_s) or dt_s <= 0.0:
            raise ValidationError("dt_s", dt_s, "a sample period T > 0 s")
        t = dt_s
        # eq. (3.7): A is nilpotent (A³ = 0), so the series for e^(AT) stops at A²T²/2.
        phi = np.array([[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]])
        # eq. (3.9): θ(T) = ∫₀ᵀ Φ(T - τ) B dτ.
        theta = np.array([t**3 / 6.0, t * t / 2.0, t])
        return phi, theta, self.output_row()
