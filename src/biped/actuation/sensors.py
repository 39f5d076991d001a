"""Joint sensors: planar6's quadrature encoders and spatial10's potentiometers.

Encoder (seed 000, section 2.2.2)
---------------------------------
Each motor carries a 500-pulse incremental encoder. The ATmega16 counts the rising edges of
channel A on an external interrupt and reads channel B in the handler for the direction, so
it counts one per pulse (not the four edges a full quadrature decoder would), and one count is
``360° / (500 N)`` at the joint (N the gear ratio). A rising edge of A moving forward sits at
whole pulses; moving backward, the edge that rises is the other edge of the A pulse, half a
pulse away (A has a 50 % duty). The count therefore has a hysteresis of half a pulse: with
``p`` the motor angle in pulses, it stays within ``floor(p) <= count <= floor(p + 1/2)``.

Potentiometer (seed 001, section 5.2)
-------------------------------------
Each joint of spatial10 drives a potentiometer read by the 10-bit ADC of a PIC18F4431; the
angle resolution is the electrical travel over 2^10 - 1 codes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.params import Quantity

__all__ = ["Potentiometer", "QuadratureEncoder", "count_pulses"]

Array = NDArray[np.float64]
Counts = NDArray[np.int64]


def count_pulses(count: ArrayLike | None, pulses: ArrayLike) -> Counts:
    """The firmware's count after a (monotonic) move to ``pulses`` (module notes).

    Args:
        count: Count before the move, integers; None on the first reading (the counter starts
            at ``floor(pulses)``).
        pulses: Position after the move in encoder pulses, any shape.

    Returns:
        The old count moved into ``[floor(p), floor(p + 1/2)]``: half a pulse of hysteresis.
    """
    p = np.asarray(pulses, dtype=float)
    low: Counts = np.floor(p).astype(np.int64)
    if count is None:
        return low
    high = np.floor(p + 0.5).astype(np.int64)
    result: Counts = np.clip(np.asarray(count, dtype=np.int64), low, high)
    return result


@dataclass(frozen=True)
class QuadratureEncoder:
    """A motor encoder counted on channel A's rising edges, read at the joint.

    Attributes:
        pulses_per_rev: Pulses per motor revolution, >= 1 (seed 000: 500).
        gear_ratio: Motor turns per joint turn N, > 0.
    """

    pulses_per_rev: int = 500
    gear_ratio: float = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.pulses_per_rev, bool) or int(self.pulses_per_rev) < 1:
            raise ValidationError("pulses_per_rev", self.pulses_per_rev, "an integer >= 1")
        if not (math.isfinite(self.gear_ratio) and self.gear_ratio > 0.0):
            raise ValidationError("gear_ratio", self.gear_ratio, "a ratio > 0")

    @classmethod
    def from_section(cls, section: Mapping[str, Quantity], gear_ratio: float) -> QuadratureEncoder:
        """The encoder of a parameter file's ``[encoder]`` behind a gear of ``gear_ratio``.

        Args:
            section: The section (``pulses_per_rev``).
            gear_ratio: Motor turns per joint turn N, > 0.
        """
        return cls(int(section["pulses_per_rev"].value), gear_ratio)

    @property
    def count_rad(self) -> float:
        """Joint angle of one count, ``2π / (pulses N)`` in [rad]."""
        return 2.0 * math.pi / (self.pulses_per_rev * self.gear_ratio)

    def pulses(self, joint_angle_rad: ArrayLike) -> Array:
        """Motor angle in pulses (not rounded) of a joint angle.

        Args:
            joint_angle_rad: Joint angle in [rad], any shape.
        """
        result: Array = np.asarray(joint_angle_rad, dtype=float) / self.count_rad
        return result

    def update(self, count: ArrayLike, joint_angle_rad: ArrayLike) -> Counts:
        """The count after the joint moved (monotonically) to a new angle.

        Args:
            count: Count before the move, integers, any shape.
            joint_angle_rad: Joint angle after the move in [rad], same shape.

        Returns:
            The new count: the old one moved into ``[floor(p), floor(p + 1/2)]``.
        """
        return count_pulses(count, self.pulses(joint_angle_rad))

    def count_path(self, joint_angle_rad: ArrayLike, count0: int | None = None) -> Counts:
        """Counts along a sampled motion, shape (n, ...) like the angles.

        The firmware counts every edge; the samples must be dense enough that the motion is
        monotonic between two of them.

        Args:
            joint_angle_rad: Joint angles in [rad], shape (n, ...), time first.
            count0: Count at the first sample; ``floor(p0)`` when None (counter zeroed on an
                edge reached moving forward).
        """
        angles = np.asarray(joint_angle_rad, dtype=float)
        out = np.empty(angles.shape, dtype=np.int64)
        p0 = self.pulses(angles[0])
        out[0] = np.floor(p0).astype(np.int64) if count0 is None else count0
        for k in range(1, angles.shape[0]):
            out[k] = self.update(out[k - 1], angles[k])
        return out

    def angle(self, count: ArrayLike) -> Array:
        """Joint angle the PC computes from a count, in [rad].

        Args:
            count: Encoder count, any shape.
        """
        result: Array = np.asarray(count, dtype=float) * self.count_rad
        return result


@dataclass(frozen=True)
class Potentiometer:
    """A joint potentiometer read by an ADC.

    Attributes:
        adc_bits: ADC resolution in bits, 1-24 (seed 001: 10).
        range_rad: Electrical travel of the potentiometer in [rad], > 0 (assumed 300°).
        centre_rad: Joint angle at mid-travel in [rad].
    """

    adc_bits: int = 10
    range_rad: float = math.radians(300.0)
    centre_rad: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.adc_bits, bool) or not 1 <= int(self.adc_bits) <= 24:
            raise ValidationError("adc_bits", self.adc_bits, "an integer from 1 to 24")
        if not (math.isfinite(self.range_rad) and self.range_rad > 0.0):
            raise ValidationError("range_rad", self.range_rad, "a travel > 0 rad")

    @classmethod
    def from_section(cls, section: Mapping[str, Quantity]) -> Potentiometer:
        """The potentiometer of a parameter file's ``[potentiometer]`` (spatial10: seed 001, 5.2).

        Args:
            section: The section (``adc_bits``, ``electrical_range``, ``centre``).
        """
        return cls(
            int(section["adc_bits"].value),
            section["electrical_range"].value,
            section["centre"].value,
        )

    @property
    def codes(self) -> int:
        """Largest ADC code, ``2^bits - 1``."""
        return int(2 ** int(self.adc_bits) - 1)

    @property
    def resolution_rad(self) -> float:
        """Joint angle of one ADC code in [rad]."""
        return self.range_rad / self.codes

    def code(self, joint_angle_rad: ArrayLike) -> Counts:
        """ADC code of a joint angle, rounded and clipped to [0, 2^bits - 1].

        Args:
            joint_angle_rad: Joint angle in [rad], any shape.
        """
        fraction = (np.asarray(joint_angle_rad, dtype=float) - self.centre_rad) / self.range_rad
        result: Counts = np.clip(np.rint((fraction + 0.5) * self.codes), 0, self.codes).astype(
            np.int64
        )
        return result

    def angle(self, code: ArrayLike) -> Array:
        """Joint angle of an ADC code in [rad].

        Args:
            code: ADC code, any shape.
        """
        result: Array = (
            np.asarray(code, dtype=float) / self.codes - 0.5
        ) * self.range_rad + self.centre_rad
        return result

    def read(self, joint_angle_rad: ArrayLike) -> Array:
        """The angle the controller sees: the joint angle through the ADC, in [rad].

        Args:
            joint_angle_rad: Joint angle in [rad], any shape.
        """
        return self.angle(self.code(joint_angle_rad))
