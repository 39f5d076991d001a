"""Model-based joint control on a MuJoCo model: inverse dynamics, motor feed-forward, PID.

Feed-forward voltage
--------------------
A gear-motor delivers the joint torque τ when its armature current is ``i = τ / (η N K)``;
at joint speed ω that takes (seed 001, eq. 5.4, with L di/dt neglected: L/R < 1 ms)::

    V_ff = R τ / (η N K) + K N ω

The torque a reference motion needs is ``τ = τ_model + N² b ω + N τ_c sign(ω)``, where the
last two terms are the gearhead's viscous and Coulomb friction (the sign smoothed over
:data:`FRICTION_SMOOTHING_RAD_S` so that the voltage does not jump at every reversal) and
τ_model is, by controller:

- ``pid_ff``: gravity alone, ``g(q_ref)`` (the reference posture at rest);
- ``computed_torque``: the inverse dynamics of the reference motion,
  ``M(q_ref) q̈_ref + c(q_ref, q̇_ref) + g(q_ref)``, with the motors' reflected inertia on the
  diagonal of M (the rotor accelerates with the joint).

Both come from the controller's own copy of the MuJoCo model with contacts switched off (a
controller does not know the ground forces in advance; the feedback takes them) and without
the Coulomb constraint (it is the explicit term above). The ff is computed once, over the
whole reference, before the loop runs.

Feedback
--------
:class:`VoltagePID` adds ``k_p e + k_d ė + k_i ∫e`` (e = q_ref - q_measured, ė from the
reference speed minus the backward difference of the measurement) to the feed-forward and
bounds the sum; the integral stops while the output is saturated in the error's direction
(conditional anti-windup).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.actuation.motor import GearMotor
from biped.errors import ValidationError
from biped.sim.loop_kernels import voltage_pid

__all__ = ["FRICTION_SMOOTHING_RAD_S", "InverseDynamics", "VoltagePID", "feedforward_voltage"]

Array = NDArray[np.float64]

FRICTION_SMOOTHING_RAD_S = 0.05
"""Joint speed over which the Coulomb feed-forward's sign is smoothed (tanh) in [rad/s]."""


class InverseDynamics:
    """Joint torques a motion needs, from a contact-free copy of a MuJoCo model.

    Args:
        model: The robot's compiled model (the plant's own); the controller works on a copy.
        qpos_index: ``qpos`` address of each controlled joint, shape (k,).
        dof_index: ``qvel`` address of each controlled joint, shape (k,).
    """

    def __init__(self, model: mujoco.MjModel, qpos_index: ArrayLike, dof_index: ArrayLike) -> None:
        self.model = copy.copy(model)
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        self.model.dof_frictionloss[:] = 0.0
        self.data = mujoco.MjData(self.model)
        self.qpos_index = np.asarray(qpos_index, dtype=int)
        self.dof_index = np.asarray(dof_index, dtype=int)

    def torques(
        self,
        q_rad: ArrayLike,
        dq_rad_s: ArrayLike | None = None,
        ddq_rad_s2: ArrayLike | None = None,
        base_qpos: ArrayLike | None = None,
        base_qvel: ArrayLike | None = None,
        base_qacc: ArrayLike | None = None,
    ) -> Array:
        """Joint torques of the motion in [N·m], shape (n, k); gravity alone without rates.

        Args:
            q_rad: Joint angles in [rad], shape (n, k).
            dq_rad_s: Joint speeds in [rad/s], shape (n, k); zero when None.
            ddq_rad_s2: Joint accelerations in [rad/s²], shape (n, k); zero when None.
            base_qpos: Full ``qpos`` rows for the other coordinates, (n, nq) or (nq,).
            base_qvel: Full ``qvel`` rows for the other coordinates, (n, nv) or (nv,).
            base_qacc: Full ``qacc`` rows for the other coordinates, (n, nv) or (nv,).
        """
        q = np.atleast_2d(np.asarray(q_rad, dtype=float))
        n = q.shape[0]
        m, d = self.model, self.data
        zeros = np.zeros_like(q)
        dq = zeros if dq_rad_s is None else np.atleast_2d(np.asarray(dq_rad_s, float))
        ddq = zeros if ddq_rad_s2 is None else np.atleast_2d(np.asarray(ddq_rad_s2, float))
        qpos = np.broadcast_to(m.qpos0 if base_qpos is None else base_qpos, (n, m.nq)).copy()
        qvel = np.broadcast_to(0.0 if base_qvel is None else base_qvel, (n, m.nv)).copy()
        qacc = np.broadcast_to(0.0 if base_qacc is None else base_qacc, (n, m.nv)).copy()
        qpos[:, self.qpos_index] = q
        qvel[:, self.dof_index] = dq
        qacc[:, self.dof_index] = ddq
        out = np.empty((n, self.dof_index.shape[0]))
        for row in range(n):
            d.qpos[:] = qpos[row]
            d.qvel[:] = qvel[row]
            d.qacc[:] = qacc[row]
            mujoco.mj_inverse(m, d)
            out[row] = d.qfrc_inverse[self.dof_index]
        return out


