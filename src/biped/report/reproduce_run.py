"""Which run made a ``biped reproduce`` report: the code, the libraries, the machine, the day.

A report's numbers depend on the commit (and on any edit not committed), on the numerical
libraries and, to the last digits, on the CPU; :func:`this_run` names them so that a reader
can tell two reports apart and rerun the one they hold.
"""

from __future__ import annotations

import datetime
import platform
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import biped
from biped.report.run_cache import dependency_versions, source_hash

__all__ = ["RunIdentity", "this_run"]


@dataclass(frozen=True)
class RunIdentity:
    """What made a report.

    Attributes:
        commit: The git commit of the sources (``"unknown"`` outside a git checkout).
        dirty: Whether the checkout had changes not committed (None when unknown).
        source_hash: SHA-256 of every module and data file of the package
            (:func:`biped.report.run_cache.source_hash`).
        python: Python's version.
        libraries: The numerical libraries' versions, by name.
        date_utc: When the report was made (ISO 8601, UTC, to the second).
        host_cpu: The machine's CPU model and architecture.
    """

    commit: str
    dirty: bool | None
    source_hash: str
    python: str
    libraries: dict[str, str] = field(default_factory=dict)
    date_utc: str = ""
    host_cpu: str = ""

    def line(self) -> str:
        """The identity in one line of text, for a report's header."""
        tree = {True: " (with changes not committed)", False: " (clean)", None: ""}[self.dirty]
        libraries = ", ".join(f"{name} {version}" for name, version in self.libraries.items())
        return (
            f"commit {self.commit}{tree}, sources {self.source_hash[:16]}, Python "
            f"{self.python}, {libraries}; {self.date_utc} on {self.host_cpu}"
        )

    def as_dict(self) -> dict[str, object]:
        """A JSON-ready mapping."""
        return {
            "commit": self.commit,
            "dirty": self.dirty,
            "source_hash": self.source_hash,
            "python": self.python,
            "libraries": dict(self.libraries),
            "date_utc": self.date_utc,
            "host_cpu": self.host_cpu,
        }


def _git(folder: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", "-C", str(folder), *args],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return done.stdout if done.returncode == 0 else None


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return f"{line.split(':', 1)[1].strip()} ({platform.machine()})"
    except OSError:
        pass
    return f"{platform.processor() or 'unknown CPU'} ({platform.machine()})"


def this_run() -> RunIdentity:
    """The identity of the run now: commit, changes, source hash, versions, date, CPU."""
    package = Path(biped.__file__).parent
    commit = _git(package, "rev-parse", "HEAD")
    # Only the package's own files count: a report is made by src/biped, not by the tests.
    changes = _git(package, "status", "--porcelain", "--", ".") if commit else None
    return RunIdentity(
        commit=commit.strip() if commit else "unknown",
        dirty=None if changes is None else bool(changes.strip()),
        source_hash=source_hash(),
        python=platform.python_version(),
        libraries=dependency_versions(),
        date_utc=datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        host_cpu=_cpu(),
    )
