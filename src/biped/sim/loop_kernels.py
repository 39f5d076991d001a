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

__all__ = [
    "CONDUCTANCE",
    "DECAY",
    "EMF",
    "MEAN",
    "SPAN",
    "TORQUE_PER_AMP",
    "armature_substep",
    "body_sample",
    "bounded_voltage",
    "contact_summary",
    "duty_voltage",
    "hull_margin",
    "period_end",
    "sole_contact_sample",
    "sole_loads",
    "voltage_pid",
]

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


# Rows of the plant's per-joint constants (one argument instead of six: a compiled call
# costs about a tenth of a microsecond per array it is given).
EMF, SPAN, CONDUCTANCE, MEAN, DECAY, TORQUE_PER_AMP = range(6)
"""Rows of ``motor`` in :func:`armature_substep`."""


@_compiled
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


@_compiled
def bounded_voltage(commands: Array, bound_v: float, volts: Array) -> None:
    """Voltage commands clipped to ``± bound_v`` (``np.clip``), into ``volts``.

    Args:
        commands: Commanded voltages in [V], shape (k,).
        bound_v: The bound in [V], > 0.
        volts: The bounded voltages in [V], shape (k,); written.
    """
    for j in range(volts.shape[0]):
        volts[j] = min(max(commands[j], -bound_v), bound_v)


@_compiled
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


@_compiled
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


@_compiled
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
) -> None:
    """One period of a voltage PID with conditional anti-windup (:class:`VoltagePID`).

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
    """
    biased = bias_v.shape[0] > 0
    for j in range(out.shape[0]):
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


@_compiled
def _normal_forces(efc_address: NDArray[np.int32], efc_force: Array, normal: Array) -> None:
    """Elliptic cones: a contact's normal force is its first constraint force (0 when the
    contact has none), as ``np.where(address >= 0, force[max(address, 0)], 0)``."""
    for i in range(efc_address.shape[0]):
        a = efc_address[i]
        normal[i] = efc_force[a] if a >= 0 else 0.0


@_compiled
def sole_contact_sample(
    geom: NDArray[np.int32],
    pos: Array,
    dist: Array,
    efc_address: NDArray[np.int32],
    efc_force: Array,
    direct: bool,
    normal: Array,
    soles: NDArray[np.intp],
    floor: int,
    along_x: bool,
    points: Array,
    hull: Array,
    cop: Array,
    result: Array,
) -> int:
    """The floor's contacts with the soles at one sample (:class:`SoleContactLog`).

    :func:`contact_summary`, then the centre of pressure and its margin in the contact
    polygon of :func:`biped.sim.free_support.support_margin_m` (on the contacts' x range when
    ``along_x``, else on their convex hull by :func:`hull_margin`), both NaN in the air (a
    total normal force of 1e-6 N or less, or no point with a positive one).

    Args:
        geom: The two geoms of each contact, shape (c, 2).
        pos: Contact positions in [m], shape (c, 3).
        dist: Contact distances in [m] (negative: penetration), shape (c,).
        efc_address: Each contact's first constraint row (-1: none), shape (c,).
        efc_force: The constraint forces (``data.efc_force``).
        direct: Elliptic cones: the normal forces are read from ``efc_force``.
        normal: Normal force of each contact in [N], shape (>= c,): written when ``direct``,
            else given.
        soles: Geom ids of the soles.
        floor: Geom id of the floor.
        along_x: The margin along x alone.
        points: Scratch for the sole contact points, shape (>= c, 2).
        hull: Scratch for their hull, shape (>= 2 c + 1, 2).
        cop: Centre of pressure (x, y) in [m], shape (2,); written.
        result: :func:`contact_summary`'s five figures, then the margin in [m] (NaN when
            left to the caller), shape (6,); written.

    Returns:
        0, or the number of sole contact points (in ``points``) when their hull has fewer
        than three vertices: the margin on a segment or a point is left to the caller
        (:func:`biped.sim.free_support.support_margin_m`).
    """
    if direct:
        _normal_forces(efc_address, efc_force, normal)
    count = contact_summary(geom, pos, dist, normal, soles, floor, points, result)
    result[5] = math.nan
    if not (result[0] > 1e-6 and count):
        cop[0] = math.nan
        cop[1] = math.nan
        return 0
    cop[0] = result[1]
    cop[1] = result[2]
    if along_x:
        low = points[0, 0]
        high = points[0, 0]
        for i in range(1, count):
            low = min(low, points[i, 0])
            high = max(high, points[i, 0])
        result[5] = min(cop[0] - low, high - cop[0])
        return 0
    if count >= 3:
        result[5] = hull_margin(points, count, cop[0], cop[1], hull)
        if math.isfinite(result[5]):
            return 0
    return count


@_compiled
def sole_loads(
    geom: NDArray[np.int32],
    efc_address: NDArray[np.int32],
    efc_force: Array,
    direct: bool,
    normal: Array,
    soles: NDArray[np.intp],
    load: Array,
) -> None:
    """Add each contact's normal force to the load of the soles it touches
    (:class:`SoleLoadLog`), contact by contact.

    Args:
        geom: The two geoms of each contact, shape (c, 2).
        efc_address: Each contact's first constraint row (-1: none), shape (c,).
        efc_force: The constraint forces (``data.efc_force``).
        direct: Elliptic cones: the normal forces are read from ``efc_force``.
        normal: Normal force of each contact in [N], shape (>= c,): written when ``direct``,
            else given.
        soles: Geom ids of the soles, shape (s,).
        load: Normal force on each sole in [N], shape (s,); added to.
    """
    if direct:
        _normal_forces(efc_address, efc_force, normal)
    for i in range(geom.shape[0]):
        g1, g2 = geom[i, 0], geom[i, 1]
        for j in range(soles.shape[0]):
            if soles[j] == g1 or soles[j] == g2:
                load[j] += normal[i]


@_compiled
def body_sample(
    xpos: Array,
    qpos: Array,
    subtree_com: Array,
    bodies: NDArray[np.intp],
    qpos_index: NDArray[np.intp],
    com_body: int,
    all_m: Array,
    chosen_m: Array,
    chosen_qpos: Array,
    com_m: Array,
) -> None:
    """Copy where the bodies are at one sample (:class:`BodyLog`).

    Args:
        xpos: World position of every body in [m] (``data.xpos``), shape (nbody, 3).
        qpos: The model's generalised positions (``data.qpos``).
        subtree_com: Each body's subtree centre of mass in [m] (``data.subtree_com``).
        bodies: Ids of the bodies logged on their own, shape (b,).
        qpos_index: ``qpos`` addresses logged, shape (a,).
        com_body: Body whose subtree's centre of mass is logged; none when negative.
        all_m: ``xpos``, shape (nbody, 3); written.
        chosen_m: ``xpos[bodies]``, shape (b, 3); written.
        chosen_qpos: ``qpos[qpos_index]``, shape (a,); written.
        com_m: ``subtree_com[com_body]``, shape (3,); written when ``com_body >= 0``.
    """
    for b in range(xpos.shape[0]):
        for axis in range(3):
            all_m[b, axis] = xpos[b, axis]
    for i in range(bodies.shape[0]):
        for axis in range(3):
            chosen_m[i, axis] = xpos[bodies[i], axis]
    for i in range(qpos_index.shape[0]):
        chosen_qpos[i] = qpos[qpos_index[i]]
    if com_body >= 0:
        for axis in range(3):
            com_m[axis] = subtree_com[com_body, axis]
