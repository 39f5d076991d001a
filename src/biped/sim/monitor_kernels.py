"""Compiled per-sample pieces of the episode's monitors (:mod:`biped.sim.monitors`): the
floor's contacts with the soles and the bodies' positions.

Compiled as the plant's and the controller's are (:mod:`biped.sim.loop_kernels`): element by
element in the order of the numpy expressions they replace, into arrays the caller
allocates.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from biped.sim.loop_kernels import compiled

__all__ = ["body_sample", "contact_summary", "hull_margin", "sole_contact_sample", "sole_loads"]

Array = NDArray[np.float64]


@compiled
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


@compiled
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


@compiled
def _normal_forces(efc_address: NDArray[np.int32], efc_force: Array, normal: Array) -> None:
    """Elliptic cones: a contact's normal force is its first constraint force (0 when the
    contact has none), as ``np.where(address >= 0, force[max(address, 0)], 0)``."""
    for i in range(efc_address.shape[0]):
        a = efc_address[i]
        normal[i] = efc_force[a] if a >= 0 else 0.0


@compiled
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


@compiled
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


@compiled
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
