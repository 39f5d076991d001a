"""Helpers shared by the free walks (spatial10, planar6): floor contacts and the stance wrench.

- :func:`sole_contacts`: centre of pressure of the floor's normal forces on the soles, its
  margin inside the actual contact polygon, the deepest sole penetration, and whether
  anything but a sole touches the floor;
- :func:`foot_slip_m`: horizontal drift of a foot while the plan has it on the ground;
- :func:`joint_torques_on_stance`: the joint torques of a planned floating-base motion once
  the floor, through the stance feet, supplies the base's share of the generalised force.

Stance wrench: the inverse dynamics of a planned motion gives the generalised force ``f`` it
needs; its first ``n_base`` components act on the unactuated base and must come from the
floor. With the stacked Jacobians J of the stance feet (rows: each foot's wrench components),
the foot wrenches F solve ``J_baseᵀ F = f_base``; among the solutions the one of least
weighted norm ``Σ F_i² / w_i`` is taken (the weights split the load between the feet), and
the joints supply the rest: ``τ = f_joints - J_jointsᵀ F``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.gait.footsteps import signed_distance_to_polygon
from biped.sim.monitor_kernels import contact_summary, hull_margin

__all__ = [
    "ContactReader",
    "SoleContacts",
    "foot_slip_m",
    "joint_torques_on_stance",
    "sole_contacts",
    "support_margin_m",
]

Array = NDArray[np.float64]


class SoleContacts(NamedTuple):
    """The floor's contacts with the soles at one instant.

    Attributes:
        cop: Centre of pressure (x, y) in [m]; NaN in the air.
        support_margin_m: Signed distance of the centre of pressure to the boundary of the
            actual contact polygon in [m] (positive inside; NaN in the air). See
            :func:`support_margin_m`.
        depth_m: Deepest sole penetration in [m].
        other: Whether a geom other than a sole touches the floor.
    """

    cop: Array
    support_margin_m: float
    depth_m: float
    other: bool


def support_margin_m(points: Array, cop: Array, along_x: bool = False) -> float:
    """Signed distance of a centre of pressure to the boundary of the contact polygon.

    The contact polygon is the convex hull of the points where a sole touches the floor with
    a positive normal force: the support the robot actually has, not the one its plan assumed.
    A foot on one edge gives a polygon of no area, and a margin of at most zero.

    Args:
        points: Contact points (x, y) in [m], shape (k, 2), k >= 1.
        cop: Centre of pressure (x, y) in [m], shape (2,).
        along_x: Measure along x alone (a robot that cannot fall sideways): the margin is
            the distance to the nearer end of the contacts' x range.

    Returns:
        The margin in [m], positive inside.
    """
    if along_x:
        x = points[:, 0]
        return float(min(cop[0] - x.min(), x.max() - cop[0]))
    count = points.shape[0]
    if count >= 3:
        points = np.ascontiguousarray(points, dtype=float)
        hull = np.empty((2 * count + 1, 2))
        margin = hull_margin(points, count, float(cop[0]), float(cop[1]), hull)
        if math.isfinite(margin):
            return float(margin)
    # A segment (or a point): the two contacts farthest apart; on it the margin is zero.
    gaps = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    i, j = np.unravel_index(int(np.argmax(gaps)), gaps.shape)
    if gaps[i, j] < 1e-12:
        return -float(np.linalg.norm(cop - points[0]))
    return float(signed_distance_to_polygon(cop, points[[i, j]]))


class ContactReader:
    """Reads the floor's contacts with the soles of one model, with buffers made once.

    Args:
        model: The compiled model.
        soles: Geom ids of the soles.
        floor: Geom id of the floor.
    """

    def __init__(self, model: mujoco.MjModel, soles: tuple[int, ...], floor: int) -> None:
        self.model = model
        self.soles = np.array(soles, dtype=np.intp)
        self.floor = int(floor)
        # Elliptic cones: a contact's normal force is its first constraint force.
        self._direct = int(model.opt.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)
        self._result = np.zeros(5)
        self._points = np.zeros((0, 2))
        self._wrench = np.zeros(6)

    def normal_forces(self, data: mujoco.MjData) -> Array:
        """Normal force of each active contact in [N], shape (ncon,)."""
        contact = data.contact
        if self._direct:
            address = contact.efc_address
            force = data.efc_force
            normal: Array = np.where(address >= 0, force[np.maximum(address, 0)], 0.0)
            return normal
        normal = np.empty(data.ncon)
        for i in range(data.ncon):
            mujoco.mj_contactForce(self.model, data, i, self._wrench)
            normal[i] = self._wrench[0]
        return normal

    def read(self, data: mujoco.MjData, along_x: bool = False) -> SoleContacts:
        """The contacts at this instant (see :func:`sole_contacts`).

        Args:
            data: The model's state, after a step or ``mj_forward``.
            along_x: The margin along x alone (see :func:`support_margin_m`).
        """
        contact = data.contact
        ncon = data.ncon
        if self._points.shape[0] < ncon:
            self._points = np.zeros((2 * ncon, 2))
        result = self._result
        count = contact_summary(
            contact.geom,
            contact.pos,
            contact.dist,
            self.normal_forces(data),
            self.soles,
            self.floor,
            self._points,
            result,
        )
        if result[0] > 1e-6 and count:
            cop = result[1:3].copy()
            margin = support_margin_m(self._points[:count], cop, along_x)
        else:
            cop, margin = np.full(2, np.nan), math.nan
        return SoleContacts(cop, margin, float(result[3]), bool(result[4]))


def sole_contacts(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    soles: tuple[int, ...],
    floor: int,
    along_x: bool = False,
) -> SoleContacts:
    """Centre of pressure on the floor and its margin, deepest penetration, other contacts.

    Args:
        model: The compiled model.
        data: Its state, after a step or ``mj_forward``.
        soles: Geom ids of the soles.
        floor: Geom id of the floor.
        along_x: The margin along x alone (see :func:`support_margin_m`).

    Returns:
        The contacts at this instant.
    """
    return ContactReader(model, soles, floor).read(data, along_x)


def foot_slip_m(feet: Array, on_ground: NDArray[np.bool_] | Array) -> float:
    """Largest horizontal drift of a foot within each stretch the plan has it down, in [m].

    Args:
        feet: Foot (ankle) positions in [m], shape (m, f, 3) or (m, f, 2).
        on_ground: Whether the plan has each foot down, shape (m, f).
    """
    worst = 0.0
    for foot in range(feet.shape[1]):
        down = on_ground[:, foot]
        edges = np.flatnonzero(np.diff(np.concatenate([[0], down.astype(int), [0]])))
        for start, end in zip(edges[::2], edges[1::2], strict=True):
            xy = feet[start:end, foot, :2]
            if xy.shape[0] > 1:
                worst = max(worst, float(np.linalg.norm(xy - xy[0], axis=1).max()))
    return worst


def joint_torques_on_stance(
    needed: Array, jacobians: list[Array], shares: list[float], n_base: int
) -> Array:
    """Generalised force left to the joints once the stance feet carry the base (module notes).

    Args:
        needed: Generalised force of the planned motion (``qfrc_inverse``), shape (nv,).
        jacobians: Per stance foot, the Jacobian of its wrench components, (r, nv) each.
        shares: Per stance foot, its share of the load (> 0).
        n_base: Number of leading base coordinates the floor must supply.

    Returns:
        ``needed - Jᵀ F``, shape (nv,): zero (to rounding) on the base coordinates.
    """
    jac = np.vstack(jacobians)
    weight = np.concatenate(
        [np.full(j.shape[0], share) for j, share in zip(jacobians, shares, strict=True)]
    )
    base = jac[:, :n_base].T  # (n_base, rows)
    gram = (base * weight) @ base.T
    wrench = weight * (base.T @ np.linalg.solve(gram, needed[:n_base]))
    out: Array = needed - jac.T @ wrench
    return out
