"""Compiled per-sample pieces of a closed loop around MuJoCo's physics step: the plant and
the controller (the monitors' are in :mod:`biped.sim.monitor_kernels`).

A MuJoCo step of a small robot costs tens of microseconds; a dozen numpy calls on arrays of
ten joints cost as much again. What must run every sample (a recursion: the armature
current, a PID's integral, the contact reading a fall detector needs) is compiled by
numba (LLVM), cached on disk, and written element by element in the very order of the
numpy expressions it replaces, without fast-math, so that the numbers are the same to the
last bit. Where numba is not installed the kernels run as plain Python (the same numbers,
slower).

Every kernel writes into arrays its caller allocates. A call costs in proportion to the
arrays it is given (numba checks and unpacks each), so related per-joint arrays are packed
into one, its rows named (:data:`EMF`, ...), and the episode's per-period work is one call
for the controller, one per physics step and one for the sensors.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CONDUCTANCE",
    "DECAY",
    "EMF",
    "MEAN",
    "SPAN",
    "TORQUE_PER_AMP",
    "armature_substep",
    "bounded_voltage",
    "compiled",
    "duty_voltage",
    "period_end",
    "voltage_pid",
]

Array = NDArray[np.float64]
_F = TypeVar("_F", bound=Callable[..., Any])

try:
    import numba

    def compiled(function: _F) -> _F:
        """Compile ``function`` with numba (no fast-math), cached on disk next to its module."""
        return cast(_F, numba.njit(cache=True, nogil=True)(function))

except ImportError:  # pragma: no cover - numba is a dependency

    def compiled(function: _F) -> _F:
        """Without numba the kernels run as plain Python."""
        return function


# Rows of the plant's per-joint constants: one argument instead of six (a compiled call
# costs in proportion to the arrays it is given).
EMF, SPAN, CONDUCTANCE, MEAN, DECAY, TORQUE_PER_AMP = range(6)
"""Rows of ``motor`` in :func:`armature_substep`."""


@compiled
def armature_substep(
    volts: Array,
    qvel: Array,
    ctrl: Array,
    address: NDArray[np.intp],
    motor: Array,
    limited: bool,
    state: Array,
) -> None:
    """One physics step of the armature currents (:mod:`biped.sim.mujoco_plant`).

    Writes the step's mean motor torque into ``ctrl``, the current at the step's end and the
    voltage the bridge applies into ``state``.

    Args:
        volts: Commanded voltages in [V], shape (k,).
        qvel: The model's generalised velocities (``data.qvel``).
        ctrl: The model's actuator inputs (``data.ctrl``); written.
        address: ``qvel`` address (row 0) and ``ctrl`` address (row 1) of each joint, shape
            (2, k).
        motor: Per joint, shape (6, k), rows :data:`EMF` (back-EMF constant per joint speed
            in [V·s/rad]), :data:`SPAN` (half-width ``R i_max`` of the current-limit window
            in [V]), :data:`CONDUCTANCE` (1 / R in [S]), :data:`MEAN` and :data:`DECAY` (mean
            and end of the current's decay over a step) and :data:`TORQUE_PER_AMP` (η N K in
            [N·m/A]).
        limited: Whether the current limit applies.
        state: Armature currents in [A] (row 0; updated) and the voltages applied in [V]
            (row 1; written), shape (2, k).
    """
    for j in range(state.shape[1]):
        back_emf = motor[EMF, j] * qvel[address[0, j]]
        v = volts[j]
        if limited:
            span = motor[SPAN, j]
            v = min(max(v, back_emf - span), back_emf + span)
        steady = (v - back_emf) * motor[CONDUCTANCE, j]
        change = state[0, j] - steady
        ctrl[address[1, j]] = (steady + change * motor[MEAN, j]) * motor[TORQUE_PER_AMP, j]
        state[0, j] = steady + change * motor[DECAY, j]
        state[1, j] = v


@compiled
def bounded_voltage(commands: Array, bound_v: float, volts: Array) -> None:
    """Voltage commands clipped to ``± bound_v`` (``np.clip``), into ``volts``.

    Args:
        commands: Commanded voltages in [V], shape (k,).
        bound_v: The bound in [V], > 0.
        volts: The bounded voltages in [V], shape (k,); written.
    """
    for j in range(volts.shape[0]):
        volts[j] = min(max(commands[j], -bound_v), bound_v)


@compiled
def duty_voltage(duty: Array, supply_v: float, levels: float, quantize: bool, volts: Array) -> bool:
    """Armature voltage of H-bridge duties (:class:`biped.actuation.drive.HBridge`).

    ``V_s (2 d - 1)`` of the duty, rounded first to the nearest of the timer's ``levels``
    compare values when ``quantize`` (``HBridge.quantize`` then ``HBridge.voltage``).

    Args:
        duty: Duty cycles in [0, 1], shape (k,).
        supply_v: The bridge's supply voltage V_s in [V].
        levels: Largest timer compare value (``HBridge.pwm_levels``).
        quantize: Round to the timer's resolution.
        volts: The voltages in [V], shape (k,); written only when every duty is valid.

    Returns:
        False, with nothing written, when a duty is outside [0, 1] (or NaN).
    """
    for j in range(duty.shape[0]):
        if not (duty[j] >= 0.0 and duty[j] <= 1.0):
            return False
    for j in range(duty.shape[0]):
        d = np.rint(duty[j] * levels) / levels if quantize else duty[j]
        volts[j] = supply_v * (2.0 * d - 1.0)
    return True


@compiled
def period_end(
    qpos: Array,
    qpos_index: NDArray[np.intp],
    count_rad: Array,
    counts: NDArray[np.int64],
    first: bool,
    state: Array,
    q: Array,
    electric: Array,
) -> None:
    """What a plant reports at the end of a control period (:mod:`biped.sim.mujoco_plant`).

    The measured joint angles: the true ones ``qpos[qpos_index]``, or through encoders when
    ``count_rad`` has an entry per joint (the rule of
    :func:`biped.actuation.sensors.count_pulses` on ``qpos / count_rad`` pulses, then
    ``counts * count_rad``); and a copy of the armature state.

    Args:
        qpos: The model's generalised positions (``data.qpos``).
        qpos_index: ``qpos`` address of each joint, shape (k,).
        count_rad: Joint angle of one encoder count in [rad], shape (k,); empty for true
            angles.
        counts: The encoders' counts, shape (k,); updated (unused without encoders).
        first: The encoders' first reading (the counts start at ``floor(pulses)``).
        state: The armature currents in [A] and the voltages applied in [V], shape (2, k)
            (:func:`armature_substep`).
        q: Measured joint angles in [rad], shape (k,); written.
        electric: ``state``, shape (2, k); written.
    """
    encoders = count_rad.shape[0] > 0
    for j in range(q.shape[0]):
        if encoders:
            pulses = qpos[qpos_index[j]] / count_rad[j]
            low = np.int64(math.floor(pulses))
            if first:
                count = low
            else:
                high = np.int64(math.floor(pulses + 0.5))
                count = min(max(counts[j], low), high)
            counts[j] = count
            q[j] = count * count_rad[j]
        else:
            q[j] = qpos[qpos_index[j]]
        electric[0, j] = state[0, j]
        electric[1, j] = state[1, j]


@compiled
def voltage_pid(
    q_ref: Array,
    dq_ref: Array,
    q: Array,
    bias_v: Array,
    v_ff: Array,
    gains: Array,
    dt_s: float,
    bound_v: float,
    state: Array,
    started: bool,
    out: Array,
) -> bool:
    """One period of a voltage PID with conditional anti-windup (:class:`VoltagePID`).

    The sizes are checked here, where it costs nothing, rather than by the caller.

    Args:
        q_ref: Desired angles in [rad], shape (k,).
        dq_ref: Desired speeds in [rad/s], shape (k,).
        q: Measured angles in [rad], shape (k,).
        bias_v: Voltages the feed-forward is added to in [V] (``bias_v + v_ff``), shape
            (k,); empty for none.
        v_ff: Feed-forward voltages in [V], shape (k,).
        gains: Proportional [V/rad], derivative [V·s/rad] and integral [V/(rad·s)] gains,
            one row each, shape (3, k).
        dt_s: Control period in [s].
        bound_v: Output bound ± in [V].
        state: Integrated error in [rad·s] (row 0; updated) and the previous measurement in
            [rad] (row 1; set to ``q``), shape (2, k).
        started: Whether the previous measurement is one (else the speed is ``dq_ref``).
        out: Bounded voltages in [V], shape (k,); written.

    Returns:
        False, with nothing written, when an array is not of k joints.
    """
    k = out.shape[0]
    biased = bias_v.shape[0] > 0
    for size in (q_ref.shape[0], dq_ref.shape[0], q.shape[0], v_ff.shape[0]):
        if size != k:
            return False
    if gains.shape[1] != k or state.shape[1] != k or (biased and bias_v.shape[0] != k):
        return False
    for j in range(k):
        speed = (q[j] - state[1, j]) / dt_s if started else dq_ref[j]
        state[1, j] = q[j]
        error = q_ref[j] - q[j]
        candidate = state[0, j] + error * dt_s
        feedforward = bias_v[j] + v_ff[j] if biased else v_ff[j]
        raw = (
            feedforward
            + gains[0, j] * error
            + gains[1, j] * (dq_ref[j] - speed)
            + gains[2, j] * candidate
        )
        pushing_out = (raw > bound_v and error > 0.0) or (raw < -bound_v and error < 0.0)
        if not pushing_out:
            state[0, j] = candidate
        out[j] = min(max(raw, -bound_v), bound_v)
    return True
