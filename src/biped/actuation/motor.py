"""Armature-controlled DC motor with a gearhead (seed 001, eqs. 5.1-5.7).

Physics
-------
The armature circuit and the rotor (seed 001, eqs. 5.1-5.4, with K = K_t = K_e in SI)::

    L di/dt + R i = V - K ω                    (5.4)
    J dω/dt + b ω = K i - τ_c sign(ω) + τ_ext  (5.3, with friction and a load torque)

A gearhead of ratio N (motor turns per joint turn) and efficiency η sits between rotor and
joint. Seen from the joint, ω = N ω_joint, the motor torque reaches the joint as ``η N K i``
and the rotor inertia and viscous friction are reflected by N²::

    J_eq dω_j/dt = η N K i - N² b ω_j - N τ_c sign(ω_j) + τ_load,  J_eq = N² (J + J_g) + J_load
    L di/dt      = V - R i - K N ω_j

State choice
------------
The physical model uses the state ``x = (θ_joint, ω_joint, i)`` in [rad, rad/s, A]: the
current is the quantity the H-bridge limits and the load torque enters the speed equation
directly. Seed 001 writes the unloaded motor (5.5)-(5.6) in the phase-variable state
``(θ, θ̇, θ̈)``; :meth:`GearMotor.thesis_state_space` gives that realisation, which is a
similarity transform of ours (θ̈ = (η N K i - N² b ω) / J_eq without load), and is what the
observer and the LQ servo of the single-joint study use, as the thesis does.

Efficiency is applied to the motor torque in both directions, which keeps the model linear
(a back-driven gearhead is usually less efficient; the joint-level plant does not model it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.params import Quantity

__all__ = [
    "DCMotor",
    "GearMotor",
    "Gearhead",
    "discretize",
    "gear_motor_from_section",
]

Array = NDArray[np.float64]


def _positive(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValidationError(name, value, f"a finite value > 0 {unit}")


def _non_negative(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value >= 0.0):
        raise ValidationError(name, value, f"a finite value >= 0 {unit}")


@dataclass(frozen=True)
class DCMotor:
    """Constants of a permanent-magnet DC motor, at its shaft (seed 001, Table 5.1 layout).

    Attributes:
        resistance_ohm: Armature resistance R in [Ω], > 0.
        inductance_h: Armature inductance L in [H], > 0.
        torque_constant_nm_a: K = K_t = K_e in [N·m/A] (equal to the back-EMF constant in
            [V·s/rad] in SI), > 0.
        rotor_inertia_kgm2: Rotor inertia J in [kg·m²], > 0.
        viscous_friction_nms: Viscous friction b in [N·m·s/rad], >= 0.
        coulomb_friction_nm: Coulomb friction torque τ_c in [N·m], >= 0.
        rated_voltage_v: Rated voltage in [V], > 0.
        sources: Where each value came from.
    """

    resistance_ohm: float
    inductance_h: float
    torque_constant_nm_a: float
    rotor_inertia_kgm2: float
    viscous_friction_nms: float = 0.0
    coulomb_friction_nm: float = 0.0
    rated_voltage_v: float = 12.0
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        _positive("resistance_ohm (R)", self.resistance_ohm, "ohm")
        _positive("inductance_h (L)", self.inductance_h, "H")
        _positive("torque_constant_nm_a (K)", self.torque_constant_nm_a, "N·m/A")
        _positive("rotor_inertia_kgm2 (J)", self.rotor_inertia_kgm2, "kg·m²")
        _non_negative("viscous_friction_nms (b)", self.viscous_friction_nms, "N·m·s/rad")
        _non_negative("coulomb_friction_nm", self.coulomb_friction_nm, "N·m")
        _positive("rated_voltage_v", self.rated_voltage_v, "V")

    @property
    def back_emf_constant_v_s(self) -> float:
        """K_e in [V·s/rad]; equal to K_t in SI (text after eq. 5.2)."""
        return self.torque_constant_nm_a

    def steady_state_speed(self, voltage_v: float) -> float:
        """No-load speed at a constant voltage, ``K V / (R b + K²)`` in [rad/s] (5.5 at rest)."""
        k = self.torque_constant_nm_a
        return k * voltage_v / (self.resistance_ohm * self.viscous_friction_nms + k * k)


@dataclass(frozen=True)
class Gearhead:
    """A reduction gearhead between the rotor and the joint.

    Attributes:
        ratio: Motor turns per joint turn N, > 0.
        efficiency: Torque efficiency η in (0, 1].
        inertia_kgm2: Gearhead inertia at the motor shaft in [kg·m²], >= 0.
    """

    ratio: float = 1.0
    efficiency: float = 1.0
    inertia_kgm2: float = 0.0

    def __post_init__(self) -> None:
        _positive("gear ratio", self.ratio, "(motor turns per joint turn)")
        if not (math.isfinite(self.efficiency) and 0.0 < self.efficiency <= 1.0):
            raise ValidationError("gear efficiency", self.efficiency, "a value in (0, 1]")
        _non_negative("gear inertia_kgm2", self.inertia_kgm2, "kg·m²")


@dataclass(frozen=True)
class GearMotor:
    """A DC motor behind a gearhead, modelled at the joint (states θ_joint, ω_joint, i).

    Attributes:
        motor: The motor.
        gear: The gearhead (ratio 1, efficiency 1 for a direct drive).
        name: Label for tables and errors.
    """

    motor: DCMotor
    gear: Gearhead = field(default_factory=Gearhead)
    name: str = "motor"

    @property
    def reflected_inertia_kgm2(self) -> float:
        """Rotor and gearhead inertia seen at the joint, ``N² (J + J_g)`` in [kg·m²]."""
        return self.gear.ratio**2 * (self.motor.rotor_inertia_kgm2 + self.gear.inertia_kgm2)

    @property
    def reflected_viscous_nms(self) -> float:
        """Viscous friction at the joint, ``N² b`` in [N·m·s/rad]."""
        return self.gear.ratio**2 * self.motor.viscous_friction_nms

    @property
    def coulomb_friction_nm(self) -> float:
        """Coulomb friction torque at the joint, ``N τ_c`` in [N·m]."""
        return self.gear.ratio * self.motor.coulomb_friction_nm

    @property
    def torque_per_amp_nm_a(self) -> float:
        """Joint torque per ampere, ``η N K`` in [N·m/A]."""
        return self.gear.efficiency * self.gear.ratio * self.motor.torque_constant_nm_a

    @property
    def emf_per_joint_speed_v_s(self) -> float:
        """Back EMF per joint speed, ``K N`` in [V·s/rad]."""
        return self.motor.torque_constant_nm_a * self.gear.ratio

    def state_space(self, load_inertia_kgm2: float = 0.0) -> tuple[Array, Array, Array]:
        """Continuous model at the joint, state (θ_j, ω_j, i), inputs (V, τ_load).

        Coulomb friction is not in it (it is not linear); the plant adds it as a load torque.

        Args:
            load_inertia_kgm2: Inertia of the links the joint carries in [kg·m²], >= 0.

        Returns:
            ``A`` (3, 3), ``B`` (3, 2) with columns for the voltage [V] and the load torque at
            the joint [N·m], and ``C`` (3,) reading the joint angle.
        """
        _non_negative("load_inertia_kgm2", load_inertia_kgm2, "kg·m²")
        m = self.motor
        j_eq = self.reflected_inertia_kgm2 + load_inertia_kgm2
        a = np.array(
            [
                [0.0, 1.0, 0.0],
                # eq. (5.3) reflected through the gearhead
                [0.0, -self.reflected_viscous_nms / j_eq, self.torque_per_amp_nm_a / j_eq],
                # eq. (5.4)
                [
                    0.0,
                    -self.emf_per_joint_speed_v_s / m.inductance_h,
                    -m.resistance_ohm / m.inductance_h,
                ],
            ]
        )
        b = np.array([[0.0, 0.0], [0.0, 1.0 / j_eq], [1.0 / m.inductance_h, 0.0]])
        return a, b, np.array([1.0, 0.0, 0.0])

    def thesis_state_space(self, load_inertia_kgm2: float = 0.0) -> tuple[Array, Array, Array]:
        """The phase-variable model (5.6): state (θ, θ̇, θ̈), input V, output θ.

        With N = 1, η = 1 and no load this is (5.5)-(5.6) literally:
        ``LJ θ⃛ + (Lb + RJ) θ̈ + (Rb + K²) θ̇ = K V``.

        Args:
            load_inertia_kgm2: Inertia of the links the joint carries in [kg·m²], >= 0.

        Returns:
            ``A_m`` (3, 3), ``B_m`` (3,) and ``C_m`` (3,).
        """
        a, b, c = self.state_space(load_inertia_kgm2)
        t = self.thesis_transform(load_inertia_kgm2)
        t_inv = np.linalg.inv(t)
        return t @ a @ t_inv, t @ b[:, 0], c @ t_inv

    def thesis_transform(self, load_inertia_kgm2: float = 0.0) -> Array:
        """Matrix T with ``(θ, θ̇, θ̈) = T (θ, ω, i)`` for the unloaded motor, (3, 3).

        Args:
            load_inertia_kgm2: Inertia of the links the joint carries in [kg·m²], >= 0.
        """
        a, _, _ = self.state_space(load_inertia_kgm2)
        return np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], a[1]])

    def time_constants_s(self, load_inertia_kgm2: float = 0.0) -> tuple[float, float]:
        """Electrical and mechanical time constants in [s] (the two non-zero poles of 5.5).

        Args:
            load_inertia_kgm2: Inertia of the links the joint carries in [kg·m²], >= 0.

        Returns:
            ``(τ_fast, τ_slow)``, the reciprocals of the magnitudes of the two stable real
            poles, fastest first.

        Raises:
            ValidationError: The poles are complex (an underdamped motor has no time
                constants).
        """
        a, _, _ = self.state_space(load_inertia_kgm2)
        poles = np.linalg.eigvals(a[1:, 1:])
        if np.any(np.abs(poles.imag) > 1e-12 * np.abs(poles).max()):
            raise ValidationError("motor poles", poles.tolist(), "real (L small against J R² / K²)")
        fast, slow = sorted(-1.0 / poles.real)
        return float(fast), float(slow)

    def steady_state_speed(self, voltage_v: float) -> float:
        """Joint speed at a constant voltage without load, in [rad/s].

        Args:
            voltage_v: Armature voltage in [V].
        """
        k_t, k_e = self.torque_per_amp_nm_a, self.emf_per_joint_speed_v_s
        r = self.motor.resistance_ohm
        return k_t * voltage_v / (r * self.reflected_viscous_nms + k_t * k_e)


def discretize(a: ArrayLike, b: ArrayLike, dt_s: float) -> tuple[Array, Array]:
    """Exact zero-order-hold discretisation (seed 001, eq. 5.7).

    ``Φ = e^{A T}`` and ``Γ = ∫_0^T e^{A τ} dτ B``, both read from the exponential of the
    augmented matrix ``[[A, B], [0, 0]] T`` (Van Loan), so no series is truncated.

    Args:
        a: State matrix, shape (n, n).
        b: Input matrix, shape (n,) or (n, m).
        dt_s: Sampling time T in [s], > 0.

    Returns:
        ``Φ`` (n, n) and ``Γ`` shaped like ``b``.
    """
    _positive("dt_s", float(dt_s), "s")
    a_arr = np.asarray(a, dtype=float)
    b_arr = np.asarray(b, dtype=float)
    b2 = b_arr.reshape(a_arr.shape[0], -1)
    n, m = b2.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a_arr
    block[:n, n:] = b2
    exp = scipy.linalg.expm(block * dt_s)
    return exp[:n, :n], exp[:n, n:].reshape(b_arr.shape)


def gear_motor_from_section(section: Mapping[str, Quantity], name: str) -> GearMotor:
    """A motor and its gearhead from a parameter file's motor section.

    Args:
        section: The section (``resistance``, ``inductance``, ``torque_constant``,
            ``rotor_inertia``, ``viscous_friction``, ``coulomb_friction``,
            ``rated_voltage``, ``gear_ratio``, ``gear_efficiency``).
        name: The motor's name, e.g. ``"planar6_hip_motor"``, and how errors name the
            section.

    Raises:
        ValidationError: A key missing from the section, or a value out of range.
    """
    try:
        motor = DCMotor(
            resistance_ohm=section["resistance"].value,
            inductance_h=section["inductance"].value,
            torque_constant_nm_a=section["torque_constant"].value,
            rotor_inertia_kgm2=section["rotor_inertia"].value,
            viscous_friction_nms=section["viscous_friction"].value,
            coulomb_friction_nm=section["coulomb_friction"].value,
            rated_voltage_v=section["rated_voltage"].value,
            sources={key: q.source for key, q in section.items()},
        )
        gear = Gearhead(section["gear_ratio"].value, section["gear_efficiency"].value)
    except KeyError as missing:
        raise ValidationError(f"[{name}]", str(missing), "a complete motor section") from None
    return GearMotor(motor, gear, name)