def feedforward_voltage(
    motors: Sequence[GearMotor], torque_nm: ArrayLike, dq_rad_s: ArrayLike
) -> Array:
    """Armature voltage that delivers a joint torque at a joint speed, with friction added.

    ``V = R (τ + N² b ω + N τ_c tanh(ω / ω_s)) / (η N K) + K N ω`` (module notes).

    Args:
        motors: One gear-motor per joint, k of them.
        torque_nm: Joint torques the motion needs in [N·m], shape (n, k).
        dq_rad_s: Joint speeds in [rad/s], shape (n, k).

    Returns:
        Voltages in [V], shape (n, k).
    """
    tau = np.atleast_2d(np.asarray(torque_nm, dtype=float))
    w = np.atleast_2d(np.asarray(dq_rad_s, dtype=float))
    viscous = np.array([m.reflected_viscous_nms for m in motors])
    coulomb = np.array([m.coulomb_friction_nm for m in motors])
    per_amp = np.array([m.torque_per_amp_nm_a for m in motors])
    resistance = np.array([m.motor.resistance_ohm for m in motors])
    emf = np.array([m.emf_per_joint_speed_v_s for m in motors])
    total = tau + viscous * w + coulomb * np.tanh(w / FRICTION_SMOOTHING_RAD_S)
    volts: Array = resistance * total / per_amp + emf * w
    return volts


class VoltagePID:
    """Per-joint PID on the voltage with a feed-forward term, vectorised over k joints.

    Args:
        kp: Proportional gains in [V/rad], scalar or (k,).
        kd: Derivative gains in [V·s/rad], scalar or (k,).
        ki: Integral gains in [V/(rad·s)], scalar or (k,).
        dt_s: Control period in [s].
        bound_v: Output bound ± in [V], > 0.
        joints: Number of joints k.
    """

    def __init__(
        self,
        kp: ArrayLike,
        kd: ArrayLike,
        ki: ArrayLike,
        dt_s: float,
        bound_v: float,
        joints: int,
    ) -> None:
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValidationError("dt_s", dt_s, "a control period > 0 s")
        if not (math.isfinite(bound_v) and bound_v > 0.0):
            raise ValidationError("bound_v", bound_v, "a voltage bound > 0 V")
        # The gains and the state in one array each: one argument each to the compiled step.
        self._gains = np.empty((3, joints))
        for row, gain in enumerate((kp, kd, ki)):
            self._gains[row] = np.broadcast_to(np.asarray(gain, dtype=float), (joints,))
        self.kp, self.kd, self.ki = self._gains
        self.dt_s = float(dt_s)
        self.bound_v = float(bound_v)
        # The integrated error (row 0) and the previous measurement (row 1).
        self._state = np.zeros((2, joints))
        self._integral, self._previous = self._state
        self._started = False
        self._out = np.zeros(joints)
        self._no_bias = np.zeros(0)
        zero = np.zeros(joints)
        self.step_into(zero, zero, zero, zero, np.zeros(joints))  # compile (or load) now
        self.reset()

    def reset(self) -> None:
        """Forget the integral and the previous measurement."""
        self._integral[:] = 0.0
        self._started = False

    def step(self, q_ref: Array, dq_ref: Array, q_measured: Array, v_ff: Array) -> Array:
        """Voltage of each joint for one control period.

        Args:
            q_ref: Desired angles in [rad], shape (k,).
            dq_ref: Desired speeds in [rad/s], shape (k,).
            q_measured: Measured angles in [rad], shape (k,).
            v_ff: Feed-forward voltages in [V], shape (k,).

        Returns:
            Bounded voltages in [V], shape (k,): a new array.
        """
        out = self._out
        self.step_into(q_ref, dq_ref, q_measured, v_ff, out)
        return out.copy()

    def step_into(
        self,
        q_ref: Array,
        dq_ref: Array,
        q_measured: Array,
        v_ff: Array,
        out: Array,
        bias_v: Array | None = None,
    ) -> None:
        """:meth:`step` writing the voltages into ``out`` instead of a new array.

        Args:
            q_ref: Reference angles in [rad], shape (k,).
            dq_ref: Reference rates in [rad/s], shape (k,).
            q_measured: Measured angles in [rad], shape (k,).
            v_ff: Feed-forward voltages in [V], added before the bound, shape (k,).
            out: The voltages in [V], shape (k,); written.
            bias_v: Voltages the feed-forward is added to (``bias_v + v_ff``) in [V], shape
                (k,); none when None.

        Raises:
            ValidationError: An array not of the PID's k joints.
        """
        bias = self._no_bias if bias_v is None else bias_v
        if not voltage_pid(
            q_ref,
            dq_ref,
            q_measured,
            bias,
            v_ff,
            self._gains,
            self.dt_s,
            self.bound_v,
            self._state,
            self._started,
            out,
        ):
            shape = self._integral.shape
            raise ValidationError("PID inputs", q_measured.shape, f"shape {shape}")
        self._started = True
