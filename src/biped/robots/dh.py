"""Denavit-Hartenberg homogeneous transforms, vectorised over trajectories."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["dh_transform"]


def dh_transform(
    theta: ArrayLike, d: ArrayLike, a: ArrayLike, alpha: ArrayLike
) -> NDArray[np.float64]:
    """Transform from frame i-1 to frame i, ``Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α)``.

    This is eq. (3.1) of seed 000 (standard D-H convention). All arguments broadcast together.

    Args:
        theta: Joint angle about z_{i-1} in [rad].
        d: Offset along z_{i-1} in [m].
        a: Link length along x_i in [m].
        alpha: Link twist about x_i in [rad].

    Returns:
        Array of shape ``broadcast_shape + (4, 4)``.
    """
    theta, d, a, alpha = np.broadcast_arrays(
        np.asarray(theta, dtype=float),
        np.asarray(d, dtype=float),
        np.asarray(a, dtype=float),
        np.asarray(alpha, dtype=float),
    )
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    out = np.zeros((*theta.shape, 4, 4))
    out[..., 0, 0] = ct
    out[..., 0, 1] = -st * ca
    out[..., 0, 2] = st * sa
    out[..., 0, 3] = a * ct
    out[..., 1, 0] = st
    out[..., 1, 1] = ct * ca
    out[..., 1, 2] = -ct * sa
    out[..., 1, 3] = a * st
    out[..., 2, 1] = sa
    out[..., 2, 2] = ca
    out[..., 2, 3] = d
    out[..., 3, 3] = 1.0
    return out
