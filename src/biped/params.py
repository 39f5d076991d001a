"""Parameter files: TOML tables whose every value names its unit and its source.

A parameter file holds sections of entries written as inline tables::

    [geometry]
    l1 = { value = 0.3, unit = "m", source = "seed 000, Table 4.1" }

Values are converted to SI on load (``deg`` becomes rad, ``mm`` becomes m), so code never
sees degrees. An override file uses the same layout and may give a bare number instead of an
inline table; its number is read in the unit of the entry it overrides.

Every value is checked on load, those of the shipped files as those of an override: its unit
must be of the kind of the entry (:mod:`biped.units`: a length in m, mm or cm, never in deg),
its value finite and within the range of that kind, and a count a whole number. Errors name
the key and quote the value and unit as written. Files named by the user are read by
:func:`load_toml` (:mod:`biped.param_file`), which refuses anything but a small regular
UTF-8 TOML file. docs/parameters.md describes the format for users.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from types import MappingProxyType
from typing import Any

from biped.errors import ValidationError
from biped.param_file import load_toml
from biped.units import UNIT_KINDS, kind_of_unit, to_si

__all__ = [
    "ParameterSet",
    "Quantity",
    "in_file_terms",
    "load_data_file",
    "load_toml",
    "merge_overrides",
]

# Factor from the unit as written to SI.
_TO_SI: dict[str, float] = {unit: factor for kind in UNIT_KINDS for unit, factor in kind.units}
# Fields of an entry written as a table.
_ENTRY_FIELDS = frozenset({"value", "unit", "source"})


@dataclass(frozen=True)
class Quantity:
    """One parameter: its value in SI and where it came from.

    Attributes:
        value: Value in SI units (angles in [rad]).
        unit: Unit the file wrote the value in (``deg`` for angles given in degrees).
        source: Where the number comes from (thesis, table, equation, or "assumed: why").
        written: The number exactly as the file wrote it, None if not known (then
            :attr:`value_as_written` converts back); not compared.
    """

    value: float
    unit: str
    source: str
    written: float | None = field(default=None, compare=False, repr=False)

    @property
    def value_as_written(self) -> float:
        """The value in the unit of the file."""
        if self.written is not None:
            return self.written
        return self.value / _TO_SI[self.unit]


Section = Mapping[str, Quantity]


def load_data_file(name: str) -> dict[str, Section]:
    """Load one of the parameter files shipped in ``biped/robots/data``.

    Args:
        name: File name, e.g. ``"planar6.toml"``.

    Returns:
        Mapping from section name to its quantities in SI (a fresh copy the caller may
        change).
    """
    return {section: dict(entries) for section, entries in _shipped(name).items()}


@cache
def _shipped(name: str) -> dict[str, Section]:
    # Parsed once per process: the shipped files do not change while it runs, and every
    # caller gets copies (load_data_file, ParameterSet's read-only views).
    text = resources.files("biped.robots").joinpath("data", name).read_text(encoding="utf-8")
    raw = tomllib.loads(text)
    return {
        section: _parse_section(section, entries)
        for section, entries in raw.items()
        if isinstance(entries, dict) and section != "meta"
    }


@dataclass(frozen=True)
class ParameterSet:
    """Every parameter of one robot: the sections of its file in SI, overrides applied.

    A robot keeps all its numbers in one file (geometry, masses, motors, physics and
    contacts, controller gains, hardware, the verdict's thresholds); a run reads it once,
    here, and passes this record down, so a library user walks the robot with their own
    values by passing their own set (:meth:`with_overrides`), not by editing files.

    Attributes:
        file: The shipped file it starts from (``"planar6.toml"``).
        sections: Section name → key → :class:`Quantity`, read-only.
        overridden: ``"section.key"`` of every entry an override replaced, in the order
            given; each such entry's :attr:`Quantity.source` is where the override came from.
    """

    file: str
    sections: Mapping[str, Mapping[str, Quantity]]
    overridden: tuple[str, ...] = ()

    @classmethod
    def shipped(cls, file: str) -> ParameterSet:
        """The shipped file, unchanged.

        Args:
            file: File name in ``biped/robots/data`` (``"spatial10.toml"``).
        """
        return cls(file, _frozen(_shipped(file)))

    def section(self, name: str) -> Mapping[str, Quantity]:
        """One section.

        Args:
            name: Section name (``"contact"``).

        Raises:
            ValidationError: The file has no such section; the error lists those it has.
        """
        if name not in self.sections:
            raise ValidationError(f"{self.file} section", name, f"one of {sorted(self.sections)}")
        return self.sections[name]

    def value(self, section: str, key: str) -> float:
        """One value in SI.

        Args:
            section: Section name (``"contact"``).
            key: Key in the section (``"friction"``).

        Raises:
            ValidationError: No such section or key; the error lists those there are.
        """
        entries = self.section(section)
        if key not in entries:
            raise ValidationError(f"{self.file} [{section}]", key, f"one of {sorted(entries)}")
        return entries[key].value

    @property
    def timestep_s(self) -> float:
        """Physics timestep in [s] (``simulation.timestep``)."""
        return self.value("simulation", "timestep")

    def with_overrides(self, overrides: Mapping[str, Any], origin: str) -> ParameterSet:
        """This set with the entries of an override table replaced.

        Args:
            overrides: ``{section: {key: number or {value, unit}}}`` as in an override file
                (:func:`merge_overrides` says what each entry may be).
            origin: Where the overrides come from (a file's path, ``"notebook"``), recorded
                as each replaced entry's source.

        Raises:
            UnitError: A unit unknown or of another kind than the entry's.
            ValidationError: An unknown section or key, or a bad value, named by its key.
        """
        plain = {name: dict(entries) for name, entries in self.sections.items()}
        merged = merge_overrides(plain, overrides, origin)
        changed = tuple(
            f"{section}.{key}"
            for section, entries in overrides.items()
            if section != "meta" and isinstance(entries, Mapping)
            for key in entries
        )
        keys = self.overridden + tuple(k for k in changed if k not in self.overridden)
        return ParameterSet(self.file, _frozen(merged), keys)

    def with_file(self, path: str | os.PathLike[str]) -> ParameterSet:
        """This set with an override file applied (``--params``).

        Args:
            path: The override file, read by :func:`load_toml`.

        Raises:
            ValidationError: The file cannot be read, or an entry is bad (named by its key).
        """
        return self.with_overrides(load_toml(path), str(path))

    def plain(self) -> dict[str, Section]:
        """The sections as plain dicts (a copy), for builders that take them."""
        return {name: dict(entries) for name, entries in self.sections.items()}

    def as_dict(self) -> dict[str, object]:
        """The set as JSON can hold it: each value as written, with its unit and source.

        ``overridden`` lists the entries an override replaced; each of them names where the
        override came from as its source.
        """
        return {
            "file": self.file,
            "overridden": list(self.overridden),
            "sections": {
                name: {
                    key: {"value": q.value_as_written, "unit": q.unit, "source": q.source}
                    for key, q in entries.items()
                }
                for name, entries in self.sections.items()
            },
        }


def _frozen(sections: Mapping[str, Mapping[str, Quantity]]) -> Mapping[str, Mapping[str, Quantity]]:
    return MappingProxyType(
        {name: MappingProxyType(dict(entries)) for name, entries in sections.items()}
    )


def _parse_section(section: str, entries: dict[str, Any]) -> Section:
    parsed: dict[str, Quantity] = {}
    for key, entry in entries.items():
        where = f"{section}.{key}"
        if not isinstance(entry, dict) or not {"value", "unit", "source"} <= entry.keys():
            raise ValidationError(where, entry, "an inline table with value, unit and source")
        value, unit = entry["value"], entry["unit"]
        parsed[key] = Quantity(to_si(where, value, unit), unit, str(entry["source"]), value)
    return parsed


def merge_overrides(
    base: Mapping[str, Section], overrides: Mapping[str, Any], origin: str
) -> dict[str, Section]:
    """Return ``base`` with the entries of an override table replaced.

    An entry is a bare number, read in the unit of the entry it replaces, or a table with
    ``value`` and optionally ``unit`` (of the same kind as the entry's: a length in m, mm or
    cm) and ``source`` (not kept: the entry's source becomes ``origin``).

    Args:
        base: Parsed parameter file.
        overrides: Raw TOML tables: ``{section: {key: number or {value, unit}}}``.
        origin: Where the overrides come from, recorded as their source.

    Raises:
        UnitError: A unit that is unknown or of another kind than the entry's.
        ValidationError: An unknown section or key, or a value that is not a number, not
            finite, outside the range of its kind, or not whole where the entry is a count;
            the error names the key and quotes the value and unit as written.
    """
    if not isinstance(overrides, Mapping):
        raise ValidationError("overrides", overrides, "tables of sections")
    merged: dict[str, dict[str, Quantity]] = {
        section: dict(entries) for section, entries in base.items()
    }
    for section, entries in overrides.items():
        if section == "meta":
            continue
        if section not in merged:
            raise ValidationError("section", section, f"one of {sorted(merged)}")
        if not isinstance(entries, Mapping):
            raise ValidationError(section, entries, f"a table of [{section}] entries")
        for key, entry in entries.items():
            where = f"{section}.{key}"
            if key not in merged[section]:
                raise ValidationError(
                    where, entry, f"a key of [{section}]: {sorted(merged[section])}"
                )
            old = merged[section][key]
            if isinstance(entry, Mapping):
                unknown = sorted(str(name) for name in entry.keys() - _ENTRY_FIELDS)
                if unknown or "value" not in entry:
                    problem = f"unknown {unknown}" if unknown else "no value"
                    raise ValidationError(
                        where, entry, f"a number or a table of value, unit, source ({problem})"
                    )
                unit, value = entry.get("unit", old.unit), entry["value"]
            else:
                unit, value = old.unit, entry
            si = to_si(where, value, unit, kind_of_unit(old.unit))
            merged[section][key] = Quantity(si, unit, origin, value)
    return dict(merged)


def in_file_terms(
    error: ValidationError, sections: Mapping[str, Section], keys: Mapping[str, str] | None = None
) -> ValidationError:
    """An error about one entry restated with the file's key and the value as written.

    A record built from parameter sections checks its fields in SI and names them as it
    spells them (``z_cd_m = 0.56``); the user wrote ``posture.z_cd = 56 cm``.

    Args:
        error: Raised by the record.
        sections: The sections the record was built from.
        keys: The file key (``"section.key"``) of each field name the record uses in its
            errors, where the two differ; a field already spelt ``section.key`` needs none.

    Returns:
        The restated error, or ``error`` itself when it is not about one entry of
        ``sections``.
    """
    key = (keys or {}).get(error.field, error.field)
    section, _, name = key.partition(".")
    quantity = sections.get(section, {}).get(name)
    if quantity is None:
        return error
    return ValidationError(key, quantity.value_as_written, error.valid, quantity.unit)
