"""The lock files of ``requirements/``: every package ``make test``, ``make demo`` and CI install.

``pyproject.toml`` keeps ranges for the library's users; a development install takes exact
versions, each with its hashes, from a lock file, so that a fresh clone installs what the
suite last passed with, whatever has been released since. One lock file per set of extras
that the Makefile installs (``make test EXTRAS=dev,drake`` reads ``requirements/dev-drake.txt``),
plus ``build.txt``: pip itself and the build back end (``[build-system] requires``), which
the editable install then uses without build isolation.

Every set is resolved for all platforms (``uv pip compile --universal``), so a lock made on
x86_64 Linux installs on aarch64 and macOS as well, for Python 3.11 and newer.

Usage::

    python tools/lock.py            # refresh: keep every pin that still fits pyproject.toml
    python tools/lock.py --upgrade  # refresh and take the newest versions that fit
    python tools/lock.py --check    # exit 1 where a lock and pyproject.toml disagree

``make lock`` runs the first with uv at the version pinned in the Makefile; ``make
lock-check`` (which CI runs) the last. The check reads pyproject.toml and each lock file and
fails where a requirement (of the dependencies or of the set's extras) is not pinned, or is
pinned at a version outside its range, or where a lock file is missing or not hashed.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

from packaging.markers import Marker
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parent.parent
LOCKS = ROOT / "requirements"
# The sets of extras the Makefile and CI install; each gets requirements/<a>-<b>.txt.
SETS: tuple[tuple[str, ...], ...] = (
    ("dev",),
    ("dev", "drake"),
    ("dev", "models"),
    ("dev", "drake", "models"),
)
# The widest set, resolved first; the others are constrained to its versions so that every
# lock file pins a package at the same version.
WIDEST = SETS[-1]
BUILD = "build"
# The interpreters the locks serve (pyproject's requires-python is >=3.11).
PYTHON = "3.11"
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)\s*(?:;\s*([^\\]+?))?\s*\\?$")


def lock_path(extras: tuple[str, ...]) -> Path:
    """The lock file of a set of extras."""
    return LOCKS / f"{'-'.join(extras)}.txt"


@dataclass(frozen=True)
class Pin:
    """One ``name==version`` line of a lock file, with its environment marker."""

    name: str
    version: Version
    marker: Marker | None
    hashed: bool


def read_pins(path: Path) -> list[Pin]:
    """The pins of a lock file (``name==version [; marker] \\`` then ``--hash=`` lines)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    pins: list[Pin] = []
    for number, line in enumerate(lines):
        match = _PIN.match(line)
        if match is None:
            continue
        name, version, marker = match.groups()
        hashed = number + 1 < len(lines) and lines[number + 1].strip().startswith("--hash=")
        pins.append(
            Pin(
                canonicalize_name(name),
                Version(version),
                Marker(marker) if marker else None,
                hashed,
            )
        )
    return pins


def _project() -> dict[str, object]:
    with (ROOT / "pyproject.toml").open("rb") as handle:
        data: dict[str, object] = tomllib.load(handle)
    return data


def requirements_of(extras: tuple[str, ...]) -> list[Requirement]:
    """pyproject's dependencies and those of ``extras``, each marker taken for that extra."""
    project = _project()["project"]
    assert isinstance(project, dict)
    found = [Requirement(text) for text in project["dependencies"]]
    optional = project.get("optional-dependencies", {})
    for extra in extras:
        if extra not in optional:
            raise SystemExit(f"pyproject.toml has no extra {extra!r}; it has {sorted(optional)}")
        found += [Requirement(text) for text in optional[extra]]
    return found


def build_requirements() -> list[Requirement]:
    """What an editable install builds with: pip and ``[build-system] requires``."""
    system = _project()["build-system"]
    assert isinstance(system, dict)
    return [Requirement("pip"), *(Requirement(text) for text in system["requires"])]


def disagreements(
    requirements: list[Requirement], path: Path, extras: tuple[str, ...]
) -> list[str]:
    """Why ``path`` does not lock ``requirements`` (one line each), or nothing."""
    if not path.is_file():
        return [f"{path.relative_to(ROOT)} is missing: run `make lock`"]
    pins = read_pins(path)
    problems = [
        f"{path.relative_to(ROOT)}: {pin.name}=={pin.version} has no --hash lines"
        for pin in pins
        if not pin.hashed
    ]
    environment = {"extra": extras[0] if extras else ""}
    for requirement in requirements:
        name = canonicalize_name(requirement.name)
        for extra in extras or ("",):
            environment["extra"] = extra
            if requirement.marker is None or requirement.marker.evaluate(environment):
                break
        else:
            continue
        matching = [pin for pin in pins if pin.name == name]
        if not matching:
            problems.append(
                f"{path.relative_to(ROOT)} does not pin {requirement.name} "
                f"(pyproject.toml asks for {requirement}): run `make lock`"
            )
            continue
        outside = [pin for pin in matching if pin.version not in requirement.specifier]
        problems += [
            f"{path.relative_to(ROOT)} pins {requirement.name}=={pin.version}, outside "
            f"pyproject.toml's {requirement.specifier}: run `make lock`"
            for pin in outside
        ]
    return problems


def check() -> int:
    """Print every disagreement between pyproject.toml and the lock files; 1 if any."""
    problems = disagreements(build_requirements(), lock_path((BUILD,)), ())
    for extras in SETS:
        problems += disagreements(requirements_of(extras), lock_path(extras), extras)
    for line in problems:
        print(line, file=sys.stderr)
    if not problems:
        print(f"requirements/: {len(SETS) + 1} lock files agree with pyproject.toml")
    return 1 if problems else 0


def _compile(args: list[str], out: Path, upgrade: bool) -> None:
    uv = shutil.which("uv") or str(Path(sys.executable).with_name("uv"))
    command = [
        uv,
        "pip",
        "compile",
        *args,
        "--universal",
        "--python-version",
        PYTHON,
        "--generate-hashes",
        "--custom-compile-command",
        "make lock",
        "--quiet",
        "-o",
        str(out.relative_to(ROOT)),
        *(["--upgrade"] if upgrade else []),
    ]
    subprocess.run(command, cwd=ROOT, check=True)


def refresh(upgrade: bool) -> None:
    """Write every lock file again (the widest set first, the others constrained to it)."""
    LOCKS.mkdir(exist_ok=True)
    build_in = LOCKS / "build.in"
    build_in.write_text(
        "# What `make` builds biped with (tools/lock.py writes this file)\n"
        + "".join(f"{requirement}\n" for requirement in build_requirements()),
        encoding="utf-8",
    )
    _compile(["requirements/build.in"], lock_path((BUILD,)), upgrade)
    widest = lock_path(WIDEST)
    _compile(["pyproject.toml", *_extra_args(WIDEST)], widest, upgrade)
    for extras in SETS[:-1]:
        constraint = ["-c", str(widest.relative_to(ROOT))]
        _compile(["pyproject.toml", *_extra_args(extras), *constraint], lock_path(extras), upgrade)


def _extra_args(extras: tuple[str, ...]) -> list[str]:
    return [part for extra in extras for part in ("--extra", extra)]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--check", action="store_true", help="compare, write nothing")
    group.add_argument("--upgrade", action="store_true", help="take the newest versions")
    options = parser.parse_args()
    if options.check:
        return check()
    refresh(upgrade=options.upgrade)
    return check()


if __name__ == "__main__":
    sys.exit(main())
