"""Gravity and inertia that each joint carries, for the joint-level plant.

The robot hangs with its pelvis held upright (seed 000 tests planar6 hung on a track, Fig.
6.1; no contacts here), so each joint carries the links below it. A leg is a chain of links
from the pelvis down; link p turns by the absolute angle φ_p = Σ_{j<=p} s_j q_j (+ φ0) about
the joint axes (all parallel in a plane). In plane coordinates (h, z), h horizontal with a
positive turn moving a hanging point to +h, gravity on the links below joint j gives the
torque about its axis::

    τ_j = -g Σ_{p>=j} (a_p cos φ_p + b_p sin φ_p),
    a_p = M_p v_h,p + m_p c_h,p,   b_p = -(M_p v_z,p + m_p c_z,p),

where v_p is the vector from joint p to joint p+1 and c_p the link's COM, both in the link's
frame, m_p its mass and M_p the mass of the links below it. It is linear in the sines and
cosines, so the plant evaluates it for all joints with a reverse cumulative sum. The torque
on the joint variable is ``s_j τ_j``.

The joints are decoupled in inertia (a joint-level model): each joint sees the inertia of
the links below it about its axis at a nominal posture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError

__all__ = ["GRAVITY_M_S2", "ChainLink", "JointLoads", "chain_loads"]

Array = NDArray[np.float64]

GRAVITY_M_S2 = 9.81


@dataclass(frozen=True)
class ChainLink:
    """One link of a hanging chain, below the joint that turns it.

    Attributes:
        joint: Column of the joint that turns this link relative to the one above.
        sign: Rotation of the link = sign * joint angle (±1).
        next_h_m: Vector to the next joint, horizontal part in [m], link frame.
        next_z_m: Vector to the next joint, vertical part in [m] (negative: downward).
        com_h_m: COM of the link, horizontal part in [m], link frame.
        com_z_m: COM of the link, vertical part in [m].
        mass_kg: Mass in [kg], >= 0.
        inertia_kgm2: Inertia about its COM and the joint axis in [kg·m²], >= 0.
        offset_rad: Constant angle added to the link's absolute angle in [rad].
    """

    joint: int
    sign: float
    next_h_m: float
    next_z_m: float
    com_h_m: float
    com_z_m: float
    mass_kg: float
    inertia_kgm2: float = 0.0
    offset_rad: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass_kg) and self.mass_kg >= 0.0):
            raise ValidationError("link mass_kg", self.mass_kg, "a mass >= 0 kg")
        if not (math.isfinite(self.inertia_kgm2) and self.inertia_kgm2 >= 0.0):
            raise ValidationError("link inertia_kgm2", self.inertia_kgm2, "an inertia >= 0")


@dataclass(frozen=True)
class JointLoads:
    """Gravity (a function of the joint angles) and inertia of every joint's load.

    Attributes:
        joints: Joint names, length k.
        inertia_kgm2: Load inertia about each joint in [kg·m²], shape (k,).
        chains: The hanging chains (one per leg and plane), links from the pelvis down.
        gravity_m_s2: Gravitational acceleration in [m/s²].
    """

    joints: tuple[str, ...]
    inertia_kgm2: Array
    chains: tuple[tuple[ChainLink, ...], ...]
    gravity_m_s2: float = GRAVITY_M_S2

    @property
    def has_gravity(self) -> bool:
        """Whether any link has mass (else the gravity torque is zero everywhere)."""
        return any(link.mass_kg > 0.0 for chain in self.chains for link in chain)

    @cached_property
    def _gravity_model(self) -> tuple[Array, Array, Array, Array, Array]:
        """(S, φ0, a, b, U): φ = q Sᵀ + φ0 and τ = (a cos φ + b sin φ) Uᵀ for all links."""
        k = len(self.joints)
        links = [link for chain in self.chains for link in chain]
        select = np.zeros((len(links), k))
        collect = np.zeros((k, len(links)))
        a_all: list[float] = []
        b_all: list[float] = []
        row = 0
        for chain in self.chains:
            a, b = _chain_coefficients(chain)
            a_all.extend(a)
            b_all.extend(b)
            for p, link in enumerate(chain):
                # φ_p = Σ_{j<=p} s_j q_j; τ_j = -g s_j Σ_{p>=j} terms_p.
                for above in chain[: p + 1]:
                    select[row + p, above.joint] += above.sign
                for below in range(p, len(chain)):
                    collect[link.joint, row + below] += -self.gravity_m_s2 * link.sign
            row += len(chain)
        offsets = np.array([link.offset_rad for link in links])
        return select.T.copy(), offsets, np.array(a_all), np.array(b_all), collect.T.copy()

    def gravity_torque(self, q_rad: ArrayLike) -> Array:
        """Gravity torque on each joint variable in [N·m], shape like ``q_rad`` (..., k).

        Args:
            q_rad: Joint angles in [rad], shape (..., k).
        """
        select_t, offsets, a, b, collect_t = self._gravity_model
        phi = np.asarray(q_rad, dtype=float) @ select_t + offsets
        result: Array = (a * np.cos(phi) + b * np.sin(phi)) @ collect_t
        return result


def _chain_coefficients(chain: tuple[ChainLink, ...]) -> tuple[Array, Array]:
    masses = np.array([link.mass_kg for link in chain])
    below = np.concatenate((np.cumsum(masses[::-1])[::-1][1:], [0.0]))
    a = np.array(
        [mb * lk.next_h_m + lk.mass_kg * lk.com_h_m for mb, lk in zip(below, chain, strict=True)]
    )
    b = np.array(
        [-(mb * lk.next_z_m + lk.mass_kg * lk.com_z_m) for mb, lk in zip(below, chain, strict=True)]
    )
    return a, b


def _chain_inertia(chain: tuple[ChainLink, ...], q: Array, k: int) -> Array:
    """Inertia of the links below each joint of the chain about its axis, at posture q."""
    out = np.zeros(k)
    phi = np.cumsum(q[[lk.joint for lk in chain]] * [lk.sign for lk in chain])
    phi = phi + np.array([lk.offset_rad for lk in chain])

    def rotate(h: float, z: float, angle: float) -> Array:
        return np.array(
            [h * math.cos(angle) - z * math.sin(angle), h * math.sin(angle) + z * math.cos(angle)]
        )

    joints_at = [np.zeros(2)]
    for link, angle in zip(chain, phi, strict=True):
        joints_at.append(joints_at[-1] + rotate(link.next_h_m, link.next_z_m, angle))
    coms = [
        joints_at[p] + rotate(link.com_h_m, link.com_z_m, phi[p]) for p, link in enumerate(chain)
    ]
    for j, link_j in enumerate(chain):
        for p in range(j, len(chain)):
            arm = coms[p] - joints_at[j]
            out[link_j.joint] += chain[p].inertia_kgm2 + chain[p].mass_kg * float(arm @ arm)
    return out


def chain_loads(
    joints: tuple[str, ...], chains: tuple[tuple[ChainLink, ...], ...], q_nominal: Array
) -> JointLoads:
    """The loads of a robot's legs as chains of links, inertias taken at a nominal posture.

    Args:
        joints: Joint names, in the order of the joint arrays.
        chains: Each leg (or each plane of a leg) from the pelvis down.
        q_nominal: Joint angles of the nominal posture in [rad], shape (k,).
    """
    inertia = np.zeros(len(joints))
    for chain in chains:
        inertia += _chain_inertia(chain, q_nominal, len(joints))
    return JointLoads(joints, inertia, chains)
