"""The values the theses print for their computed results (``theses.toml``), for the report.

Each section is one table or section of a thesis (``s001_sec_3_5_2``); each entry has its
value, unit and where it is printed. :func:`printed` gives the number as the thesis prints
it (in the unit written: degrees stay degrees), :func:`words` the words of a table that
prints no numbers (seed 001, Table 3.3), :func:`printed_text` the digits as printed
(``20.40``, not ``20.4``).
"""

from __future__ import annotations

import re
import tomllib
from functools import cache
from importlib import resources

from biped.params import Quantity, Section, load_data_file
from biped.report.reproduce import Coverage

__all__ = [
    "THESES_FILE",
    "inventory",
    "printed",
    "printed_text",
    "quantity",
    "section",
    "words",
]

THESES_FILE = "theses.toml"
"""The data file of the theses' printed results."""


def section(name: str) -> Section:
    """One section of ``theses.toml`` (values in SI)."""
    return load_data_file(THESES_FILE)[name]


def quantity(name: str, key: str) -> Quantity:
    """One entry of ``theses.toml``.

    Args:
        name: Section.
        key: Entry.
    """
    return section(name)[key]


def printed(name: str, key: str) -> float:
    """The number as the thesis prints it, in the unit of the file (``deg``, ``mm``).

    Args:
        name: Section (``"s001_sec_3_5_2"``).
        key: Entry.
    """
    return quantity(name, key).value_as_written


def _text() -> str:
    return resources.files("biped.robots").joinpath("data", THESES_FILE).read_text("utf-8")


_SECTION = re.compile(r"^\[([A-Za-z0-9_]+)\]\s*$")
_ENTRY = re.compile(r"^([A-Za-z0-9_]+) = \{ value = ([^,\s]+),")


@cache
def _literals() -> dict[tuple[str, str], str]:
    # The value's literal as written in the file, which keeps the thesis' digits (a TOML
    # float forgets the trailing 0 of 20.40).
    found: dict[tuple[str, str], str] = {}
    name = ""
    for line in _text().splitlines():
        if header := _SECTION.match(line):
            name = header.group(1)
        elif entry := _ENTRY.match(line):
            found[(name, entry.group(1))] = entry.group(2)
    return found


def printed_text(name: str, key: str) -> str:
    """The number with the digits the thesis prints (``"5.825"``, ``"20.40"``, ``"125690"``).

    Args:
        name: Section (``"s000_table_6_1"``).
        key: Entry.

    Raises:
        KeyError: No such entry in ``theses.toml``.
    """
    literal = _literals()[(name, key)]
    if float(literal) != printed(name, key):
        raise ValueError(f"theses.toml: {name}.{key} = {literal} is not read as written")
    return literal


@cache
def _meta() -> dict[str, object]:
    meta = tomllib.loads(_text())["meta"]
    assert isinstance(meta, dict)
    return meta


def words(key: str) -> tuple[str, ...]:
    """The words of a table that prints no numbers (``[meta.words]``)."""
    found = _meta()["words"]
    assert isinstance(found, dict)
    return tuple(str(w) for w in found[key])


def inventory() -> tuple[Coverage, ...]:
    """Every numbered figure and table of both theses and the rows that answer it
    (``[[meta.inventory]]``), in the theses' order."""
    found = _meta()["inventory"]
    if not isinstance(found, list):
        raise TypeError("theses.toml: [[meta.inventory]] is not an array of tables")
    return tuple(
        Coverage(
            thesis=str(item["thesis"]),
            items=str(item["items"]),
            what=str(item["what"]),
            rows=tuple(str(r) for r in item["rows"]),
            reason=str(item["reason"]),
        )
        for item in found
    )
