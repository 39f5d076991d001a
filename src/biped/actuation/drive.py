"""LMD18200-style H-bridge driven in locked-antiphase PWM (seed 000, section 2.2.1, Fig. 2.3).

The PWM signal goes to the bridge's Direction input with its PWM input tied high, so the
bridge switches the full supply across the motor one way for the high part of each period and
the other way for the low part. Averaged over a period, a duty cycle d gives::

    V = V_s (2 d - 1)

so 50 % gives 0 V, 0 % gives -V_s and 100 % gives +V_s. Which of the two directions turns a
joint positively is wiring; we take duty > 50 % as positive joint torque (seed 000 only says
the two halves turn the motor in opposite directions). The Brake input shorts the motor
terminals (0 V across the armature, the back EMF then brakes it).

The PWM timer sets the duty in steps of 1 / (2^bits - 1). The LMD18200 is rated for 3 A
continuous; the bridge model keeps the armature current within that limit by limiting the
average voltage to ``K ω ± R i_max``, the voltage at which the steady current reaches the
limit (a chopping current limit seen through the motor's resistance).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.params import Quantity

__all__ = ["HBridge"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class HBridge:
    """An H-bridge in locked-antiphase PWM.

    Attributes:
        supply_voltage_v: Supply V_s in [V], > 0 (seed 000: 12 V).
        current_limit_a: Largest armature current magnitude in [A], > 0 (seed 000: 3 A).
        pwm_bits: Timer resolution in bits, 1-16 (assumed 8).
    """

    supply_voltage_v: float = 12.0
    current_limit_a: float = 3.0
    pwm_bits: int = 8

    def __post_init__(self) -> None:
        if not (math.isfinite(self.supply_voltage_v) and self.supply_voltage_v > 0.0):
            raise ValidationError("supply_voltage_v", self.supply_voltage_v, "a voltage > 0 V")
        if not (math.isfinite(self.current_limit_a) and self.current_limit_a > 0.0):
            raise ValidationError("current_limit_a", self.current_limit_a, "a current > 0 A")
        if isinstance(self.pwm_bits, bool) or not 1 <= int(self.pwm_bits) <= 16:
            raise ValidationError("pwm_bits", self.pwm_bits, "an integer from 1 to 16")

    @classmethod
    def from_section(cls, section: Mapping[str, Quantity]) -> HBridge:
        """The bridge of a parameter file's ``[h_bridge]`` section (planar6: seed 000, 2.2.1).

        Args:
            section: The section (``supply_voltage``, ``current_limit``, ``pwm_bits``).
        """
        return cls(
            supply_voltage_v=section["supply_voltage"].value,
            current_limit_a=section["current_limit"].value,
            pwm_bits=int(section["pwm_bits"].value),
        )

    @property
    def pwm_levels(self) -> int:
        """Largest timer compare value, ``2^bits - 1`` (the duty step is its reciprocal)."""
        return int(2 ** int(self.pwm_bits) - 1)

    def quantize(self, duty: ArrayLike) -> Array:
        """The duty the timer can produce: rounded to the nearest compare value.

        Args:
            duty: Duty cycle as a fraction in [0, 1], any shape.

        Raises:
            ValidationError: A duty outside [0, 1] (saturate before the bridge).
        """
        d = self._checked(duty)
        levels = self.pwm_levels
        result: Array = np.rint(d * levels) / levels
        return result

    def voltage(self, duty: ArrayLike, brake: ArrayLike = False) -> Array:
        """Average armature voltage ``V_s (2 d - 1)`` in [V]; 0 V where braking.

        Args:
            duty: Duty cycle as a fraction in [0, 1], any shape.
            brake: Brake input (logic high shorts the motor), broadcast against ``duty``.

        Raises:
            ValidationError: A duty outside [0, 1].
        """
        d = self._checked(duty)
        volts = self.supply_voltage_v * (2.0 * d - 1.0)
        result: Array = np.where(np.asarray(brake, dtype=bool), 0.0, volts)
        return result

    def duty(self, voltage_v: ArrayLike) -> Array:
        """Duty cycle that gives an average voltage, saturated to [0, 1].

        Args:
            voltage_v: Wanted armature voltage in [V], any shape.
        """
        v = np.asarray(voltage_v, dtype=float)
        result: Array = np.clip(0.5 + 0.5 * v / self.supply_voltage_v, 0.0, 1.0)
        return result

    def limit_current(
        self, voltage_v: ArrayLike, back_emf_v: ArrayLike, resistance_ohm: ArrayLike
    ) -> Array:
        """Voltage after the current limit: within ``E ± R i_max`` of the back EMF E.

        Args:
            voltage_v: Voltage the PWM asks for in [V].
            back_emf_v: Back EMF ``K ω`` of the motor in [V].
            resistance_ohm: Armature resistance in [Ω].
        """
        emf = np.asarray(back_emf_v, dtype=float)
        span = np.asarray(resistance_ohm, dtype=float) * self.current_limit_a
        result: Array = np.clip(np.asarray(voltage_v, dtype=float), emf - span, emf + span)
        return result

    @staticmethod
    def _checked(duty: ArrayLike) -> Array:
        d = np.asarray(duty, dtype=float)
        bad = ~((d >= 0.0) & (d <= 1.0))
        if np.any(bad):
            value = float(d.reshape(-1)[np.flatnonzero(bad.reshape(-1))[0]])
            raise ValidationError("duty", value, "a duty cycle in [0, 1] (0-100 %)")
        return d
