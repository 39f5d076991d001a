"""Compiled per-period pieces of the balance stabilizer (:mod:`biped.sim.stabilizer`).

Compiled as the loop's other kernels are (:mod:`biped.sim.loop_kernels`): the laws of
:mod:`biped.control.stabilizer` element by element, in the order of their numpy forms, into
arrays the caller allocates; one call per control period. The gains travel packed in one
array (rows :data:`GAIN_ROWS`), the loop's state in another (rows :data:`STATE_ROWS`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped.sim.loop_kernels import compiled

__all__ = [
    "GAIN_ROWS",
    "STATE_ROWS",
    "leg_sensitivity",
    "sole_normal_loads",
    "stabilizer_step",
]

Array = NDArray[np.float64]

GAIN_ROWS = (
    "dcm_rate_1_s",
    "omega_1_s",
    "zmp_shift_limit_m",
    "com_gain",
    "com_integral_time_s",
    "com_shift_limit_m",
    "load_rate_m_s",
    "load_decay_s",
    "filter_share",
    "dt_s",
    "weight_n",
)
"""Rows of the packed gains (``load_rate_m_s``: ``L / T``; ``filter_share``: the rate
filter's ``dt / (T_f + dt)``)."""

STATE_ROWS = ("previous_x", "previous_y", "rate_x", "rate_y", "integral_x", "integral_y",
              "length", "started")  # fmt: skip
"""Rows of the packed state: the last COM error, its filtered rate, its integral, the leg
length correction, and whether a period has been seen (1.0)."""


@compiled
def leg_sensitivity(
    jacp: Array,
    jacr: Array,
    dofs: NDArray[np.intp],
    columns: NDArray[np.intp],
    length_share: float,
    work: Array,
    out: Array,
) -> None:
    """One leg's rows of the sensitivity: ``J⁻¹ [-Δc, length_share Δz, 0]`` for unit
    ``Δc_x``, ``Δc_y`` and ``Δz`` (:meth:`biped.sim.stabilizer.BalanceStabilizer.
    refresh_sensitivity`), by Gaussian elimination with partial pivoting.

    Args:
        jacp: The sole's translational Jacobian in the world, shape (3, nv).
        jacr: Its rotational Jacobian, shape (3, nv).
        dofs: The leg's 6 ``qvel`` addresses, hip to ankle.
        columns: Their rows in ``out``, shape (6,).
        length_share: The sole's vertical move per unit ``Δz`` (-0.5 right, +0.5 left).
        work: Scratch, shape (6, 9).
        out: The sensitivity, shape (k, 3); the leg's rows written (not finite where the
            leg's Jacobian is singular: a straight knee).
    """
    for row in range(6):
        for col in range(6):
            source = jacp if row < 3 else jacr
            work[row, col] = source[row % 3, dofs[col]]
        for col in range(3):
            work[row, 6 + col] = 0.0
    work[0, 6] = -1.0
    work[1, 7] = -1.0
    work[2, 8] = length_share
    for pivot in range(6):
        best = pivot
        for row in range(pivot + 1, 6):
            if abs(work[row, pivot]) > abs(work[best, pivot]):
                best = row
        if best != pivot:
            for col in range(9):
                work[pivot, col], work[best, col] = work[best, col], work[pivot, col]
        for row in range(pivot + 1, 6):
            factor = work[row, pivot] / work[pivot, pivot]
            for col in range(pivot, 9):
                work[row, col] -= factor * work[pivot, col]
    for row in range(5, -1, -1):
        for col in range(3):
            value = work[row, 6 + col]
            for inner in range(row + 1, 6):
                value -= work[row, inner] * out[columns[inner], col]
            out[columns[row], col] = value / work[row, row]


@compiled
def sole_normal_loads(
    geom: NDArray[np.int32],
    dim: NDArray[np.int32],
    efc_address: NDArray[np.int32],
    efc_force: Array,
    elliptic: bool,
    soles: NDArray[np.intp],
    load: Array,
) -> None:
    """The floor's normal force on each sole, summed over its contacts, into ``load``.

    A contact's normal force is its first constraint force with elliptic cones, and the sum
    of its ``2 (dim - 1)`` pyramid edges' forces with pyramidal ones (each edge's direction
    has a unit normal component; one row for a frictionless contact), as
    ``mj_contactForce`` decodes it.

    Args:
        geom: The two geoms of each contact, shape (c, 2).
        dim: Each contact's dimension, shape (c,).
        efc_address: Each contact's first constraint row (-1: none), shape (c,).
        efc_force: The constraint forces (``data.efc_force``).
        elliptic: Whether the model's cones are elliptic.
        soles: Geom ids of the soles, shape (s,).
        load: Normal force on each sole in [N], shape (s,); written.
    """
    for j in range(soles.shape[0]):
        load[j] = 0.0
    for i in range(geom.shape[0]):
        address = efc_address[i]
        if address < 0:
            continue
        if elliptic or dim[i] == 1:
            normal = efc_force[address]
        else:
            normal = 0.0
            for row in range(2 * (dim[i] - 1)):
                normal += efc_force[address + row]
        g1, g2 = geom[i, 0], geom[i, 1]
        for j in range(soles.shape[0]):
            if soles[j] == g1 or soles[j] == g2:
                load[j] += normal


@compiled
def stabilizer_step(
    com: Array,
    com_ref: Array,
    share: Array,
    load: Array,
    xaxis: Array,
    ankle_joints: NDArray[np.intp],
    ankle_columns: NDArray[np.intp],
    sensitivity: Array,
    kp: Array,
    gains: Array,
    state: Array,
    bias: Array,
    out: Array,
    command: Array,
) -> None:
    """One period of the stabilizer: ``out = bias + k_p (S [Δc, Δz]) + ankle torques``.

    Args:
        com: The measured whole-body COM in [m], shape (>= 2,).
        com_ref: The period's planned COM (x, y) in [m], shape (2,).
        share: The period's planned share of the weight on each sole, shape (2,).
        load: The measured normal force on each sole in [N], shape (2,) (read only when
            both shares are positive).
        xaxis: Every joint's axis in the world (``data.xaxis``), shape (njnt, 3).
        ankle_joints: Joint ids of each leg's ankle joints, shape (2, a).
        ankle_columns: Their columns among the driven joints, shape (2, a).
        sensitivity: Joint reference change per unit pelvis shift x, y and leg length, in
            [rad/m], shape (k, 3).
        kp: The PD's proportional gains in [N·m/rad], shape (k,).
        gains: The packed gains (:data:`GAIN_ROWS`), shape (11,).
        state: The packed state (:data:`STATE_ROWS`), shape (8,); updated.
        bias: The outer layers' bias in [N·m], shape (k,).
        out: The bias with the stabilizer's torques in [N·m], shape (k,); written.
        command: ``Δp`` (x, y), ``Δc`` (x, y), ``Δz`` in [m], shape (5,); written.
    """
    rate_1_s, omega = gains[0], gains[1]
    zmp_limit, com_gain, integral_time, com_limit = gains[2], gains[3], gains[4], gains[5]
    load_rate, load_decay, filter_share, dt, weight = (
        gains[6],
        gains[7],
        gains[8],
        gains[9],
        gains[10],
    )
    # Anti-windup: the integral never asks for more than the shift's bound.
    bound = com_limit * integral_time
    for axis in range(2):
        error = com[axis] - com_ref[axis]
        if state[7] > 0.0:
            difference = (error - state[axis]) / dt
            state[2 + axis] += filter_share * (difference - state[2 + axis])
        state[axis] = error
        state[4 + axis] = min(max(state[4 + axis] + dt * error, -bound), bound)
        # dcm_zmp_shift, bounded
        shift = (1.0 + rate_1_s / omega) * (error + state[2 + axis] / omega)
        command[axis] = min(max(shift, -zmp_limit), zmp_limit)
        # com_shift
        pelvis = -(com_gain * error + state[4 + axis] / integral_time)
        command[2 + axis] = min(max(pelvis, -com_limit), com_limit)
    state[7] = 1.0
    share_error = 0.0
    if share[0] > 0.0 and share[1] > 0.0:
        total = load[0] + load[1]
        if total > 0.0:
            share_error = (share[0] - load[0] / total) - (share[1] - load[1] / total)
    # load_length_rate
    state[6] += dt * (load_rate * share_error - state[6] / load_decay)
    command[4] = state[6]
    for j in range(out.shape[0]):
        move = (
            sensitivity[j, 0] * command[2]
            + sensitivity[j, 1] * command[3]
            + sensitivity[j, 2] * command[4]
        )
        out[j] = kp[j] * move
    for side in range(2):
        force = share[side] * weight
        if force <= 0.0:
            continue
        moment_x, moment_y = command[1] * force, -command[0] * force
        for a in range(ankle_joints.shape[1]):
            joint = ankle_joints[side, a]
            column = ankle_columns[side, a]
            out[column] -= xaxis[joint, 0] * moment_x + xaxis[joint, 1] * moment_y
    for j in range(out.shape[0]):
        out[j] += bias[j]
