"""spatial10 parameters and joints: Table 4.1 of seed 001, the joint order and sign map.

Joints
------
Every (n, 10) joint array holds the thesis' angles θ1…θ10, in the thesis' order and with its
signs, so that our plots read like Figs. 4.16-4.25. Seed 001's list of symbols and the prose of
§2.1 name the planes inconsistently; the map below follows the equations, (2.1)-(2.18) and
(4.6)-(4.29), read as the notes of :mod:`biped.robots.spatial10.fk` and
:mod:`biped.robots.spatial10.ik` explain:

======  ==============  ====  ====  ===============================================
thesis  joint           axis  sign  positive when (trunk upright, feet flat)
======  ==============  ====  ====  ===============================================
θ1      r_ankle_pitch   y     -1    right shank leans forward (knee ahead of ankle)
θ2      r_ankle_roll    x     +1    right leg leans left: hip to +y of the ankle
θ3      r_knee          y     +1    right knee flexes (θ3 = π - α, eq. 4.9)
θ4      r_hip_roll      x     +1    opposite of θ2 when the trunk is upright (4.1)
θ5      r_hip_pitch     y     -1    right thigh swings forward of the pelvis
θ6      l_hip_roll      x     -1    left leg leans left: hip to +y of the ankle
θ7      l_hip_pitch     y     -1    left thigh swings forward of the pelvis
θ8      l_knee          y     +1    left knee flexes (θ8 = π - α1, eq. 4.15)
θ9      l_ankle_roll    x     -1    opposite of θ6 when the trunk is upright (4.1)
θ10     l_ankle_pitch   y     -1    left shank leans forward (knee ahead of ankle)
======  ==============  ====  ====  ===============================================

*sign* relates the thesis angle to the right-hand rotation about the world axis of the distal
link (away from the pelvis) relative to the proximal one: ``rotation = sign * θ``. Pitch signs
are the same on both legs; roll signs are mirrored (the left leg is the mirror image of the
right one, and so is its numbering), which is why the standing posture of Table 4.1 reads
θ1 = θ10, θ3 = θ8, θ5 = θ7.

Each leg is a roll-then-pitch ankle, a pitch knee and a pitch-then-roll hip, so the three pitch
axes stay parallel and the shank and thigh stay in one plane that contains the world x axis
(the plane of triangles OBB1 and ODB, text before eq. 4.11). With that chain the trunk is
upright exactly when θ4 = -θ2 and θ9 = -θ6 (4.1), and the feet are flat exactly when
θ3 = θ1 + θ5 and θ8 = θ7 + θ10 (4.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import JointLimitError, ValidationError
from biped.params import ParameterSet, Section, in_file_terms, load_data_file, merge_overrides

__all__ = [
    "JOINTS",
    "JOINT_AXES",
    "JOINT_SIGNS",
    "LEFT_LEG",
    "MASS_POINTS",
    "PARAMETER_FILE",
    "RIGHT_LEG",
    "Leg",
    "Spatial10Params",
    "check_joint_limits",
    "shipped_parameters",
]

Array = NDArray[np.float64]
Leg = Literal["right", "left"]

PARAMETER_FILE = "spatial10.toml"
"""spatial10's parameter file in ``biped/robots/data``: every number the robot's runs use."""


def shipped_parameters() -> ParameterSet:
    """spatial10's parameters as shipped (no override)."""
    return ParameterSet.shipped(PARAMETER_FILE)


JOINTS: tuple[str, ...] = (
    "r_ankle_pitch",
    "r_ankle_roll",
    "r_knee",
    "r_hip_roll",
    "r_hip_pitch",
    "l_hip_roll",
    "l_hip_pitch",
    "l_knee",
    "l_ankle_roll",
    "l_ankle_pitch",
)
"""Column order of every (n, 10) joint array: column i holds the thesis' θ(i+1)."""

JOINT_AXES: tuple[str, ...] = ("y", "x", "y", "x", "y", "x", "y", "y", "x", "y")
"""World axis of each joint in the standing posture, order :data:`JOINTS`."""

JOINT_SIGNS: tuple[int, ...] = (-1, 1, 1, 1, -1, -1, -1, 1, -1, -1)
"""Right-hand rotation (distal link relative to proximal) = sign * thesis angle."""

RIGHT_LEG: tuple[int, ...] = (0, 1, 2, 3, 4)
"""Columns of the right leg's joints: θ1…θ5."""

LEFT_LEG: tuple[int, ...] = (5, 6, 7, 8, 9)
"""Columns of the left leg's joints: θ6…θ10."""

MASS_POINTS: tuple[str, ...] = (
    "r_ankle",
    "r_knee",
    "r_hip",
    "pelvis",
    "l_hip",
    "l_knee",
    "l_ankle",
)
"""Where the point masses m_b, m_1, m_2, m_c, m_3, m_4, m_e of eqs. (2.19)-(2.21) sit."""

