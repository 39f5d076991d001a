"""Joint PID controllers: planar6's PD/PID on the duty cycle and spatial10's discrete PID.

planar6 (seed 000, eq. 5.4)
---------------------------
Each joint's duty is ``u = u0 + K_p e + K_d ė + K_i ∫e`` with u0 = 50 % (0 V) and
``e = θ_desired - α_actual``, ``ė`` the desired minus the measured joint speed, saturated to
[0, 100 %]. The gains of chapter 6 are stored in ``planar6.toml`` in % per radian (the
file says why, above its gain sets) and used here as duty fractions per radian. The
measured speed is the backward difference of the encoder angle, as a PC program that
receives only counts must compute it.
Beyond the thesis, switchable:

- anti-windup by conditional integration: the integral stops growing while the duty is
  saturated in the direction the error pushes;
- a first-order filter of time constant T_f on the measured speed.

spatial10 (seed 001, eq. 5.14)
------------------------------
The discrete PID with forward-rectangular integration::

    V(z) / E(z) = [(k_p T + k_d + k_i T²) z² - (k_p T + 2 k_d) z + k_d] / (T z (z - 1))

i.e. ``V(k) = V(k-1) + [(k_p T + k_d + k_i T²) e(k) - (k_p T + 2 k_d) e(k-1) + k_d e(k-2)] / T``,
which is ``k_p e + k_i T Σ_{j<=k} e(j) + k_d (e(k) - e(k-1)) / T``. The bounded variant clips
the output to ±V_max after the controller, as a saturation block after the PID would; its
internal sum keeps the unclipped value (no anti-windup) unless ``anti_windup`` is set.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.params import ParameterSet, Quantity

__all__ = [
    "GAIN_SETS",
    "DiscretePID",
    "DutyPID",
    "DutyPIDGains",
    "load_gain_set",
    "pid_from_section",
]

Array = NDArray[np.float64]

GAIN_SETS: tuple[str, ...] = ("pd_startup", "pd_I", "pd_II", "pid_I", "pid_II")
"""Gain sets of seed 000, chapter 6 (the start-up PID gains are lost from the text)."""


def _gain_array(name: str, values: ArrayLike, joints: int) -> Array:
    arr = np.broadcast_to(np.asarray(values, dtype=float), (joints,)).copy()
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0):
        raise ValidationError(name, arr.tolist(), "finite gains >= 0")
    return arr


@dataclass(frozen=True)
class DutyPIDGains:
    """Per-joint gains of eq. (5.4) in SI: duty fraction per radian.

    Attributes:
        kp: Proportional gains in [1/rad], shape (k,).
        kd: Derivative gains in [s/rad], shape (k,).
        ki: Integral gains in [1/(rad·s)], shape (k,).
        name: Name of the set.
    """

    kp: Array
    kd: Array
    ki: Array
    name: str = "custom"

    def __post_init__(self) -> None:
        k = self.kp.shape[0]
        for field_name in ("kp", "kd", "ki"):
            _gain_array(field_name, getattr(self, field_name), k)
            if getattr(self, field_name).shape != (k,):
                raise ValidationError(field_name, getattr(self, field_name).shape, f"shape ({k},)")


def load_gain_set(name: str, params: ParameterSet) -> DutyPIDGains:
    """A chapter-6 gain set of seed 000, joint order of :data:`biped.robots.planar6.JOINTS`.

    Args:
        name: One of :data:`GAIN_SETS`.
        params: planar6's parameters, whose ``[gains_<name>]`` section holds the set.

    Raises:
        ValidationError: An unknown set.
    """
    if name not in GAIN_SETS:
        raise ValidationError("gain set", name, f"one of {list(GAIN_SETS)}")
    section = params.section(f"gains_{name}")

    def gains(prefix: str) -> Array:
        return np.array(
            [
                section[f"{prefix}{i}"].value if f"{prefix}{i}" in section else 0.0
                for i in range(1, 7)
            ]
        )

    return DutyPIDGains(gains("kp"), gains("kd"), gains("ki"), name)


class DutyPID:
    """planar6's per-joint PD/PID on the duty cycle (5.4), vectorised over k joints.

    Args:
        gains: The gains.
        dt_s: Control period in [s] (seed 000: 10 ms, 100 Hz).
        u0: Duty at zero error (seed 000: 0.5).
        anti_windup: Stop integrating while saturated in the error's direction.
        derivative_filter_s: Time constant of the measured-speed filter in [s]; None or 0
            for the plain backward difference.
    """

    def __init__(
        self,
        gains: DutyPIDGains,
        dt_s: float = 0.01,
        u0: float = 0.5,
        anti_windup: bool = False,
        derivative_filter_s: float | None = None,
    ) -> None:
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValidationError("dt_s", dt_s, "a control period > 0 s")
        if not 0.0 <= u0 <= 1.0:
            raise ValidationError("u0", u0, "a duty in [0, 1]")
        if derivative_filter_s is not None and not derivative_filter_s >= 0.0:
            raise ValidationError("derivative_filter_s", derivative_filter_s, "a time >= 0 s")
        self.gains = gains
        self.dt_s = float(dt_s)
        self.u0 = float(u0)
        self.anti_windup = anti_windup
        tau = derivative_filter_s or 0.0
        # Backward-Euler first-order filter: v_f(k) = a v_f(k-1) + (1 - a) v(k).
        self._alpha = tau / (tau + self.dt_s)
        k = gains.kp.shape[0]
        self._integral = np.zeros(k)
        self._previous: Array | None = None
        self._speed = np.zeros(k)

    def reset(self) -> None:
        """Forget the integral and the previous measurement."""
        self._integral[:] = 0.0
        self._previous = None
        self._speed[:] = 0.0

    def step(self, q_ref: ArrayLike, dq_ref: ArrayLike, q_measured: ArrayLike) -> Array:
        """Duty of each joint for one control period.

        Args:
            q_ref: Desired joint angles in [rad], shape (k,).
            dq_ref: Desired joint speeds in [rad/s], shape (k,).
            q_measured: Measured joint angles in [rad], shape (k,).

        Returns:
            Duty cycles as fractions in [0, 1], shape (k,).
        """
        q = np.asarray(q_measured, dtype=float)
        raw = np.zeros_like(q) if self._previous is None else (q - self._previous) / self.dt_s
        self._previous = q.copy()
        self._speed = self._alpha * self._speed + (1.0 - self._alpha) * raw
        error = np.asarray(q_ref, dtype=float) - q
        g = self.gains
        # eq. (5.4), seed 000: rectangular integration of the error.
        candidate = self._integral + error * self.dt_s
        unsaturated = (
            self.u0
            + g.kp * error
            + g.kd * (np.asarray(dq_ref, dtype=float) - self._speed)
            + g.ki * candidate
        )
        if self.anti_windup:
            pushing_out = ((unsaturated > 1.0) & (error > 0.0)) | (
                (unsaturated < 0.0) & (error < 0.0)
            )
            self._integral = np.where(pushing_out, self._integral, candidate)
            unsaturated = unsaturated - g.ki * (candidate - self._integral)
        else:
            self._integral = candidate
        result: Array = np.clip(unsaturated, 0.0, 1.0)
        return result


@dataclass(frozen=True)
class DiscretePID:
    """The discrete PID (5.14) of seed 001 on the joint angle error, output in [V].

    Attributes:
        kp: Proportional gain in [V/rad], >= 0.
        ki: Integral gain in [V/(rad·s)], >= 0.
        kd: Derivative gain in [V·s/rad], >= 0.
        dt_s: Sampling time T in [s], > 0.
        voltage_bound_v: Output bound ±V_max in [V]; None for the unbounded controller.
        anti_windup: Keep the clipped voltage as V(k-1) (only with a bound).
    """

    kp: float
    ki: float
    kd: float
    dt_s: float
    voltage_bound_v: float | None = None
    anti_windup: bool = False

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValidationError(name, value, "a finite gain >= 0")
        if not (math.isfinite(self.dt_s) and self.dt_s > 0.0):
            raise ValidationError("dt_s", self.dt_s, "a sampling time > 0 s")
        if self.voltage_bound_v is not None and not self.voltage_bound_v > 0.0:
            raise ValidationError("voltage_bound_v", self.voltage_bound_v, "a bound > 0 V")

    @property
    def coefficients(self) -> tuple[float, float, float]:
        """(b0, b1, b2) of ``T ΔV(k) = b0 e(k) + b1 e(k-1) + b2 e(k-2)`` from (5.14)."""
        t = self.dt_s
        return (
            self.kp * t + self.kd + self.ki * t * t,
            -(self.kp * t + 2.0 * self.kd),
            self.kd,
        )

    def state_space(self) -> tuple[Array, Array, Array, float]:
        """The unbounded controller as a discrete LTI system from e to V.

        State ``[V(k-1), e(k-1), e(k-2)]``.

        Returns:
            ``A`` (3, 3), ``B`` (3,), ``C`` (3,) and ``D``.
        """
        b0, b1, b2 = (c / self.dt_s for c in self.coefficients)
        c = np.array([1.0, b1, b2])
        a = np.array([c, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        b = np.array([b0, 1.0, 0.0])
        return a, b, c, b0

    def controller(self, joints: int = 1) -> DiscretePIDController:
        """A stepping instance for k joints.

        Args:
            joints: Number of joints k.
        """
        return DiscretePIDController(self, joints)


class DiscretePIDController:
    """Runs a :class:`DiscretePID` sample by sample on k joints.

    Args:
        pid: The controller.
        joints: Number of joints k.
    """

    def __init__(self, pid: DiscretePID, joints: int = 1) -> None:
        self.pid = pid
        self._state = np.zeros((joints, 3))  # V(k-1), e(k-1), e(k-2)

    def reset(self) -> None:
        """Start from rest: V(-1) = e(-1) = e(-2) = 0."""
        self._state[:] = 0.0

    def step(self, reference: ArrayLike, measured: ArrayLike) -> Array:
        """V(k) from r(k) and y(k).

        Args:
            reference: r(k) in [rad], shape (k,).
            measured: y(k) in [rad], shape (k,).

        Returns:
            Voltages in [V], shape (k,), clipped to the bound if there is one.
        """
        error = np.asarray(reference, dtype=float) - np.asarray(measured, dtype=float)
        b0, b1, b2 = self.pid.coefficients
        s = self._state
        voltage = s[:, 0] + (b0 * error + b1 * s[:, 1] + b2 * s[:, 2]) / self.pid.dt_s
        bound = self.pid.voltage_bound_v
        out: Array = voltage if bound is None else np.clip(voltage, -bound, bound)
        s[:, 2] = s[:, 1]
        s[:, 1] = error
        s[:, 0] = out if self.pid.anti_windup else voltage
        return out


def pid_from_section(section: Mapping[str, Quantity], dt_s: float, bounded: bool) -> DiscretePID:
    """A voltage PID from a parameter file's section (spatial10: seed 001, section 5.1.5).

    Args:
        section: The section (``kp``, ``ki``, ``kd``, ``voltage_bound``).
        dt_s: Sampling time T in [s].
        bounded: Clip the output to ``voltage_bound`` (the bounded case of Figs. 5.14-5.16).
    """
    return DiscretePID(
        kp=section["kp"].value,
        ki=section["ki"].value,
        kd=section["kd"].value,
        dt_s=dt_s,
        voltage_bound_v=section["voltage_bound"].value if bounded else None,
    )
