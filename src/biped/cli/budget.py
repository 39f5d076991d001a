"""What the commands share about resources: ``--decimate``, and a note when a run is long.

The memory check itself is :func:`biped.resources.check_size` (or ``check_memory``), on the
estimates of :mod:`biped.jobs.budget`.
"""

from __future__ import annotations

import sys

from biped.errors import ValidationError
from biped.resources import Estimate, format_bytes, format_duration

__all__ = ["LONG_S", "check_decimate", "note_kept", "note_long"]

LONG_S = 120.0
"""A run estimated to take longer than this [s] says so on stderr before it starts."""


def check_decimate(decimate: int) -> int:
    """``--decimate``: an integer >= 1."""
    if isinstance(decimate, bool) or not isinstance(decimate, int) or decimate < 1:
        raise ValidationError("--decimate", decimate, "an integer >= 1 (1 writes every sample)")
    return decimate


def note_long(estimate: Estimate) -> Estimate:
    """Print one line on stderr when ``estimate`` is longer than :data:`LONG_S`; return it."""
    if estimate.time_s > LONG_S:
        print(
            f"biped: this run takes about {format_duration(estimate.time_s)} here "
            f"(peak memory about {format_bytes(estimate.memory_bytes)})",
            file=sys.stderr,
            flush=True,
        )
    return estimate


def note_kept(folder: object) -> None:
    """Say on stderr where an interrupted command's partial output is kept."""
    print(f"biped: the unfinished output is kept in {folder}", file=sys.stderr, flush=True)
