"""The MuJoCo back end of :class:`biped.sim.plant.Plant`: rigid bodies, contacts, motors.

Actuator choice
---------------
Each joint is driven by a MuJoCo ``motor`` actuator (a pure torque source) fed by our own
armature model, not by MuJoCo's ``dcmotor`` actuator, because:

- the joint-level plant (:class:`biped.sim.joint_plant.JointPlant`) and this one then share
  one motor model, :class:`biped.actuation.motor.GearMotor`, so the two back ends differ
  only in the mechanics (tested on a single joint);
- our model has what ``dcmotor`` lacks: the gearhead efficiency η on the motor torque
  (``dcmotor`` couples torque and back EMF through one constant), the H-bridge's chopping
  current limit seen as a voltage window ``K N ω ± R i_max``
  (:meth:`biped.actuation.drive.HBridge.limit_current`) and its PWM resolution;
- the motor's mechanics go where MuJoCo integrates them best: the reflected rotor inertia as
  the joint ``armature``, viscous friction as joint ``damping`` (implicit in the
  ``implicitfast`` integrator) and Coulomb friction as ``frictionloss``, a dry-friction
  constraint that holds a joint at rest instead of chattering
  (:mod:`biped.sim.mjcf`).

The armature current obeys ``L di/dt = V - R i - K N ω`` (seed 001, eq. 5.4). Its time
constant L/R (0.5-0.8 ms) is below the 1 ms physics step, so it is not integrated by an
explicit rule: over each step, with ω held at its value at the step's start, it is solved
exactly, ``i(h) = i_ss + (i(0) - i_ss) e^{-h R / L}`` with ``i_ss = (V - K N ω) / R``, and the
actuator applies the step's *average* current times η N K. Holding ω over a step makes the
back EMF an explicit damping of ``(η N K)(K N) / R`` per unit inertia; it stays far below
the ``2 / h`` stability bound on both robots (≤ 0.2 of it).

Sensors: planar6's joints can be read through the 500-pulse encoders
(:class:`biped.actuation.sensors.QuadratureEncoder`, the same counting rule as the joint-level
plant), spatial10's through the potentiometers and 10-bit ADC of seed 001 §5.2
(:class:`biped.actuation.sensors.Potentiometer`, the same rounding as the joint-level plant);
otherwise angles are ideal.

Contacts: the robot's [contact] (see :mod:`biped.sim.mjcf`): stiff, critically
damped contacts (``solref`` 5 ms, ``solimp`` 0.95-0.99 over 1 mm) keep a standing
spatial10 sole within about 1 mm of the floor, and elliptic cones with ``impratio`` = 10 and
friction 1 keep a loaded sole from creeping; the walks measure both (foot slip, sinking).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.actuation.drive import HBridge
from biped.actuation.motor import GearMotor
from biped.actuation.sensors import Potentiometer, QuadratureEncoder
from biped.errors import ValidationError
from biped.sim.loop_kernels import (
    CONDUCTANCE,
    DECAY,
    EMF,
    MEAN,
    SPAN,
    TORQUE_PER_AMP,
    armature_substep,
    bounded_voltage,
    duty_voltage,
    period_end,
)
from biped.sim.plant import CommandKind, Measurement, reset_state

__all__ = ["MujocoPlant"]

Array = NDArray[np.float64]


class MujocoPlant:
    """k motor-driven joints of a MuJoCo model; implements :class:`biped.sim.plant.Plant`.

    The model must have one ``motor`` actuator (gear 1) per joint, named like the joint, as
    :mod:`biped.sim.mjcf` writes them.

    Args:
        model: The compiled model.
        joints: Joint names, in the order of every command and measurement.
        motors: One gear-motor per joint.
        dt_s: Control period in [s], a whole number of physics steps.
        command_kind: ``"duty"`` (through ``bridge``) or ``"voltage"``.
        bridge: H-bridge for duty commands; also limits the current when given.
        encoders: One encoder per joint, or None for ideal angles.
        voltage_bound_v: Clip voltage commands to ± this in [V]; None for no bound.
        quantize_pwm: Round duties to the bridge's timer resolution.
        base_qpos: Position of the non-actuated coordinates (track, free joint) at reset;
            the model's ``qpos0`` when None.
        potentiometer: A potentiometer and ADC read on every joint (instead of encoders);
            the measurement's ``raw`` then holds the ADC codes.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        joints: Sequence[str],
        motors: Sequence[GearMotor],
        dt_s: float,
        command_kind: CommandKind = "voltage",
        bridge: HBridge | None = None,
        encoders: Sequence[QuadratureEncoder] | None = None,
        voltage_bound_v: float | None = None,
        quantize_pwm: bool = True,
        base_qpos: ArrayLike | None = None,
        potentiometer: Potentiometer | None = None,
    ) -> None:
        k = len(joints)
        if len(motors) != k:
            raise ValidationError("motors", len(motors), f"one per joint ({k})")
        if command_kind not in ("duty", "voltage"):
            raise ValidationError("command_kind", command_kind, "'duty' or 'voltage'")
        if command_kind == "duty" and bridge is None:
            raise ValidationError("bridge", None, "an HBridge for duty commands")
        if encoders is not None and len(encoders) != k:
            raise ValidationError("encoders", len(encoders), f"one per joint ({k})")
        if encoders is not None and potentiometer is not None:
            raise ValidationError("sensors", "encoders and a potentiometer", "one of the two")
        h = float(model.opt.timestep)
        substeps = round(dt_s / h)
        if not (math.isfinite(dt_s) and substeps >= 1 and abs(substeps * h - dt_s) < 1e-9):
            raise ValidationError("dt_s", dt_s, f"a whole number of physics steps of {h} s")
        self.model = model
        self.data = mujoco.MjData(model)
        self._joints = tuple(joints)
        self._dt = float(dt_s)
        self._kind: CommandKind = command_kind
        self.substeps = substeps
        self.motors = tuple(motors)
        self.bridge = bridge
        self.encoders = None if encoders is None else tuple(encoders)
        self.potentiometer = potentiometer
        self.voltage_bound_v = voltage_bound_v
        self.quantize_pwm = quantize_pwm
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in joints]
        actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in joints]
        if min(ids) < 0 or min(actuators) < 0:
            raise ValidationError("joints", list(joints), "joints with actuators of the model")
        self.qpos_index = np.array([model.jnt_qposadr[i] for i in ids], dtype=np.intp)
        self.dof_index = np.array([model.jnt_dofadr[i] for i in ids], dtype=np.intp)
        self.ctrl_index = np.array(actuators, dtype=np.intp)
        self.base_qpos = np.array(model.qpos0 if base_qpos is None else base_qpos, dtype=float)
        resistance = np.array([m.motor.resistance_ohm for m in motors])
        inductance = np.array([m.motor.inductance_h for m in motors])
        decay = np.exp(-h * resistance / inductance)
        motor = np.empty((6, k))
        motor[DECAY] = decay
        # Average of the exponential over a step: (1 - e^{-h/τ}) τ / h.
        motor[MEAN] = (1.0 - decay) * (inductance / resistance) / h
        motor[CONDUCTANCE] = 1.0 / resistance
        motor[EMF] = [m.emf_per_joint_speed_v_s for m in motors]
        motor[TORQUE_PER_AMP] = [m.torque_per_amp_nm_a for m in motors]
        motor[SPAN] = resistance * (0.0 if bridge is None else bridge.current_limit_a)
        self._motor = motor
        self._address = np.array([self.dof_index, self.ctrl_index], dtype=np.intp)
        self._limited = bool(motor[SPAN].any())
        # An empty row for true angles (the compiled reading's way of saying "no encoders").
        self._count_rad = np.array([] if encoders is None else [e.count_rad for e in encoders])
        self._counts = np.zeros(k, dtype=np.int64)
        self._counted = False  # whether the encoders have been read since the reset
        self._levels = 0.0 if bridge is None else float(bridge.pwm_levels)
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._ctrl = self.data.ctrl
        # Armature currents (row 0) and the voltages applied over the last physics step.
        self._state = np.zeros((2, k))
        self.current_a: Array = self._state[0]
        self._applied: Array = self._state[1]
        self._volts = np.zeros(k)
        self._electric = np.zeros((2, k))
        self._joint_shape, self._state_shape = (k,), (2, k)
        # The supply of the bridge that turns duties into volts; None for voltage commands.
        self._duty_supply_v = (
            float(bridge.supply_voltage_v)
            if command_kind == "duty" and bridge is not None
            else None
        )
        # The reading's arguments that never change (period_end).
        self._reading = (self._qpos, self.qpos_index, self._count_rad, self._counts)
        self._substep_args = (
            self._qvel,
            self._ctrl,
            self._address,
            motor,
            self._limited,
            self._state,
        )
        # Compile (or load) the kernels now, not in the first period of a real-time loop.
        armature_substep(
            np.zeros(k),
            np.zeros(model.nv),
            np.zeros(model.nu),
            self._address,
            motor,
            self._limited,
            np.zeros((2, k)),
        )
        self._read(np.zeros(k), self._electric)
        self._counted = False
        if command_kind == "duty":
            duty_voltage(np.full(k, 0.5), 12.0, self._levels, quantize_pwm, np.zeros(k))
        elif voltage_bound_v is not None:
            bounded_voltage(np.zeros(k), voltage_bound_v, np.zeros(k))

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
    def time_s(self) -> float:
        """Simulated time since the last reset in [s]."""
        return float(self.data.time)

    @property
    def q_rad(self) -> Array:
        """True joint angles in [rad], shape (k,)."""
        return np.array(self.data.qpos[self.qpos_index])

    @property
    def dq_rad_s(self) -> Array:
        """True joint speeds in [rad/s], shape (k,)."""
        return np.array(self.data.qvel[self.dof_index])

    @property
    def last_voltage(self) -> Array:
        """Voltage applied over the last physics step in [V], shape (k,) (overwritten by the
        next period: copy it to keep it)."""
        return self._applied

    @property
    def torque_nm(self) -> Array:
        """Motor torque at each joint over the last physics step in [N·m], shape (k,)."""
        return np.array(self.data.ctrl[self.ctrl_index])

    def _read(self, q: Array, electric: Array) -> NDArray[np.int64] | None:
        """Read the sensors: the measured angles into ``q`` and the armature state into
        ``electric``; the raw values (the ADC codes, the encoders' counts: the plant's own
        array) or None."""
        if self.potentiometer is not None:
            codes = self.potentiometer.code(self._qpos[self.qpos_index])
            q[:] = self.potentiometer.angle(codes)
            electric[:] = self._state
            return codes
        period_end(*self._reading, not self._counted, self._state, q, electric)
        if not self._count_rad.shape[0]:
            return None
        self._counted = True
        return self._counts

    def _sensed(self) -> Measurement:
        q = np.empty(len(self._joints))
        raw = self._read(q, self._electric)
        return Measurement(self.time_s, q, None if raw is None else raw.copy())

    def reset(self, q0_rad: ArrayLike, dq0_rad_s: ArrayLike | None = None) -> Measurement:
        """Base at ``base_qpos``, joints at ``q0_rad`` (at rest unless ``dq0_rad_s``), t = 0.

        Args:
            q0_rad: Joint angles in [rad], shape (k,).
            dq0_rad_s: Joint speeds in [rad/s], shape (k,).
        """
        reset_state(self, q0_rad, dq0_rad_s)
        self.current_a[:] = 0.0
        self._counted = False
        return self._sensed()

    def voltage(self, commands: ArrayLike) -> Array:
        """Armature voltage a command asks for in [V], before the current limit.

        Args:
            commands: Duty cycles in [0, 1] or voltages in [V], shape (k,).
        """
        c = np.asarray(commands, dtype=float)
        if c.shape != (len(self._joints),):
            raise ValidationError("commands", c.shape, f"shape ({len(self._joints)},)")
        if self._kind == "duty" and self.bridge is not None:
            duty = self.bridge.quantize(c) if self.quantize_pwm else c
            return self.bridge.voltage(duty)
        if self.voltage_bound_v is not None:
            bounded: Array = np.clip(c, -self.voltage_bound_v, self.voltage_bound_v)
            return bounded
        return c

    def step(self, commands: ArrayLike) -> Measurement:
        """Apply the commands for one control period and read the sensors.

        Args:
            commands: Duty cycles in [0, 1] or voltages in [V], shape (k,).

        Returns:
            The sensor reading at the end of the period.
        """
        self.advance(self.voltage(commands))
        return self._sensed()

    def step_into(self, commands: Array, q: Array, electric: Array) -> None:
        """:meth:`step` writing into the caller's arrays (no :class:`Measurement`).

        The same numbers as :meth:`step`, with no array made per period: for a loop that
        keeps its own logs (:func:`biped.sim.episode.run_episode`).

        Args:
            commands: Duty cycles in [0, 1] or voltages in [V], float array of shape (k,).
            q: Measured joint angles at the end of the period in [rad], shape (k,); written.
            electric: The armature currents at the end of the period in [A] (row 0) and the
                voltages applied over its last physics step in [V] (row 1), shape (2, k);
                written.

        Raises:
            ValidationError: Arrays of other shapes, or a duty outside [0, 1].
        """
        # Written out, not split into helpers: this runs every period of every episode, and
        # each Python call in it costs about as much as one of its compiled ones.
        shape = self._joint_shape
        if commands.shape != shape or q.shape != shape or electric.shape != self._state_shape:
            raise ValidationError("commands", commands.shape, f"shape {shape}")
        volts = self._volts
        supply_v = self._duty_supply_v
        if supply_v is not None:
            if not duty_voltage(commands, supply_v, self._levels, self.quantize_pwm, volts):
                self.voltage(commands)  # raises the bridge's error
        elif self.voltage_bound_v is not None:
            bounded_voltage(commands, self.voltage_bound_v, volts)
        else:
            volts = commands
        model, data, step, args = self.model, self.data, mujoco.mj_step, self._substep_args
        for _ in range(self.substeps):
            armature_substep(volts, *args)
            step(model, data)
        if self.potentiometer is None:
            period_end(*self._reading, not self._counted, self._state, q, electric)
            self._counted = True
        else:
            self._read(q, electric)

    def advance(self, volts: Array) -> None:
        """Apply armature voltages for one control period (no sensor reading).

        Args:
            volts: Voltages in [V], shape (k,), already bounded.
        """
        volts = np.ascontiguousarray(volts, dtype=float)
        if volts.shape != self._applied.shape:
            raise ValidationError("volts", volts.shape, f"shape {self._applied.shape}")
        self._run(volts)

    def _run(self, volts: Array) -> None:
        model, data, step = self.model, self.data, mujoco.mj_step
        args = self._substep_args
        for _ in range(self.substeps):
            armature_substep(volts, *args)
            step(model, data)
