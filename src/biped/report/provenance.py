"""Where a report comes from: the command that made it, the versions, the parameters changed.

A reader of a report folder should be able to make it again: :class:`Provenance` holds the
command line (or, for a library call, its Python equivalent), the versions of biped, Python,
MuJoCo and NumPy, and every parameter that differs from the robot's shipped defaults with its
old and new value as written and its unit (:func:`parameter_changes`).
"""

from __future__ import annotations

import platform
import time
from dataclasses import dataclass
from importlib import metadata

from biped.params import ParameterSet

__all__ = ["ParameterChange", "Provenance", "parameter_changes", "versions"]

# The packages whose versions a report names, as their distributions are called.
_PACKAGES = (("biped", "biped"), ("MuJoCo", "mujoco"), ("NumPy", "numpy"))


def versions() -> dict[str, str]:
    """biped's, Python's, MuJoCo's and NumPy's versions (``"not installed"`` for one that is
    missing); read from the installed distributions, without importing MuJoCo."""
    found = {"Python": platform.python_version()}
    for label, distribution in _PACKAGES:
        try:
            found[label] = metadata.version(distribution)
        except metadata.PackageNotFoundError:
            found[label] = "not installed"
    if found["biped"] == "not installed":
        from biped import __version__

        found["biped"] = __version__
    return {label: found[label] for label in ("biped", "Python", "MuJoCo", "NumPy")}


@dataclass(frozen=True)
class ParameterChange:
    """One parameter that differs from the robot's shipped default.

    Attributes:
        key: ``"section.key"`` in the robot's parameter file.
        old: The shipped value as its file writes it.
        old_unit: Its unit.
        new: The value the run used, as the override wrote it.
        new_unit: Its unit.
        source: Where the override came from (a file's path, ``"notebook"``).
    """

    key: str
    old: float
    old_unit: str
    new: float
    new_unit: str
    source: str


def parameter_changes(shipped: ParameterSet, used: ParameterSet) -> tuple[ParameterChange, ...]:
    """Every entry an override replaced (:attr:`ParameterSet.overridden`), old and new.

    Args:
        shipped: The robot's shipped parameters.
        used: The parameters the run used.
    """
    changes = []
    for key in used.overridden:
        section, _, name = key.partition(".")
        new = used.sections[section][name]
        old = shipped.sections.get(section, {}).get(name)
        changes.append(
            ParameterChange(
                key,
                old.value_as_written if old is not None else float("nan"),
                old.unit if old is not None else new.unit,
                new.value_as_written,
                new.unit,
                new.source,
            )
        )
    return tuple(changes)


@dataclass(frozen=True)
class Provenance:
    """How a report was made.

    Attributes:
        command: The command line that made it, or its Python equivalent for a library call.
        versions: Package → version (:func:`versions`).
        parameters_file: The robot's parameter file the run started from.
        changes: Every parameter that differs from that file's.
        created: When the report was written, local time (ISO 8601).
    """

    command: str
    versions: dict[str, str]
    parameters_file: str
    changes: tuple[ParameterChange, ...] = ()
    created: str = ""

    @classmethod
    def of_run(cls, command: str, shipped: ParameterSet, used: ParameterSet) -> Provenance:
        """The provenance of a run made now.

        Args:
            command: The command line, or its Python equivalent.
            shipped: The robot's shipped parameters.
            used: The parameters the run used.
        """
        return cls(
            command,
            versions(),
            used.file,
            parameter_changes(shipped, used),
            time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        )
