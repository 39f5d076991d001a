"""Parameter files: TOML tables whose every value names its unit and its source.

A parameter file holds sections of entries written as inline tables::

    [geometry]
    l1 = { value = 0.3, unit = "m", source = "seed 000, Table 4.1" }

Values are converted to SI on load (``deg`` becomes rad, ``mm`` becomes m), so code never
sees degrees. An override file uses the same layout and may give a bare number instead of an
inline table; its number is read in the unit of the entry it overrides. Files named by the
user are read by :func:`load_toml` (:mod:`biped.param_file`), which refuses anything but a
small regular UTF-8 TOML file.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from typing import Any

from biped.errors import ValidationError
from biped.param_file import load_toml

__all__ = ["Quantity", "load_data_file", "load_toml", "merge_overrides"]

# Factor from the unit as written to SI.
_TO_SI: dict[str, float] = {
    "m": 1.0,
    "mm": 1e-3,
    "cm": 1e-2,
    "rad": 1.0,
    "deg": math.pi / 180.0,
    "s": 1.0,
    "ms": 1e-3,
    "kg": 1.0,
    "g": 1e-3,
    "Hz": 1.0,
    "m/s^2": 1.0,
    "ratio": 1.0,
    "count": 1.0,
    "1": 1.0,
    "ohm": 1.0,
    "H": 1.0,
    "mH": 1e-3,
    "V": 1.0,
    "A": 1.0,
    "N*m": 1.0,
    "N*m/A": 1.0,
    "N*m*s/rad": 1.0,
    "kg*m^2": 1.0,
    "%": 1e-2,
    "%/rad": 1e-2,
    "%*s/rad": 1e-2,
    "%/(rad*s)": 1e-2,
    "V/rad": 1.0,
    "V*s/rad": 1.0,
    "V/(rad*s)": 1.0,
}


@dataclass(frozen=True)
class Quantity:
    """One parameter: its value in SI and where it came from.

    Attributes:
        value: Value in SI units (angles in [rad]).
        unit: Unit the file wrote the value in (``deg`` for angles given in degrees).
        source: Where the number comes from (thesis, table, equation, or "assumed: why").
    """

    value: float
    unit: str
    source: str

    @property
    def value_as_written(self) -> float:
        """The value in the unit of the file."""
        return self.value / _TO_SI[self.unit]


Section = dict[str, Quantity]


def load_data_file(name: str) -> dict[str, Section]:
    """Load one of the parameter files shipped in ``biped/robots/data``.

    Args:
        name: File name, e.g. ``"planar6.toml"``.

    Returns:
        Mapping from section name to its quantities in SI.
    """
    text = resources.files("biped.robots").joinpath("data", name).read_text(encoding="utf-8")
    raw = tomllib.loads(text)
    return {
        section: _parse_section(section, entries)
        for section, entries in raw.items()
        if isinstance(entries, dict) and section != "meta"
    }


def _parse_section(section: str, entries: dict[str, Any]) -> Section:
    parsed: Section = {}
    for key, entry in entries.items():
        where = f"{section}.{key}"
        if not isinstance(entry, dict) or not {"value", "unit", "source"} <= entry.keys():
            raise ValidationError(where, entry, "an inline table with value, unit and source")
        unit = entry["unit"]
        if unit not in _TO_SI:
            raise ValidationError(f"{where}.unit", unit, f"one of {sorted(_TO_SI)}")
        value = entry["value"]
        if not isinstance(value, int | float) or isinstance(value, bool):
            raise ValidationError(f"{where}.value", value, "a number")
        parsed[key] = Quantity(float(value) * _TO_SI[unit], unit, str(entry["source"]))
    return parsed


def merge_overrides(
    base: dict[str, Section], overrides: dict[str, Any], origin: str
) -> dict[str, Section]:
    """Return ``base`` with the entries of an override table replaced.

    Args:
        base: Parsed parameter file.
        overrides: Raw TOML tables: ``{section: {key: number or {value, unit}}}``.
        origin: Where the overrides come from, recorded as their source.

    Raises:
        ValidationError: An unknown section or key, a unit that does not convert, or a value
            that is not a number.
    """
    merged = {section: dict(entries) for section, entries in base.items()}
    for section, entries in overrides.items():
        if section == "meta":
            continue
        if section not in merged or not isinstance(entries, dict):
            raise ValidationError("section", section, f"one of {sorted(merged)}")
        for key, entry in entries.items():
            where = f"{section}.{key}"
            if key not in merged[section]:
                raise ValidationError(
                    where, entry, f"a key of [{section}]: {sorted(merged[section])}"
                )
            old = merged[section][key]
            if isinstance(entry, dict):
                unit = entry.get("unit", old.unit)
                value = entry.get("value")
            else:
                unit, value = old.unit, entry
            if unit not in _TO_SI:
                raise ValidationError(f"{where}.unit", unit, f"one of {sorted(_TO_SI)}")
            if not isinstance(value, int | float) or isinstance(value, bool):
                raise ValidationError(where, value, "a number")
            merged[section][key] = Quantity(float(value) * _TO_SI[unit], unit, origin)
    return merged
