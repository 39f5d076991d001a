"""spatial10 inverse kinematics by solid geometry (seed 001, §4.1, eqs. 4.1-4.29).

Under the thesis' assumptions the trunk stays upright ((4.1): θ4 = -θ2, θ9 = -θ6) and the feet
stay flat ((4.2): θ3 = θ1 + θ5, θ8 = θ7 + θ10), the pelvis does not turn, and each hip sits l3/2
to either side of the pelvis centre. Each leg is then a triangle of its two links and the
hip-ankle line, lying in a plane that contains the world x axis and is rolled about it. Three
angles describe it: the roll φ of that plane, the pitch a of the lower link in the plane and
the knee angle k. They come from the hip-ankle vector ``d = (dx, dy, dz)`` alone:

- single support, the supporting leg (4.3)-(4.11): d is the pelvis centre in the ankle frame
  Σa minus the hip offset;
- the swinging leg (4.12)-(4.15): d is the hip offset minus the ankle in the pelvis frame Σh;
- double support (4.16)-(4.29): each leg as a supporting leg, the left one from Σf.

The three cases are one triangle seen from different origins, so :func:`inverse_kinematics`
solves both legs from world positions whatever the phase. Read of the OCR equations:

- (4.10), (4.13), (4.28): the roll of the leg plane is the angle of OD (B projected onto the
  plane O y z) from the vertical, ``φ = atan2(dy, dz)``. The printed ``arcsin(dy / h)`` divides
  by the full hip-ankle distance instead of |OD| = sqrt(dy² + dz²); it agrees only when
  dx = 0 and would break FK(IK) as soon as the pelvis is ahead of or behind the ankle.
- (4.28) is printed with the sign of (4.10); with (4.1) and the sign that (4.13) explains
  ("the minus sign means counterclockwise") the left ankle roll is θ9 = -θ6 = -φ.
- (4.25) uses ``|y_cf|``; we use the exact ``h1² = r1² + l3 y_cf + l3²/4``, which equals it
  whenever the COM is to the right of the left ankle (y_cf < 0), as in walking.
- (4.6): the thesis holds z_ca = z_cd; here the pelvis height is an input, z_cd by default
  in the gait layer.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import UnreachableError, ValidationError
from biped.robots.spatial10.params import JOINTS, LEFT_LEG, RIGHT_LEG, Leg, Spatial10Params

__all__ = [
    "inverse_kinematics",
    "joint_velocities",
    "support_leg_ik",
    "swing_leg_ik",
]

Array = NDArray[np.float64]

# Below this |sin θ_knee| the knee is taken as straight and joint rates as undefined.
_STRAIGHT_KNEE_SIN = 1e-9


def _times(t_s: ArrayLike) -> Array:
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise ValidationError("t_s", t.shape, "a 1-D array of finite times in [s]")
    return t


def _points(name: str, value: ArrayLike, n: int) -> Array:
    try:
        return np.broadcast_to(np.asarray(value, dtype=float), (n, 3))
    except ValueError:
        raise ValidationError(name, np.shape(value), f"shape (3,) or ({n}, 3)") from None


def _hip_offset_m(params: Spatial10Params, leg: Leg) -> Array:
    """Hip position relative to the pelvis centre in [m]: the right hip B is at -y."""
    side = {"right": -1.0, "left": 1.0}
    if leg not in side:
        raise ValidationError("leg", leg, '"right" or "left"')
    return np.array([0.0, side[leg] * 0.5 * params.l3_m, 0.0])


def _leg_triangle(
    params: Spatial10Params, leg: Leg, hip_from_ankle_m: Array, t_s: Array
) -> tuple[Array, Array, Array]:
    """Roll φ, lower-link pitch a and knee angle k of one leg in [rad], each shape (n,).

    Raises:
        UnreachableError: The hip-ankle distance is outside the leg's reach.
    """
    lower_m, upper_m = params.leg_lengths_m(leg)
    dx, dy, dz = hip_from_ankle_m[:, 0], hip_from_ankle_m[:, 1], hip_from_ankle_m[:, 2]
    h_m = np.sqrt(dx * dx + dy * dy + dz * dz)  # eqs. (4.7), (4.12), (4.20), (4.25)
    longest_m, shortest_m = lower_m + upper_m, abs(lower_m - upper_m)
    too_far, too_near = h_m > longest_m, h_m <= shortest_m
    if too_far.any() or too_near.any():
        first = int(np.argmax(too_far | too_near))
        available_m = longest_m if too_far[first] else shortest_m
        raise UnreachableError(float(t_s[first]), leg, float(h_m[first]), available_m)
    # Cosine's law in triangle O B B1 (hip B, knee B1, ankle O); clipped only against rounding
    # at full stretch, which the check above already allows.
    cos_alpha = np.clip((lower_m**2 + upper_m**2 - h_m**2) / (2 * lower_m * upper_m), -1.0, 1.0)
    knee_rad = np.pi - np.arccos(cos_alpha)  # eqs. (4.8)-(4.9), (4.15), (4.26)-(4.27)
    cos_ankle = np.clip((h_m**2 + lower_m**2 - upper_m**2) / (2 * h_m * lower_m), -1.0, 1.0)
    od_m = np.hypot(dy, dz)  # |OD|: B projected onto the plane O y z
    roll_rad = np.arctan2(dy, dz)  # eq. (4.10) read as angle DOz (see the module notes)
    # eq. (4.11): θ1 = angle DOB + angle BOB1; arcsin(dx / h) as atan2 for accuracy near 90°.
    pitch_rad = np.arctan2(dx, od_m) + np.arccos(cos_ankle)
    return roll_rad, pitch_rad, knee_rad


def _leg_columns(leg: Leg, roll: Array, pitch: Array, knee: Array) -> Array:
    """The five thesis angles (or rates) of one leg from φ, a, k, shape (n, 5)."""
    if leg == "right":
        # θ1 = a, θ2 = φ, θ3 = k, θ4 = -θ2 (4.1), θ5 = θ3 - θ1 (4.2)
        return np.stack([pitch, roll, knee, -roll, knee - pitch], axis=1)
    # θ6 = φ (4.13), θ7 = θ8 - θ10 (4.2), θ8 = k, θ9 = -θ6 (4.1), θ10 = a (4.29)
    return np.stack([roll, knee - pitch, knee, -roll, pitch], axis=1)


def support_leg_ik(
    params: Spatial10Params, leg: Leg, pelvis_from_ankle_m: ArrayLike, t_s: ArrayLike
) -> Array:
    """Joint angles of a supporting leg from the pelvis centre in its ankle frame.

    Eqs. (4.3)-(4.11) for the right leg (frame Σa) and (4.16)-(4.29) for either leg in double
    support (Σa for the right, Σf for the left). The ankle frames have the world's axes.

    Args:
        params: Robot parameters.
        leg: ``"right"`` (θ1…θ5) or ``"left"`` (θ6…θ10).
        pelvis_from_ankle_m: (x_ca, y_ca, z_ca) or (x_cf, y_cf, z_cf) in [m], shape (n, 3).
        t_s: Sample times in [s], shape (n,), for error messages.

    Returns:
        The leg's five angles in [rad], shape (n, 5), in thesis order.

    Raises:
        UnreachableError: The pose needs a longer (or shorter) leg than the robot has.
    """
    t = _times(t_s)
    pelvis = _points("pelvis_from_ankle_m", pelvis_from_ankle_m, t.shape[0])
    hip_from_ankle = pelvis + _hip_offset_m(params, leg)
    return _leg_columns(leg, *_leg_triangle(params, leg, hip_from_ankle, t))


def swing_leg_ik(
    params: Spatial10Params, leg: Leg, ankle_from_pelvis_m: ArrayLike, t_s: ArrayLike
) -> Array:
    """Joint angles of a swinging leg from its ankle in the pelvis frame Σh, eqs. (4.12)-(4.15).

    Args:
        params: Robot parameters.
        leg: ``"left"`` (θ6…θ10, the thesis' case) or ``"right"`` (θ1…θ5).
        ankle_from_pelvis_m: (x_eh, y_eh, z_eh) in [m], shape (n, 3); Σh has the world's axes,
            so a hanging ankle has z_eh < 0.
        t_s: Sample times in [s], shape (n,), for error messages.

    Returns:
        The leg's five angles in [rad], shape (n, 5), in thesis order.

    Raises:
        UnreachableError: The ankle is out of the leg's reach (r' of eq. 4.12 too long).
    """
    t = _times(t_s)
    ankle = _points("ankle_from_pelvis_m", ankle_from_pelvis_m, t.shape[0])
    # Triangle K K1 E of Fig. 4.4 seen from the ankle: d = hip - ankle, |d| = r' (4.12).
    hip_from_ankle = _hip_offset_m(params, leg) - ankle
    return _leg_columns(leg, *_leg_triangle(params, leg, hip_from_ankle, t))


def inverse_kinematics(
    params: Spatial10Params,
    t_s: ArrayLike,
    pelvis_m: ArrayLike,
    r_ankle_m: ArrayLike,
    l_ankle_m: ArrayLike,
) -> Array:
    """The ten joint angles from the pelvis centre and both ankles, in any walking phase.

    The pelvis centre stands for the COM, as in the thesis ((2.22)-(2.23): the control aim is
    to put the pelvis centre on the COM pattern). Feet are flat and the trunk is upright.

    Args:
        params: Robot parameters.
        t_s: Sample times in [s], shape (n,).
        pelvis_m: Pelvis centre C in the world frame in [m], shape (n, 3) or (3,).
        r_ankle_m: Right ankle B2 in [m], shape (n, 3) or (3,).
        l_ankle_m: Left ankle E in [m], shape (n, 3) or (3,).

    Returns:
        Thesis angles θ1…θ10 in [rad], shape (n, 10), order :data:`JOINTS`.

    Raises:
        UnreachableError: A leg cannot reach (time of the first such sample, the hip-ankle
            distance needed and the one available).
    """
    t = _times(t_s)
    n = t.shape[0]
    pelvis = _points("pelvis_m", pelvis_m, n)
    q = np.empty((n, len(JOINTS)))
    q[:, RIGHT_LEG] = support_leg_ik(
        params, "right", pelvis - _points("r_ankle_m", r_ankle_m, n), t
    )
    q[:, LEFT_LEG] = support_leg_ik(params, "left", pelvis - _points("l_ankle_m", l_ankle_m, n), t)
    return q


def _leg_rates(
    params: Spatial10Params,
    leg: Leg,
    roll: Array,
    pitch: Array,
    knee: Array,
    hip_rate_m_s: Array,
    t_s: Array,
) -> Array:
    """Joint rates of one leg from the hip-ankle velocity by the leg Jacobian, shape (n, 5).

    The hip-ankle vector of the triangle is ``d = P x̂ + Q n`` with the leg plane's upward
    direction ``n = (0, sin φ, cos φ)``, ``P = l_lo sin a - l_up sin(k - a)`` and
    ``Q = l_lo cos a + l_up cos(k - a)`` (eqs. 2.7-2.9 with the pelvis offset removed). Its
    Jacobian splits into ``∂d/∂φ = Q m`` with ``m = ∂n/∂φ`` and a 2 × 2 block in (x̂, n) whose
    determinant is ``-l_lo l_up sin k``, inverted in closed form here (compare eqs. 2.10-2.12
    and 2.16-2.18).
    """
    lower_m, upper_m = params.leg_lengths_m(leg)
    sin_k = np.sin(knee)
    straight = np.abs(sin_k) < _STRAIGHT_KNEE_SIN
    if straight.any():
        first = int(np.argmax(straight))
        h_m = float(np.sqrt(lower_m**2 + upper_m**2 + 2 * lower_m * upper_m * np.cos(knee[first])))
        raise UnreachableError(float(t_s[first]), leg, h_m, lower_m + upper_m)
    c_up, s_up = np.cos(knee - pitch), np.sin(knee - pitch)
    p_m = lower_m * np.sin(pitch) - upper_m * s_up
    q_m = lower_m * np.cos(pitch) + upper_m * c_up
    cos_roll, sin_roll = np.cos(roll), np.sin(roll)
    rate_x = hip_rate_m_s[:, 0]
    rate_n = sin_roll * hip_rate_m_s[:, 1] + cos_roll * hip_rate_m_s[:, 2]
    rate_m = cos_roll * hip_rate_m_s[:, 1] - sin_roll * hip_rate_m_s[:, 2]
    roll_rate = rate_m / q_m
    pitch_rate = (s_up * rate_x - c_up * rate_n) / (lower_m * sin_k)
    knee_rate = -(p_m * rate_x + q_m * rate_n) / (lower_m * upper_m * sin_k)
    return _leg_columns(leg, roll_rate, pitch_rate, knee_rate)


def joint_velocities(
    params: Spatial10Params,
    t_s: ArrayLike,
    q_rad: ArrayLike,
    pelvis_velocity_m_s: ArrayLike,
    r_ankle_velocity_m_s: ArrayLike,
    l_ankle_velocity_m_s: ArrayLike,
) -> Array:
    """Joint rates from task-space velocities by the analytic leg Jacobians.

    Args:
        params: Robot parameters.
        t_s: Sample times in [s], shape (n,), for error messages.
        q_rad: Angles from :func:`inverse_kinematics` in [rad], shape (n, 10).
        pelvis_velocity_m_s: Pelvis centre velocity in [m/s], shape (n, 3) or (3,).
        r_ankle_velocity_m_s: Right ankle velocity in [m/s], shape (n, 3) or (3,).
        l_ankle_velocity_m_s: Left ankle velocity in [m/s], shape (n, 3) or (3,).

    Returns:
        Rates of θ1…θ10 in [rad/s], shape (n, 10).

    Raises:
        ValidationError: Shapes do not match.
        UnreachableError: A knee is straight (the Jacobian is singular there).
    """
    t = _times(t_s)
    n = t.shape[0]
    q = np.asarray(q_rad, dtype=float)
    if q.shape != (n, len(JOINTS)):
        raise ValidationError("q_rad", q.shape, f"shape ({n}, {len(JOINTS)})")
    pelvis_velocity = _points("pelvis_velocity_m_s", pelvis_velocity_m_s, n)
    dq = np.empty_like(q)
    # The pelvis does not turn, so each hip moves with the pelvis centre.
    r_rate = pelvis_velocity - _points("r_ankle_velocity_m_s", r_ankle_velocity_m_s, n)
    l_rate = pelvis_velocity - _points("l_ankle_velocity_m_s", l_ankle_velocity_m_s, n)
    dq[:, RIGHT_LEG] = _leg_rates(params, "right", q[:, 1], q[:, 0], q[:, 2], r_rate, t)
    dq[:, LEFT_LEG] = _leg_rates(params, "left", q[:, 5], q[:, 9], q[:, 7], l_rate, t)
    return dq
