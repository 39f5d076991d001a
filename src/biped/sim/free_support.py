"""Helpers shared by the free walks (spatial10, planar6): floor contacts and the stance wrench.

- :func:`sole_contacts`: centre of pressure of the floor's normal forces on the soles, the
  deepest sole penetration, and whether anything but a sole touches the floor;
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

import mujoco
import numpy as np
from numpy.typing import NDArray

__all__ = ["foot_slip_m", "joint_torques_on_stance", "sole_contacts"]

Array = NDArray[np.float64]


def sole_contacts(
    model: mujoco.MjModel, data: mujoco.MjData, soles: tuple[int, ...], floor: int
) -> tuple[Array, float, bool]:
    """Centre of pressure on the floor, deepest sole penetration, other body on the floor.

    Args:
        model: The compiled model.
        data: Its state, after a step or ``mj_forward``.
        soles: Geom ids of the soles.
        floor: Geom id of the floor.

    Returns:
        (centre of pressure (x, y) in [m], NaN in the air; deepest penetration in [m]; whether
        a geom other than a sole touches the floor).
    """
    wrench = np.zeros(6)
    total, moment = 0.0, np.zeros(2)
    deepest = 0.0
    other = False
    for i in range(data.ncon):
        contact = data.contact[i]
        pair = (contact.geom1, contact.geom2)
        if floor not in pair:
            continue
        if not any(sole in pair for sole in soles):
            other = True
            continue
        mujoco.mj_contactForce(model, data, i, wrench)
        normal = wrench[0]
        total += normal
        moment += normal * contact.pos[:2]
        deepest = max(deepest, -float(contact.dist))
    cop = moment / total if total > 1e-6 else np.full(2, np.nan)
    return cop, deepest, other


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
