"""The exception hierarchy: one base, subclasses that carry the offending values.

Every message says what is wrong and what would be valid, so that the command-line tool can
print it as one line.
"""

from __future__ import annotations

import math
import os
import reprlib

__all__ = [
    "BipedError",
    "InfeasiblePlanError",
    "JointLimitError",
    "RunStoppedError",
    "UnitError",
    "UnreachableError",
    "ValidationError",
    "excerpt",
]

EXCERPT_CHARS = 100
"""Longest quote of a value in a message, "…" included; the value itself is kept whole.

Long enough for the diagnoses some checks give as the value (``"mode z = … of the error
system (3.28) is not reachable"``, up to about 80 characters) and for most paths."""

PATH_CHARS = 4096
"""Longest quote of a path (``PATH_MAX`` of Linux)."""

# Units whose name reads badly after a number ("1.5 count"): messages leave them out.
_UNWRITTEN_UNITS = frozenset({"1", "count", "ratio"})


class BipedError(Exception):
    """Base class of every error raised on purpose by biped.

    Attributes:
        exit_status: The command line's exit status for it (2: bad input, the default).
    """

    exit_status: int = 2


class RunStoppedError(BipedError):
    """A run on the robot stopped safely before it completed (exit status 3).

    Attributes:
        reason: The stop reason (e.g. ``"board_watchdog"``, ``"link_timeout"``).
    """

    exit_status = 3

    def __init__(self, reason: str, message: str) -> None:
        self.reason = reason
        super().__init__(f"stopped safely ({reason}): {message}")


class ValidationError(BipedError, ValueError):
    """A parameter is outside its valid range.

    The message quotes at most :data:`EXCERPT_CHARS` characters of the value, so that a
    10 MB string in a file gives a one-line error; :attr:`value` keeps the value whole.

    Attributes:
        field: Name of the parameter, as the user spells it (file key or option).
        value: The offending value, as the user wrote it.
        valid: Human-readable description of the valid range.
        unit: Unit the user wrote the value in, None where it has none.
    """

    def __init__(self, field: str, value: object, valid: str, unit: str | None = None) -> None:
        self.field = field
        self.value = value
        self.valid = valid
        self.unit = unit
        written = excerpt(value)
        if unit and unit not in _UNWRITTEN_UNITS:
            written = f"{written} {unit}"
        super().__init__(f"{field} = {written} is invalid: must be {valid}")


class UnitError(ValidationError):
    """A value is given in a unit that is unknown or of another kind than its entry's.

    Attributes:
        kind: Kind of the unit given (``"angle"`` for ``deg``), None for an unknown unit.
        expected: Kind of quantity the entry holds (``"length"``).
        units: The units of that kind.
    """

    def __init__(
        self,
        field: str,
        value: object,
        unit: object,
        kind: str | None,
        expected: str,
        units: tuple[str, ...],
    ) -> None:
        self.kind = kind
        self.expected = expected
        self.units = units
        given = f"{excerpt(unit)} is a unit of {kind}" if kind else f"unknown unit {excerpt(unit)}"
        valid = f"a {expected} in {_either(units)} ({given})"
        super().__init__(field, value, valid, unit if isinstance(unit, str) else None)


class UnreachableError(BipedError):
    """A pose asks a leg for more than it can reach.

    Attributes:
        time_s: Time of the first offending sample in [s].
        leg: Which leg ("right" or "left").
        required_m: Hip-ankle distance the pose needs in [m].
        available_m: Longest hip-ankle distance the leg has in [m] (thigh + shank).
    """

    def __init__(self, time_s: float, leg: str, required_m: float, available_m: float) -> None:
        self.time_s = time_s
        self.leg = leg
        self.required_m = required_m
        self.available_m = available_m
        super().__init__(
            f"{leg} leg cannot reach at t = {time_s:.4f} s: hip-ankle distance "
            f"{required_m:.4f} m needed, {available_m:.4f} m available; "
            "shorten the step, lower the hip or raise the swing apex less"
        )


class JointLimitError(BipedError):
    """A joint trajectory leaves its allowed range.

    Attributes:
        joint: Joint name.
        time_s: Time of the first offending sample in [s].
        value_rad: The offending angle in [rad].
        lower_rad: Lower limit in [rad].
        upper_rad: Upper limit in [rad].
    """

    def __init__(
        self, joint: str, time_s: float, value_rad: float, lower_rad: float, upper_rad: float
    ) -> None:
        self.joint = joint
        self.time_s = time_s
        self.value_rad = value_rad
        self.lower_rad = lower_rad
        self.upper_rad = upper_rad
        super().__init__(
            f"joint {joint} leaves its range at t = {time_s:.4f} s: "
            f"{_deg(value_rad):.2f} deg not in [{_deg(lower_rad):.2f}, {_deg(upper_rad):.2f}] deg"
        )


class InfeasiblePlanError(BipedError):
    """A walking plan whose own ZMP leaves its own support: no controller walks it stably.

    Attributes:
        robot: Robot name.
        margin_m: The plan's smallest ZMP margin in its support in [m] (negative: outside).
        time_s: When the plan reaches it in [s].
    """

    def __init__(self, robot: str, margin_m: float, time_s: float) -> None:
        self.robot = robot
        self.margin_m = margin_m
        self.time_s = time_s
        super().__init__(
            f"{robot}'s plan puts its ZMP {-1000.0 * margin_m:.1f} mm outside its own support "
            f"polygon at t = {time_s:.2f} s, a walk no controller can keep stable; plan a "
            "slower or shorter step (or, for planar6, --hip zmp), or pass --force to simulate "
            "it anyway"
        )


def excerpt(value: object, limit: int = EXCERPT_CHARS) -> str:
    """A short ``repr`` of ``value`` for a message: at most ``limit`` characters.

    Long strings, numbers and deep or long containers are cut, the cut marked with "…"; the
    cost does not grow with the size of ``value``. A path is quoted whole up to
    :data:`PATH_CHARS` characters, so that the user can tell which file is meant.

    Args:
        value: Any value.
        limit: Longest result in characters (at least 2).
    """
    if isinstance(value, os.PathLike):
        return excerpt(os.fspath(value), max(limit, PATH_CHARS))
    text = _ShortRepr(limit).repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


class _ShortRepr(reprlib.Repr):
    """``reprlib`` with limits that keep a repr near ``limit`` characters."""

    def __init__(self, limit: int) -> None:
        super().__init__()
        self.maxlevel = 3
        self.maxstring = self.maxlong = self.maxother = limit + 2

    def repr_str(self, x: str, level: int) -> str:
        # Quote the start only (repr of the whole of a 10 MB string costs 10 MB); excerpt()
        # then cuts it and marks the cut.
        return repr(x[: self.maxstring])

    def repr_bytes(self, x: bytes, level: int) -> str:
        return repr(x[: self.maxstring])

    def repr_int(self, x: int, level: int) -> str:
        # str() of an int over 4300 digits raises; its size says enough.
        if x.bit_length() > 4 * self.maxlong:
            return f"<integer of {math.floor(x.bit_length() * math.log10(2)) + 1} digits>"
        return super().repr_int(x, level)


def _either(units: tuple[str, ...]) -> str:
    return units[0] if len(units) == 1 else ", ".join(units[:-1]) + " or " + units[-1]


def _deg(angle_rad: float) -> float:
    return angle_rad * 57.29577951308232
