"""planar6 parameters: the joint order, geometry and ranges (``planar6.toml``), task poses.

See :mod:`biped.robots.planar6` for the frames and angle conventions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import JointLimitError, ValidationError
from biped.gait.planar_pose import PlanarPose
from biped.params import (
    ParameterSet,
    Section,
    in_file_terms,
    load_data_file,
    merge_overrides,
)

__all__ = [
    "JOINTS",
    "PARAMETER_FILE",
    "Planar6Params",
    "Planar6Pose",
    "check_joint_limits",
    "shipped_parameters",
]

Array = NDArray[np.float64]

JOINTS: tuple[str, ...] = ("r_ankle", "r_knee", "r_hip", "l_hip", "l_knee", "l_ankle")
"""Joint order of every (n, 6) joint array."""

PARAMETER_FILE = "planar6.toml"
"""planar6's parameter file in ``biped/robots/data``: every number the robot's runs use."""


def shipped_parameters() -> ParameterSet:
    """planar6's parameters as shipped (no override)."""
    return ParameterSet.shipped(PARAMETER_FILE)


@dataclass(frozen=True)
class Planar6Params:
    """Geometry and joint ranges of planar6 (all lengths in [m], angles in [rad]).

    Attributes:
        l1: Right shank. l2: Right thigh. l3: Lateral hip offset. l4: Left thigh.
        l5: Left shank. l6: Hip joint to pelvis frame along the trunk (frames 4, 5 only).
        l_an: Ankle height above the sole. l_af: Ankle to toe. l_ab: Ankle to heel.
        knee_sign: +1 knee forward of the hip-ankle line, -1 behind it.
        lower: Lower joint limits in [rad], order :data:`JOINTS` (knees as ``knee_sign * q``).
        upper: Upper joint limits in [rad].
        sources: Where each value came from.
    """

    l1: float
    l2: float
    l3: float
    l4: float
    l5: float
    l6: float
    l_an: float
    l_af: float
    l_ab: float
    knee_sign: int = 1
    lower: tuple[float, ...] = (-math.pi / 2, 0.0, -math.pi / 2, -math.pi / 2, 0.0, -math.pi / 2)
    upper: tuple[float, ...] = (math.pi / 2,) * 6
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    _LENGTHS: ClassVar[tuple[str, ...]] = ("l1", "l2", "l4", "l5", "l_an", "l_af", "l_ab")

    def __post_init__(self) -> None:
        for name in self._LENGTHS:
            value = getattr(self, name)
            if not value > 0.0:
                raise ValidationError(f"geometry.{name}", value, "a length > 0 m")
        for name in ("l3", "l6"):
            if getattr(self, name) < 0.0:
                raise ValidationError(f"geometry.{name}", getattr(self, name), "a length >= 0 m")
        if self.knee_sign not in (1, -1):
            raise ValidationError("geometry.knee_sign", self.knee_sign, "+1 or -1")
        if len(self.lower) != 6 or len(self.upper) != 6:
            raise ValidationError("limits", (self.lower, self.upper), "six lower and upper limits")
        for joint, low, high in zip(JOINTS, self.lower, self.upper, strict=True):
            if not low < high:
                raise ValidationError(f"limits of {joint}", (low, high), "lower < upper")

    @property
    def l0(self) -> float:
        """Toe to ankle distance in [m], ``sqrt(l_an² + l_af²)`` (Table 4.1)."""
        return math.hypot(self.l_an, self.l_af)

    @property
    def alpha_r(self) -> float:
        """Angle of the toe-ankle line above the sole in [rad], ``atan(l_an / l_af)`` (3.13)."""
        return math.atan2(self.l_an, self.l_af)

    @classmethod
    def from_sections(cls, sections: dict[str, Section]) -> Planar6Params:
        """Build from parsed parameter-file sections (``geometry`` and ``limits``).

        Args:
            sections: Output of :func:`biped.params.load_data_file` (or of
                :func:`biped.params.merge_overrides`) for ``planar6.toml``.

        Raises:
            ValidationError: A value out of range, named by its file key and quoted as
                written.
        """
        try:
            return cls._from_sections(sections)
        except ValidationError as error:
            raise in_file_terms(error, sections) from None

    @classmethod
    def _from_sections(cls, sections: dict[str, Section]) -> Planar6Params:
        geometry, limits = sections["geometry"], sections["limits"]

        def get(section: Section, key: str) -> float:
            return section[key].value

        knee = (get(limits, "knee_flexion_min"), get(limits, "knee_flexion_max"))
        ankle = (get(limits, "ankle_min"), get(limits, "ankle_max"))
        hip = (get(limits, "hip_min"), get(limits, "hip_max"))
        ranges = (ankle, knee, hip, hip, knee, ankle)
        sources = {f"geometry.{k}": q.source for k, q in geometry.items()}
        sources.update({f"limits.{k}": q.source for k, q in limits.items()})
        knee_sign = get(geometry, "knee_sign")
        if knee_sign not in (1.0, -1.0):  # int() would turn 1.5 into 1 and NaN into an error
            raise ValidationError("geometry.knee_sign", knee_sign, "+1 or -1")
        return cls(
            **{name: get(geometry, name) for name in (*cls._LENGTHS, "l3", "l6")},
            knee_sign=int(knee_sign),
            lower=tuple(r[0] for r in ranges),
            upper=tuple(r[1] for r in ranges),
            sources=sources,
        )

    @classmethod
    def from_parameters(cls, params: ParameterSet) -> Planar6Params:
        """Build from planar6's parameter set (its ``geometry`` and ``limits``).

        Args:
            params: The set (:func:`shipped_parameters`, or with overrides).

        Raises:
            ValidationError: A value out of range, named by its file key.
        """
        return cls.from_sections(params.plain())

    @classmethod
    def load(
        cls, overrides: dict[str, Any] | None = None, origin: str = "override"
    ) -> Planar6Params:
        """Load the shipped parameter file, optionally with override tables applied."""
        sections = load_data_file(PARAMETER_FILE)
        if overrides:
            sections = merge_overrides(sections, overrides, origin)
        return cls.from_sections(sections)


Planar6Pose = PlanarPose
"""Task-space pose of planar6: the planar biped's (:class:`biped.gait.planar_pose.PlanarPose`);
its hip is frame 3 = frame 6 in the x-z plane, its right foot pitch θ1."""


def check_joint_limits(params: Planar6Params, q: ArrayLike, t_s: ArrayLike) -> None:
    """Raise :class:`JointLimitError` at the first sample outside a joint's range.

    Knee limits apply to the flexion ``knee_sign * q``.

    Args:
        params: Robot parameters with the limits.
        q: Joint angles in [rad], shape (n, 6).
        t_s: Sample times in [s], shape (n,), for the message.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    times = np.asarray(t_s, dtype=float)
    signs = np.array([1.0, params.knee_sign, 1.0, 1.0, params.knee_sign, 1.0])
    flexed = q * signs
    lower, upper = np.array(params.lower), np.array(params.upper)
    outside = (flexed < lower) | (flexed > upper)
    if outside.any():
        sample, joint = np.argwhere(outside)[0]
        raise JointLimitError(
            JOINTS[joint],
            float(times[sample]),
            float(flexed[sample, joint]),
            float(lower[joint]),
            float(upper[joint]),
        )