_MASS_KEYS: tuple[str, ...] = ("m_b", "m_1", "m_2", "m_c", "m_3", "m_4", "m_e")
_INITIAL_KEYS: tuple[str, ...] = tuple(f"theta{i:02d}" for i in range(1, 11))
# Joint kind of each column, naming its range in the [limits] section.
_LIMIT_KINDS: tuple[str, ...] = (
    "ankle_pitch",
    "ankle_roll",
    "knee",
    "hip_roll",
    "hip_pitch",
    "hip_roll",
    "hip_pitch",
    "knee",
    "ankle_roll",
    "ankle_pitch",
)

# File key of each field that the checks name by its field name.
_FILE_KEYS: dict[str, str] = {
    **{f"l{i}_m": f"geometry.l{i}" for i in range(1, 6)},
    "foot_width_m": "geometry.foot_width",
    "foot_length_m": "geometry.foot_length",
    "z_cd_m": "posture.z_cd",
    **{
        f"initial angle of {joint}": f"posture.{key}"
        for joint, key in zip(JOINTS, _INITIAL_KEYS, strict=True)
    },
}


@dataclass(frozen=True)
class Spatial10Params:
    """Geometry, posture, masses and joint ranges of spatial10 (seed 001, Table 4.1).

    Attributes:
        l1_m: Right lower leg (ankle B2 to knee B1) in [m].
        l2_m: Right upper leg (knee B1 to hip B) in [m].
        l3_m: Pelvis link (hip B to hip K) in [m]; its centre C is the pelvis centre.
        l4_m: Left upper leg (hip K to knee K1) in [m].
        l5_m: Left lower leg (knee K1 to ankle E) in [m].
        foot_width_m: Foot width a (along y) in [m].
        foot_length_m: Foot length b (along x) in [m].
        z_cd_m: Height of the pelvis centre above the ankle joints in [m].
        masses_kg: Point masses m_b, m_1, m_2, m_c, m_3, m_4, m_e in [kg], at
            :data:`MASS_POINTS`.
        initial_q_rad: Initial joint angles θ01…θ010 of Table 4.1 in [rad].
        lower_rad: Lower joint limits in [rad], order :data:`JOINTS`.
        upper_rad: Upper joint limits in [rad], order :data:`JOINTS`.
        sources: Where each value came from, keyed ``section.key``.
    """

    l1_m: float
    l2_m: float
    l3_m: float
    l4_m: float
    l5_m: float
    foot_width_m: float
    foot_length_m: float
    z_cd_m: float
    masses_kg: tuple[float, ...]
    initial_q_rad: tuple[float, ...]
    lower_rad: tuple[float, ...] = (-math.pi,) * 10
    upper_rad: tuple[float, ...] = (math.pi,) * 10
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    _LENGTHS: ClassVar[tuple[str, ...]] = (
        "l1_m",
        "l2_m",
        "l3_m",
        "l4_m",
        "l5_m",
        "foot_width_m",
        "foot_length_m",
        "z_cd_m",
    )

    def __post_init__(self) -> None:
        for name in self._LENGTHS:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValidationError(name, value, "a finite length > 0 m")
        for leg in ("right", "left"):
            lower_m, upper_m = self.leg_lengths_m(leg)
            shortest_m, longest_m = abs(lower_m - upper_m), lower_m + upper_m
            if not shortest_m < self.z_cd_m < longest_m:
                raise ValidationError(
                    "z_cd_m",
                    self.z_cd_m,
                    f"between {shortest_m:.4f} m and {longest_m:.4f} m (the {leg} leg's reach)",
                )
        if len(self.masses_kg) != len(MASS_POINTS):
            raise ValidationError("masses_kg", self.masses_kg, "seven point masses")
        for key, mass_kg in zip(_MASS_KEYS, self.masses_kg, strict=True):
            if not (math.isfinite(mass_kg) and mass_kg >= 0.0):
                raise ValidationError(f"mass.{key}", mass_kg, "a finite mass >= 0 kg")
        if not self.total_mass_kg > 0.0:
            raise ValidationError("masses_kg", self.masses_kg, "a total mass > 0 kg")
        for name in ("initial_q_rad", "lower_rad", "upper_rad"):
            values = getattr(self, name)
            if len(values) != len(JOINTS) or not all(math.isfinite(v) for v in values):
                raise ValidationError(name, values, "ten finite angles in [rad]")
        for joint, low, high, start in zip(
            JOINTS, self.lower_rad, self.upper_rad, self.initial_q_rad, strict=True
        ):
            if not low < high:
                raise ValidationError(f"limits of {joint}", (low, high), "lower < upper")
            if not low <= start <= high:
                raise ValidationError(
                    f"initial angle of {joint}", start, f"within [{low:.4f}, {high:.4f}] rad"
                )

    @property
    def total_mass_kg(self) -> float:
        """Total mass m in [kg], the denominator of eqs. (2.19)-(2.21)."""
        return math.fsum(self.masses_kg)

    def leg_lengths_m(self, leg: Leg) -> tuple[float, float]:
        """Lower and upper link of a leg in [m]: (l1, l2) right, (l5, l4) left.

        Args:
            leg: ``"right"`` or ``"left"``.

        Raises:
            ValidationError: ``leg`` is neither.
        """
        if leg == "right":
            return self.l1_m, self.l2_m
        if leg == "left":
            return self.l5_m, self.l4_m
        raise ValidationError("leg", leg, '"right" or "left"')

    @classmethod
    def from_sections(cls, sections: dict[str, Section]) -> Spatial10Params:
        """Build from parsed parameter-file sections.

        Args:
            sections: Output of :func:`biped.params.load_data_file` (or of
                :func:`biped.params.merge_overrides`) with the sections geometry, posture,
                mass and limits of ``spatial10.toml``.

        Raises:
            ValidationError: A section or key is missing, or a value is out of range (named
                by its file key and quoted as written where it is one entry's).
        """
        try:
            return cls._from_sections(sections)
        except ValidationError as error:
            raise in_file_terms(error, sections, _FILE_KEYS) from None

    @classmethod
    def _from_sections(cls, sections: dict[str, Section]) -> Spatial10Params:
        try:
            geometry, posture = sections["geometry"], sections["posture"]
            mass, limits = sections["mass"], sections["limits"]
            lengths = {f"{k}_m": geometry[k].value for k in ("l1", "l2", "l3", "l4", "l5")}
            return cls(
                **lengths,
                foot_width_m=geometry["foot_width"].value,
                foot_length_m=geometry["foot_length"].value,
                z_cd_m=posture["z_cd"].value,
                masses_kg=tuple(mass[k].value for k in _MASS_KEYS),
                initial_q_rad=tuple(posture[k].value for k in _INITIAL_KEYS),
                lower_rad=tuple(limits[f"{kind}_min"].value for kind in _LIMIT_KINDS),
                upper_rad=tuple(limits[f"{kind}_max"].value for kind in _LIMIT_KINDS),
                sources={
                    f"{section}.{key}": quantity.source
                    for section, entries in sections.items()
                    if section in ("geometry", "posture", "mass", "limits")
                    for key, quantity in entries.items()
                },
            )
        except KeyError as missing:
            raise ValidationError(
                "spatial10 parameter file", str(missing), "sections and keys of spatial10.toml"
            ) from None

    @classmethod
    def from_parameters(cls, params: ParameterSet) -> Spatial10Params:
        """Build from spatial10's parameter set (geometry, posture, mass, limits).

        Args:
            params: The set (:func:`shipped_parameters`, or with overrides).

        Raises:
            ValidationError: A value out of range, named by its file key.
        """
        return cls.from_sections(params.plain())

    @classmethod
    def load(
        cls, overrides: dict[str, Any] | None = None, origin: str = "override"
    ) -> Spatial10Params:
        """Load ``spatial10.toml`` (Table 4.1), optionally with override tables applied.

        Args:
            overrides: Raw TOML tables ``{section: {key: number or {value, unit}}}``.
            origin: Where the overrides come from, recorded as their source.

        Raises:
            ValidationError: An unknown key or a value out of its range.
        """
        sections = load_data_file(PARAMETER_FILE)
        if overrides:
            sections = merge_overrides(sections, overrides, origin)
        return cls.from_sections(sections)


