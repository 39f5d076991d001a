"""A walking biped's balance stabilizer: its gains and its feedback laws, free of any model.

A biped whose joints track a planned motion by stiff PD drives walks on its plan only as
far as the plan's centre of mass (COM) is where the robot's is. The joints give a little
under the loads (GR1T2's ankles, 1000 N·m/rad against the 428 N·m/rad its weight tips it
by about them, make a sway mode of about 0.65 Hz that their 3 N·m·s/rad barely damp), the
COM drifts off its pattern, and the centre of pressure (CoP) follows the drift instead of
the planned ZMP. Three loops bring it back, each on the 3D linear inverted pendulum (LIPM,
``c̈ = ω² (c - p)``, ``ω = √(g / z_c)``) of the walk's plan:

1. **DCM feedback through the stance ankles.** With the COM error ``e = c - c_ref`` and its
   rate, the divergent component of motion's error ``ξ_e = e + ė / ω`` obeys
   ``ξ̇_e = ω (ξ_e - Δp)`` for a CoP shifted by ``Δp`` from the plan's ZMP. The law
   (:func:`dcm_zmp_shift`) ``Δp = (1 + k / ω) ξ_e`` makes it ``ξ̇_e = -k ξ_e``: the error
   decays at the designed rate ``k = 1 / dcm_time_constant``. The stance ankles apply the
   moment that moves each sole's CoP by ``Δp`` (:mod:`biped.sim.stabilizer`); against a
   stiff PD it mostly damps the sway.
2. **COM PI through the pelvis.** The leg joints' references shift the trunk horizontally
   against the soles by ``Δc = -(k_P e + ∫ e dt / T_I)`` (:func:`com_shift`), bounded; it
   takes out the steady part of the drift that the ankles, fought by their own PD, cannot.
3. **Load split in double support** (the foot-force difference control of Kajita et al.,
   IROS 2010). With both soles down, the plan splits the weight by where its ZMP lies
   between them; the measured split differs by a share error ``s_e`` (right's shortfall
   minus left's, in [-2, 2]). The right leg lengthens and the left shortens by ``Δz``,
   ``Δż = (L / T) s_e - Δz / T_d`` (:func:`load_length_rate`), and ``Δz`` decays with
   ``T_d`` once a foot lifts.

:class:`StabilizerGains` holds the numbers, read from a robot's ``[stabilizer]`` section
(each with its unit and source); it is off unless the section's ``enabled`` is 1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError

__all__ = [
    "StabilizerGains",
    "com_shift",
    "dcm_zmp_shift",
    "load_length_rate",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class StabilizerGains:
    """The stabilizer's numbers (module notes), in SI.

    Attributes:
        enabled: Whether the walk runs the stabilizer.
        dcm_time_constant_s: ``1 / k`` of the DCM error's designed decay in [s].
        zmp_shift_limit_m: Bound of each component of the CoP shift ``Δp`` in [m].
        ankle_joints: How many of each leg's last joints (the ankle) carry the CoP moment.
        com_gain: Proportional gain ``k_P`` of the pelvis shift on the COM error.
        com_integral_time_s: Integral time ``T_I`` of the pelvis shift in [s].
        com_shift_limit_m: Bound of each component of the pelvis shift ``Δc`` in [m].
        load_length_m: ``L``: leg length change per unit share error over ``load_time_s``, [m].
        load_time_s: ``T`` of the load loop in [s].
        load_decay_s: ``T_d``: how fast the leg length correction returns to zero in [s].
        velocity_filter_s: Time constant of the first-order filter on the COM error's rate
            (a backward difference per control period) in [s].
    """

    enabled: bool = False
    dcm_time_constant_s: float = 0.05
    zmp_shift_limit_m: float = 0.05
    ankle_joints: int = 2
    com_gain: float = 0.3
    com_integral_time_s: float = 1.0
    com_shift_limit_m: float = 0.05
    load_length_m: float = 0.01
    load_time_s: float = 0.0375
    load_decay_s: float = 0.1
    velocity_filter_s: float = 0.004

    def __post_init__(self) -> None:
        for name in (
            "dcm_time_constant_s",
            "com_integral_time_s",
            "load_time_s",
            "load_decay_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValidationError(f"stabilizer.{name}", value, "a time > 0 s")
        for name in (
            "zmp_shift_limit_m",
            "com_gain",
            "com_shift_limit_m",
            "load_length_m",
            "velocity_filter_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValidationError(f"stabilizer.{name}", value, "a finite number >= 0")
        if isinstance(self.ankle_joints, bool) or not 1 <= int(self.ankle_joints) <= 3:
            raise ValidationError("stabilizer.ankle_joints", self.ankle_joints, "1, 2 or 3")

    @property
    def dcm_rate_1_s(self) -> float:
        """The designed decay rate ``k`` of the DCM error in [1/s]."""
        return 1.0 / self.dcm_time_constant_s

    @classmethod
    def from_section(cls, section: Mapping[str, object]) -> StabilizerGains:
        """The gains of a parameter section (entries with ``.value`` in SI, keys as the
        attributes less their unit suffix: ``dcm_time_constant``, ``com_gain``, ...).

        Args:
            section: The ``[stabilizer]`` section; missing entries keep the defaults.

        Raises:
            ValidationError: An unknown key, or a value out of range (named).
        """
        keys = {_key(f.name): f.name for f in fields(cls)}
        values: dict[str, object] = {}
        for key, entry in section.items():
            if key not in keys:
                raise ValidationError("stabilizer", key, f"one of {sorted(keys)}")
            value = float(getattr(entry, "value", entry))  # type: ignore[arg-type]
            name = keys[key]
            if name == "enabled":
                values[name] = value != 0.0
            elif name == "ankle_joints":
                values[name] = round(value)
            else:
                values[name] = value
        return cls(**values)  # type: ignore[arg-type]


def _key(attribute: str) -> str:
    """The section key of an attribute: its name less the unit suffix."""
    for suffix in ("_1_s", "_s", "_m"):
        if attribute.endswith(suffix):
            return attribute[: -len(suffix)]
    return attribute


def dcm_zmp_shift(
    error_m: ArrayLike, error_rate_m_s: ArrayLike, omega_1_s: float, rate_1_s: float
) -> Array:
    """The CoP shift of the DCM feedback, ``Δp = (1 + k / ω) (e + ė / ω)`` (module notes).

    On the LIPM it makes the DCM error decay as ``exp(-k t)``: a COM ahead of its pattern
    (``e > 0``) or running ahead of it moves the CoP forward, which brakes it.

    Args:
        error_m: COM error ``c - c_ref`` (x, y) in [m].
        error_rate_m_s: Its rate in [m/s].
        omega_1_s: The LIPM's ``ω = √(g / z_c)`` in [1/s].
        rate_1_s: The designed decay rate ``k`` in [1/s].
    """
    error = np.asarray(error_m, dtype=float)
    rate = np.asarray(error_rate_m_s, dtype=float)
    shift: Array = (1.0 + rate_1_s / omega_1_s) * (error + rate / omega_1_s)
    return shift


def com_shift(error_m: ArrayLike, integral_m_s: ArrayLike, gains: StabilizerGains) -> Array:
    """The pelvis shift ``Δc = -(k_P e + ∫ e dt / T_I)``, each component bounded.

    Args:
        error_m: COM error ``c - c_ref`` (x, y) in [m].
        integral_m_s: Its integral over time in [m·s].
        gains: The stabilizer's gains.
    """
    error = np.asarray(error_m, dtype=float)
    integral = np.asarray(integral_m_s, dtype=float)
    shift = -(gains.com_gain * error + integral / gains.com_integral_time_s)
    limit = gains.com_shift_limit_m
    bounded: Array = np.clip(shift, -limit, limit)
    return bounded


def load_length_rate(share_error: float, length_m: float, gains: StabilizerGains) -> float:
    """``Δż = (L / T) s_e - Δz / T_d`` of the double-support load split, in [m/s].

    Args:
        share_error: Right sole's shortfall of its planned share of the load minus the
            left's (positive: the right needs more), in [-2, 2].
        length_m: The present correction ``Δz`` in [m] (positive: right leg longer).
        gains: The stabilizer's gains.
    """
    return gains.load_length_m / gains.load_time_s * share_error - length_m / gains.load_decay_s
