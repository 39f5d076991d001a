"""Compiled per-sample pieces of a closed loop around MuJoCo's physics step.

A MuJoCo step of a small robot costs tens of microseconds; a dozen numpy calls on arrays of
ten joints cost as much again. What must run every sample (a recursion: the armature
current, a PID's integral, the contact reading a fall detector needs) is compiled here by
numba (LLVM), cached on disk, and written element by element in the very order of the
numpy expressions it replaces, without fast-math, so that the numbers are the same to the
last bit. Where numba is not installed the kernels run as plain Python (the same numbers,
slower).

Every kernel writes into arrays its caller allocates.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

__all__ = ["armature_substep", "contact_summary", "hull_margin", "voltage_pid"]

Array = NDArray[np.float64]
_F = TypeVar("_F", bound=Callable[..., Any])

try:
    import numba

    def _compiled(function: _F) -> _F:
        """Compile ``function`` with numba, cached on disk next to this module."""
        return cast(_F, numba.njit(cache=True, nogil=True)(function))

except ImportError:  # pragma: no cover - numba is a dependency

    def _compiled(function: _F) -> _F:
        """Without numba the kernels run as plain Python."""
        return function


@_compiled
def armature_substep(
    volts: Array,
    qvel: Array,
    dofs: NDArray[np.intp],
    emf: Array,
    span: Array,
    limited: bool,
    conductance: Array,
    mean: Array,
    decay: Array,
    torque_per_amp: Array,
    current: Array,
    ctrl: Array,
    ctrls: NDArray[np.intp],
    applied: Array,
) -> None:
    """One physics step of the armature currents (:mod:`biped.sim.mujoco_plant`).

    Writes the step's mean motor torque into ``ctrl[ctrls]``, the current at the step's end
    into ``current`` and the voltage the bridge applies into ``applied``.

    Args:
        volts: Commanded voltages in [V], shape (k,).
        qvel: The model's generalised velocities (``data.qvel``).
        dofs: ``qvel`` address of each joint, shape (k,).
        emf: Back-EMF constant per joint speed in [V·s/rad], shape (k,).
        span: Half-width of the current-limit voltage window ``R i_max`` in [V], (k,).
        limited: Whether the current limit applies.
        conductance: 1 / R in [S], shape (k,).
        mean: Mean of the current's decay over a step, shape (k,).
        decay: Decay of the current over a step, shape (k,).
        torque_per_amp: η N K in [N·m/A], shape (k,).
        current: Armature currents in [A], shape (k,); updated.
        ctrl: The model's actuator inputs (``data.ctrl``); written.
        ctrls: ``ctrl`` address of each joint, shape (k,).
        applied: Voltage applied in [V], shape (k,); written.
    """
    for j in range(current.shape[0]):
        back_emf = emf[j] * qvel[dofs[j]]
        v = volts[j]
        if limited:
            v = min(max(v, back_emf - span[j]), back_emf + span[j])
        steady = (v - back_emf) * conductance[j]
        change = current[j] - steady
        ctrl[ctrls[j]] = (steady + change * mean[j]) * torque_per_amp[j]
        current[j] = steady + change * decay[j]
        applied[j] = v


@_compiled
def voltage_pid(
    q_ref: Array,
    dq_ref: Array,
    q: Array,
    v_ff: Array,
    kp: Array,
    kd: Array,
    ki: Array,
    dt_s: float,
    bound_v: float,
    integral: Array,
    previous: Array,
    started: bool,
    out: Array,
) -> None:
    """One period of a voltage PID with conditional anti-windup (:class:`VoltagePID`).

    Args:
        q_ref: Desired angles in [rad], shape (k,).
        dq_ref: Desired speeds in [rad/s], shape (k,).
        q: Measured angles in [rad], shape (k,).
        v_ff: Feed-forward voltages in [V], shape (k,).
        kp: Proportional gains in [V/rad], shape (k,).
        kd: Derivative gains in [V·s/rad], shape (k,).
        ki: Integral gains in [V/(rad·s)], shape (k,).
        dt_s: Control period in [s].
        bound_v: Output bound ± in [V].
        integral: Integrated error in [rad·s], shape (k,); updated.
        previous: The previous measurement in [rad], shape (k,); set to ``q``.
        started: Whether ``previous`` holds a measurement (else the speed is ``dq_ref``).
        out: Bounded voltages in [V], shape (k,); written.
    """
    for j in range(out.shape[0]):
        speed = (q[j] - previous[j]) / dt_s if started else dq_ref[j]
        previous[j] = q[j]
        error = q_ref[j] - q[j]
        candidate = integral[j] + error * dt_s
        raw = v_ff[j] + kp[j] * error + kd[j] * (dq_ref[j] - speed) + ki[j] * candidate
        pushing_out = (raw > bound_v and error > 0.0) or (raw < -bound_v and error < 0.0)
        if not pushing_out:
            integral[j] = candidate
        out[j] = min(max(raw, -bound_v), bound_v)


@_compiled
def contact_summary(
    geom: NDArray[np.int32],
    pos: Array,
    dist: Array,
    normal: Array,
    soles: NDArray[np.intp],
    floor: int,
    points: Array,
    result: Array,
) -> int:
    """Centre of pressure of the floor on the soles, deepest sole, other floor contacts.

    Args:
        geom: The two geoms of each contact, shape (c, 2).
        pos: Contact positions in [m], shape (c, 3).
        dist: Contact distances in [m] (negative: penetration), shape (c,).
        normal: Normal force of each contact in [N], shape (c,).
        soles: Geom ids of the soles.
        floor: Geom id of the floor.
        points: Where the sole contacts with a positive normal force are written (x, y) in
            [m], shape (>= c, 2).
        result: Written: total normal force [N], centre of pressure x, y (moment over force,
            before the test for a load) [m], deepest penetration [m], 1.0 when a geom other
            than a sole touches the floor (else 0.0); shape (5,).

    Returns:
        The number of points written.
    """
    total = 0.0
    mx = 0.0
    my = 0.0
    deepest = 0.0
    other = False
    count = 0
    for i in range(geom.shape[0]):
        g1, g2 = geom[i, 0], geom[i, 1]
        if g1 != floor and g2 != floor:
            continue
        sole = False
        for s in soles:
            if g1 == s or g2 == s:
                sole = True
        if not sole:
            other = True
            continue
        f = normal[i]
        total += f
        mx += f * pos[i, 0]
        my += f * pos[i, 1]
        depth = -dist[i]
        if depth > deepest:
            deepest = depth
        if f > 0.0:
            points[count, 0] = pos[i, 0]
            points[count, 1] = pos[i, 1]
            count += 1
    result[0] = total
    result[1] = mx / total if total != 0.0 else math.nan
    result[2] = my / total if total != 0.0 else math.nan
    result[3] = deepest
    result[4] = 1.0 if other else 0.0
    return count


@_compiled
def hull_margin(points: Array, count: int, x: float, y: float, hull: Array) -> float:
    """Signed distance of (x, y) to the convex hull of ``points[:count]``, positive inside.

    The hull is found by the monotone chain (counter-clockwise, collinear points dropped);
    the distance is that of :func:`biped.gait.footsteps.signed_distance_to_polygon`,
    operation for operation.

    Args:
        points: Points (x, y) in [m], shape (>= count, 2).
        count: How many of them count.
        x: The point's x in [m].
        y: The point's y in [m].
        hull: Scratch of shape (>= 2 count + 1, 2).

    Returns:
        The margin in [m]; NaN when the hull has fewer than three vertices.
    """
    # Lexicographic (x, y): a stable sort on y, then on x.
    by_y = np.argsort(points[:count, 1] + 0.0, kind="mergesort")
    order = by_y[np.argsort(points[by_y, 0] + 0.0, kind="mergesort")]
    size = 0
    for sweep in range(2):
        base = size
        for step in range(count):
            i = order[step] if sweep == 0 else order[count - 1 - step]
            px, py = points[i, 0], points[i, 1]
            while size >= base + 2:
                ax, ay = hull[size - 2, 0], hull[size - 2, 1]
                bx, by = hull[size - 1, 0], hull[size - 1, 1]
                if (bx - ax) * (py - ay) - (by - ay) * (px - ax) > 0.0:
                    break
                size -= 1
            hull[size, 0] = px
            hull[size, 1] = py
            size += 1
        size -= 1  # the sweep's last point starts the next one
    if size < 3:
        return math.nan
    nearest2 = math.inf
    inside = True
    for v in range(size):
        ax, ay = hull[v, 0], hull[v, 1]
        w = v + 1 if v + 1 < size else 0
        ex, ey = hull[w, 0] - ax, hull[w, 1] - ay
        rx, ry = x - ax, y - ay
        along = (rx * ex + ry * ey) / (ex * ex + ey * ey)
        along = min(max(along, 0.0), 1.0)
        nx, ny = rx - along * ex, ry - along * ey
        d2 = nx * nx + ny * ny
        if d2 < nearest2:
            nearest2 = d2
        if not ex * ry - ey * rx >= 0.0:
            inside = False
    distance = math.sqrt(nearest2)
    return distance if inside else -distance