def check_joint_limits(params: Spatial10Params, q_rad: ArrayLike, t_s: ArrayLike) -> None:
    """Raise if a joint trajectory leaves the ranges of ``params``.

    Args:
        params: Robot parameters (limits in thesis angles).
        q_rad: Joint angles in [rad], shape (n, 10), order :data:`JOINTS`.
        t_s: Sample times in [s], shape (n,).

    Raises:
        ValidationError: ``q_rad`` and ``t_s`` do not have shapes (n, 10) and (n,).
        JointLimitError: The first offending sample (earliest time, then lowest column).
    """
    q = np.asarray(q_rad, dtype=float)
    t = np.asarray(t_s, dtype=float)
    if q.ndim != 2 or q.shape[1] != len(JOINTS) or t.shape != (q.shape[0],):
        raise ValidationError("q_rad, t_s", (q.shape, t.shape), "shapes (n, 10) and (n,)")
    lower, upper = np.asarray(params.lower_rad), np.asarray(params.upper_rad)
    outside = (q < lower) | (q > upper)
    if outside.any():
        sample, column = np.argwhere(outside)[0]
        raise JointLimitError(
            JOINTS[column],
            float(t[sample]),
            float(q[sample, column]),
            float(lower[column]),
            float(upper[column]),
        )
