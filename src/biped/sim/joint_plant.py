"""The joint-level plant: each joint a gear-motor driving the gravity and inertia of its links.

Per joint the state is (θ, ω, i) of :class:`biped.actuation.motor.GearMotor` with the load
inertia of :class:`biped.sim.joint_loads.JointLoads` added; gravity, Coulomb friction and the
bridge's current limit enter as the inputs (V, τ) held over each integration sub-step. There
are no contacts. All joints are advanced together (numpy over joints and sub-steps).

Integration
-----------
One :meth:`JointPlant.step` applies the commands for the control period ``dt_s``, cut into m
sub-steps of ``h = dt_s / m <= substep_s`` (1 ms by default). The linear part is sampled
exactly (zero-order hold, eq. 5.7 of seed 001). The sub-step inputs depend on the state
(gravity on θ, friction and the current limit on ω), so they are found by a fixed-point
sweep over the period: the inputs of all m sub-steps are evaluated on the previous sweep's
states, and all m states follow at once from the lifted matrices
``x(s) = Φ^s x(0) + Σ_{i<s} Φ^{s-1-i} Γ u(i)``. The first sweep holds the inputs at the
period's start; ``sweeps`` = m reproduces sequential sub-stepping exactly (tested). The
default of 2 is a predictor-corrector: on a 4-step planar6 walk under the chapter-6 PID it
stays within 0.04° of sequential sub-stepping at knees and hips and within 0.7° at the light
ankles, where the Coulomb friction's stick-slip makes the inputs change most within a period.

Coulomb friction ``-N τ_c sign(ω)`` is limited, per sub-step, to the torque that would stop
the joint within it (``J_eq |ω| / h``), so a joint at rest stays at rest instead of
chattering.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.actuation.drive import HBridge
from biped.actuation.motor import GearMotor, discretize
from biped.actuation.sensors import Potentiometer, QuadratureEncoder, count_pulses
from biped.errors import ValidationError
from biped.sim.joint_loads import JointLoads
from biped.sim.plant import CommandKind, Measurement

__all__ = ["JointPlant"]

Array = NDArray[np.float64]


class JointPlant:
    """k joints, each a gear-motor with its load; implements :class:`biped.sim.plant.Plant`.

    Args:
        motors: One gear-motor per joint.
        loads: Gravity and inertia of the links.
        dt_s: Control period in [s].
        substep_s: Longest integration sub-step in [s] (<= 1 ms keeps >= 1 kHz).
        command_kind: ``"duty"`` (through ``bridge``) or ``"voltage"``.
        bridge: H-bridge for duty commands; also limits the current when given.
        encoders: One encoder per joint, or None for an ideal angle sensor.
        potentiometer: A potentiometer read on every joint (instead of encoders).
        voltage_bound_v: Clip voltage commands to ± this in [V]; None for no bound.
        quantize_pwm: Round duties to the bridge's timer resolution.
        sweeps: Fixed-point sweeps per control period (see module docs), >= 1.
    """

    def __init__(
        self,
        motors: Sequence[GearMotor],
        loads: JointLoads,
        dt_s: float,
        substep_s: float = 1e-3,
        command_kind: CommandKind = "voltage",
        bridge: HBridge | None = None,
        encoders: Sequence[QuadratureEncoder] | None = None,
        potentiometer: Potentiometer | None = None,
        voltage_bound_v: float | None = None,
        quantize_pwm: bool = True,
        sweeps: int = 2,
    ) -> None:
        k = len(loads.joints)
        if len(motors) != k:
            raise ValidationError("motors", len(motors), f"one per joint ({k})")
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValidationError("dt_s", dt_s, "a control period > 0 s")
        if not (math.isfinite(substep_s) and substep_s > 0.0):
            raise ValidationError("substep_s", substep_s, "a sub-step > 0 s")
        if command_kind not in ("duty", "voltage"):
            raise ValidationError("command_kind", command_kind, "'duty' or 'voltage'")
        if command_kind == "duty" and bridge is None:
            raise ValidationError("bridge", None, "an HBridge for duty commands")
        if encoders is not None and len(encoders) != k:
            raise ValidationError("encoders", len(encoders), f"one per joint ({k})")
        if sweeps < 1:
            raise ValidationError("sweeps", sweeps, "an integer >= 1")
        self._joints = loads.joints
        self._dt = float(dt_s)
        self._kind: CommandKind = command_kind
        self.motors = tuple(motors)
        self.loads = loads
        self.bridge = bridge
        self.encoders = None if encoders is None else tuple(encoders)
        self.potentiometer = potentiometer
        self.voltage_bound_v = voltage_bound_v
        self.quantize_pwm = quantize_pwm
        m = max(1, math.ceil(self._dt / substep_s - 1e-9))
        self.substeps = m
        self.sweeps = min(int(sweeps), m)
        self.substep_s = self._dt / m
        self._build(m)
        self._x = np.zeros((k, 3))
        self._t = 0.0
        self._counts: NDArray[np.int64] | None = None
        self.last_voltage = np.zeros(k)

    @property
    def joints(self) -> tuple[str, ...]:
        """Joint names."""
        return self._joints

    @property
    def dt_s(self) -> float:
        """Control period in [s]."""
        return self._dt

    @property
    def command_kind(self) -> CommandKind:
        """``"duty"`` or ``"voltage"``."""
        return self._kind

    @property
    def state(self) -> Array:
        """True state (θ [rad], ω [rad/s], i [A]) of each joint, shape (k, 3)."""
        return self._x.copy()

    @property
    def is_linear(self) -> bool:
        """No gravity, friction, current limit, bound or quantisation: a linear plant."""
        coulomb = any(m.coulomb_friction_nm > 0.0 for m in self.motors)
        return not (
            self.loads.has_gravity
            or coulomb
            or self.bridge is not None
            or self.voltage_bound_v is not None
            or self.encoders is not None
            or self.potentiometer is not None
        )

    def _build(self, m: int) -> None:
        k = len(self._joints)
        h = self.substep_s
        phi = np.empty((k, 3, 3))
        gam = np.empty((k, 3, 2))
        for j, motor in enumerate(self.motors):
            a, b, _ = motor.state_space(float(self.loads.inertia_kgm2[j]))
            phi[j], gam[j] = discretize(a, b, h)
        self.phi, self.gamma = phi, gam
        # Lifted matrices: powers[s] = Φ^(s+1); drive[s, i] = Φ^(s-i) Γ for i <= s, sub-step
        # s+1 reached from the inputs of sub-steps 0..s.
        powers = np.empty((m, k, 3, 3))
        powers[0] = phi
        for s in range(1, m):
            powers[s] = phi @ powers[s - 1]
        drive = np.zeros((m, m, k, 3, 2))
        for s in range(m):
            for i in range(s + 1):
                drive[s, i] = gam if s == i else powers[s - i - 1] @ gam
        # As dense matrices on flattened arrays: states (m k 3) = free (m k 3, k 3) x0
        # + lifted (m k 3, m k 2) u. Block-diagonal in joints, but one BLAS call each.
        eye = np.eye(k)
        self._free = np.einsum("skab,kl->skalb", powers, eye).reshape(m * k * 3, k * 3)
        self._lifted = np.einsum("sikab,kl->skailb", drive, eye).reshape(m * k * 3, m * k * 2)
        # The same for inputs held over the whole period (the first sweep).
        self._held = self._lifted.reshape(m * k * 3, m, k * 2).sum(axis=1)
        self._inertia = np.array(
            [
                mo.reflected_inertia_kgm2 + float(self.loads.inertia_kgm2[j])
                for j, mo in enumerate(self.motors)
            ]
        )
        self._coulomb = np.array([mo.coulomb_friction_nm for mo in self.motors])
        self._emf = np.array([mo.emf_per_joint_speed_v_s for mo in self.motors])
        self._resistance = np.array([mo.motor.resistance_ohm for mo in self.motors])
        self._stop = self._inertia / self.substep_s
        self._span = self._resistance * (
            0.0 if self.bridge is None else self.bridge.current_limit_a
        )
        self._count_rad = (
            np.ones(k) if self.encoders is None else np.array([e.count_rad for e in self.encoders])
        )

    def _sensed(self) -> Measurement:
        q = self._x[:, 0]
        if self.encoders is not None:
            # The encoders' rule, for all joints at once.
            self._counts = count_pulses(self._counts, q / self._count_rad)
            angles = self._counts * self._count_rad
            return Measurement(self._t, angles, self._counts.copy())
        if self.potentiometer is not None:
            codes = self.potentiometer.code(q)
            return Measurement(self._t, self.potentiometer.angle(codes), codes)
        return Measurement(self._t, q.copy())

    def reset(self, q0_rad: ArrayLike, dq0_rad_s: ArrayLike | None = None) -> Measurement:
        """Joints at ``q0_rad`` (at rest unless ``dq0_rad_s``), no current, t = 0.

        Args:
            q0_rad: Joint angles in [rad], shape (k,).
            dq0_rad_s: Joint speeds in [rad/s], shape (k,).
        """
        k = len(self._joints)
        self._x = np.zeros((k, 3))
        self._x[:, 0] = np.broadcast_to(np.asarray(q0_rad, dtype=float), (k,))
        if dq0_rad_s is not None:
            self._x[:, 1] = np.broadcast_to(np.asarray(dq0_rad_s, dtype=float), (k,))
        self._t = 0.0
        self._counts = None
        return self._sensed()

    def _voltage(self, commands: ArrayLike) -> Array:
        c = np.asarray(commands, dtype=float)
        if c.shape != (len(self._joints),):
            raise ValidationError("commands", c.shape, f"shape ({len(self._joints)},)")
        if self._kind == "duty" and self.bridge is not None:
            if not (c.min() >= 0.0 and c.max() <= 1.0):
                self.bridge.voltage(c)  # raises the bridge's error naming the duty
            # HBridge.quantize and HBridge.voltage, inlined: they run every period.
            levels = self.bridge.pwm_levels
            duty = np.rint(c * levels) / levels if self.quantize_pwm else c
            volts: Array = self.bridge.supply_voltage_v * (2.0 * duty - 1.0)
            return volts
        if self.voltage_bound_v is not None:
            bounded: Array = np.clip(c, -self.voltage_bound_v, self.voltage_bound_v)
            return bounded
        return c

    def _inputs(self, volts: Array, x: Array) -> Array:
        """Sub-step inputs (V, τ) at states x (..., k, 3) → (..., k, 2)."""
        omega = x[..., 1]
        out = np.empty((*omega.shape, 2))
        if self.bridge is not None:
            # The bridge's current limit (HBridge.limit_current), inlined: it runs per sweep.
            emf = self._emf * omega
            np.clip(volts, emf - self._span, emf + self._span, out=out[..., 0])
        else:
            out[..., 0] = volts
        torque = out[..., 1]
        if self.loads.has_gravity:
            torque[...] = self.loads.gravity_torque(x[..., 0])
        else:
            torque[...] = 0.0
        torque -= np.sign(omega) * np.minimum(self._coulomb, self._stop * np.abs(omega))
        return out

    def step(self, commands: ArrayLike) -> Measurement:
        """Apply the commands for one control period and read the sensors.

        Args:
            commands: Duty cycles in [0, 1] or voltages in [V], shape (k,).

        Returns:
            The sensor reading at the end of the period.
        """
        volts = self._voltage(commands)
        x0 = self._x
        m, k = self.substeps, x0.shape[0]
        free = self._free @ x0.reshape(-1)
        # First sweep: the inputs held at their value at the period's start.
        u = self._inputs(volts, x0)
        states = (free + self._held @ u.reshape(-1)).reshape(m, k, 3)
        for _ in range(self.sweeps - 1):
            starts = np.concatenate((x0[None], states[:-1]), axis=0)
            u = self._inputs(volts, starts)
            states = (free + self._lifted @ u.reshape(-1)).reshape(m, k, 3)
        self._x = states[-1]
        self.last_voltage = u.reshape(-1, k, 2)[-1, :, 0]
        self._t += self._dt
        return self._sensed()
