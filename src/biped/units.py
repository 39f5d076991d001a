"""Units of parameter files: each unit belongs to one kind, each kind has a range.

A parameter file writes every value with its unit (``0.3 m``, ``15 deg``, ``50 %/rad``). The
unit names the kind of the quantity (length, angle, time, …); an override must be given in a
unit of the same kind as the entry it replaces, so that a length cannot be given in degrees.
Every kind has a range of valid values in SI: finite always, never negative where a negative
value has no meaning (a length, a duration, a mass, a resistance, a gain), and bounded far
beyond any biped, so that squares and products of parameters cannot overflow. Counts are
whole numbers. docs/parameters.md lists the kinds; a test checks that list against this one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from biped.errors import UnitError, ValidationError

__all__ = ["UNIT_KINDS", "UnitKind", "kind_of_unit", "to_si"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class UnitKind:
    """A kind of quantity: its units, their factors to SI and the range of valid values.

    Attributes:
        name: What the quantity is, e.g. ``"length"``.
        units: (unit, factor to SI) pairs.
        lower: Smallest valid value in SI.
        upper: Largest valid value in SI.
        integer: Valid values are whole numbers (counts).
    """

    name: str
    units: tuple[tuple[str, float], ...]
    lower: float
    upper: float
    integer: bool = False

    def __post_init__(self) -> None:
        if not self.units:
            raise ValidationError(f"units of {self.name}", self.units, "at least one unit")
        if not -math.inf < self.lower <= self.upper < math.inf:
            raise ValidationError(f"range of {self.name}", (self.lower, self.upper), "finite")

    @property
    def unit_names(self) -> tuple[str, ...]:
        """The units of this kind."""
        return tuple(unit for unit, _ in self.units)

    def factor(self, unit: str) -> float:
        """Factor from ``unit`` to SI.

        Raises:
            ValidationError: ``unit`` is not of this kind.
        """
        for name, factor in self.units:
            if name == unit:
                return factor
        raise ValidationError(f"unit of {self.name}", unit, f"one of {self.unit_names}")

    def describe(self, unit: str) -> str:
        """The valid range in ``unit``, for messages: ``"a length in [0, 1000] m"``.

        Args:
            unit: A unit of this kind, the one the user wrote.
        """
        factor = self.factor(unit)
        low, high = (
            str(int(bound)) if self.integer else f"{bound:g}"
            for bound in (self.lower / factor, self.upper / factor)
        )
        what = "a whole number" if self.integer else f"a finite {self.name}"
        suffix = "" if unit in ("1", "count", "ratio") else f" {unit}"
        return f"{what} in [{low}, {high}]{suffix}"


# The kinds, and so the units, that parameter files may use. Ranges in SI; the table of
# docs/parameters.md gives them in words.
UNIT_KINDS: tuple[UnitKind, ...] = (
    UnitKind("length", (("m", 1.0), ("mm", 1e-3), ("cm", 1e-2)), 0.0, 1e3),
    UnitKind("angle", (("rad", 1.0), ("deg", _DEG)), -3600 * _DEG, 3600 * _DEG),
    UnitKind("time", (("s", 1.0), ("ms", 1e-3)), 0.0, 1e6),
    UnitKind("mass", (("kg", 1.0), ("g", 1e-3)), 0.0, 1e4),
    UnitKind("frequency", (("Hz", 1.0),), 0.0, 1e9),
    UnitKind("acceleration", (("m/s^2", 1.0),), -1e3, 1e3),
    UnitKind("ratio", (("ratio", 1.0),), 0.0, 1e6),
    UnitKind("number", (("1", 1.0),), -1e15, 1e15),
    UnitKind("count", (("count", 1.0),), 0.0, 2.0**31 - 1.0, integer=True),
    UnitKind("resistance", (("ohm", 1.0),), 0.0, 1e9),
    UnitKind("inductance", (("H", 1.0), ("mH", 1e-3)), 0.0, 1e3),
    UnitKind("voltage", (("V", 1.0),), -1e4, 1e4),
    UnitKind("current", (("A", 1.0),), -1e4, 1e4),
    UnitKind("torque", (("N*m", 1.0),), -1e6, 1e6),
    UnitKind("torque constant", (("N*m/A", 1.0),), 0.0, 1e3),
    UnitKind("rotary stiffness", (("N*m/rad", 1.0),), 0.0, 1e9),
    UnitKind("rotary damping", (("N*m*s/rad", 1.0),), 0.0, 1e6),
    UnitKind("moment of inertia", (("kg*m^2", 1.0),), 0.0, 1e6),
    UnitKind("duty cycle", (("%", 1e-2),), 0.0, 1.0),
    UnitKind("duty per angle", (("%/rad", 1e-2),), 0.0, 1e4),
    UnitKind("duty per angular speed", (("%*s/rad", 1e-2),), 0.0, 1e4),
    UnitKind("duty per angle-time", (("%/(rad*s)", 1e-2),), 0.0, 1e4),
    UnitKind("voltage per angle", (("V/rad", 1.0),), 0.0, 1e6),
    UnitKind("voltage per angular speed", (("V*s/rad", 1.0),), 0.0, 1e6),
    UnitKind("voltage per angle-time", (("V/(rad*s)", 1.0),), 0.0, 1e9),
    UnitKind("memory", (("B", 1.0), ("MB", 1e6)), 0.0, 1e15),
)

_KIND_OF: dict[str, UnitKind] = {unit: kind for kind in UNIT_KINDS for unit in kind.unit_names}


def kind_of_unit(unit: object) -> UnitKind | None:
    """The kind ``unit`` belongs to, None for anything that is not a known unit.

    Args:
        unit: A unit as written in a file (``"mm"``), or any value read where one should be.
    """
    return _KIND_OF.get(unit) if isinstance(unit, str) else None


def to_si(field: str, value: object, unit: object, kind: UnitKind | None = None) -> float:
    """A value written in a unit, converted to SI and checked against the range of its kind.

    Args:
        field: Name of the entry for messages, as the user spells it (``"geometry.l1"``).
        value: The number as written.
        unit: The unit as written.
        kind: Kind of quantity the entry holds; None: the kind of ``unit`` (an entry that
            states its own kind, as those of the shipped files do).

    Returns:
        The value in SI units.

    Raises:
        UnitError: ``unit`` is unknown or not of ``kind``.
        ValidationError: ``value`` is not a number, not finite, outside the range of its
            kind, or not a whole number where the kind is a count.
    """
    name = unit if isinstance(unit, str) else None
    given = _KIND_OF.get(name) if name is not None else None
    expected = kind or given
    if expected is None:
        raise UnitError(field, value, unit, None, "quantity", tuple(_KIND_OF))
    if name is None or given is not expected:
        raise UnitError(
            field, value, unit, given.name if given else None, expected.name, expected.unit_names
        )
    valid = expected.describe(name)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValidationError(field, value, valid, name)
    if expected.integer and not (isinstance(value, int) or value.is_integer()):
        raise ValidationError(field, value, valid, name)
    try:
        si = float(value) * expected.factor(name)
    except OverflowError:  # an int beyond the largest float
        raise ValidationError(field, value, valid, name) from None
    if not expected.lower <= si <= expected.upper:  # NaN fails too
        raise ValidationError(field, value, valid, name)
    return si
