"""Trajectories on a uniform time grid, carried as small frozen dataclasses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError

__all__ = ["JointTrajectory"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class JointTrajectory:
    """Joint angles, velocities and accelerations over a uniform time grid.

    Attributes:
        t: Sample times in [s], shape (n,), uniformly spaced.
        q: Joint angles in [rad], shape (n, k).
        dq: Joint velocities in [rad/s], shape (n, k).
        ddq: Joint accelerations in [rad/s²], shape (n, k).
        joints: Joint names, length k.
    """

    t: Array
    q: Array
    dq: Array
    ddq: Array
    joints: tuple[str, ...]

    def __post_init__(self) -> None:
        n, k = self.t.shape[0], len(self.joints)
        for name in ("q", "dq", "ddq"):
            if getattr(self, name).shape != (n, k):
                raise ValidationError(name, getattr(self, name).shape, f"shape ({n}, {k})")
        if n >= 2:
            step = np.diff(self.t)
            if not np.allclose(step, step[0], rtol=1e-9, atol=1e-12) or step[0] <= 0:
                raise ValidationError("t", "non-uniform grid", "uniformly increasing sample times")

    @property
    def dt_s(self) -> float:
        """Sample period in [s]."""
        return float(self.t[1] - self.t[0])
