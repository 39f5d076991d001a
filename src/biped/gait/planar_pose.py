"""The task-space pose of a planar biped: hip, trunk and both feet in the sagittal plane.

Positions are (x, z) in the world (x forward, z up); pitches are rotations about +y by the
right-hand rule, so a positive pitch turns a downward-pointing link backward (-x) and lifts
the heel of a foot, and tilts an upright trunk forward. This module needs numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError

__all__ = ["PlanarPose"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PlanarPose:
    """Task-space pose of a planar biped (or its rates), each field over n samples.

    Positions in [m] (x, z columns), pitches in [rad]; for rates, [m/s] and [rad/s] and so on.

    Attributes:
        hip_xz: Hip joint position (both hips, seen from the side), shape (n, 2).
        trunk_pitch: Trunk pitch, 0 upright, shape (n,).
        right_ankle_xz: Right ankle joint, shape (n, 2).
        right_foot_pitch: Right foot pitch, shape (n,).
        left_ankle_xz: Left ankle joint, shape (n, 2).
        left_foot_pitch: Left foot pitch, shape (n,).
    """

    hip_xz: Array
    trunk_pitch: Array
    right_ankle_xz: Array
    right_foot_pitch: Array
    left_ankle_xz: Array
    left_foot_pitch: Array

    def __post_init__(self) -> None:
        n = self.trunk_pitch.shape[0]
        for name in ("hip_xz", "right_ankle_xz", "left_ankle_xz"):
            if getattr(self, name).shape != (n, 2):
                raise ValidationError(name, getattr(self, name).shape, f"shape ({n}, 2)")
        for name in ("right_foot_pitch", "left_foot_pitch"):
            if getattr(self, name).shape != (n,):
                raise ValidationError(name, getattr(self, name).shape, f"shape ({n},)")

    def __len__(self) -> int:
        return int(self.trunk_pitch.shape[0])
