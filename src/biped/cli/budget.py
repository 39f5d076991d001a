"""What the commands share about resources: ``--decimate``, and a note when a run is long.

The memory check itself is :func:`biped.resources.check_size` (or ``check_memory``), on the
estimates of :mod:`biped.jobs.budget`.
"""

from __future__ import annotations

import sys

from biped.errors import ValidationError
from biped.resources import Estimate, format_bytes, format_duration

__all__ = ["KEPT", "LONG_S", "check_decimate", "interrupted_line", "note_kept", "note_long"]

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


KEPT: list[str] = []
"""Where this command kept unfinished output (``<out>.incomplete-<time>``), in order: the
line that says the command was interrupted names them (:func:`biped.cli.app.main`)."""


def note_kept(folder: object) -> None:
    """Note where a failed command's partial output is kept, and say so on stderr unless the
    command was interrupted (Ctrl-C, SIGTERM): then the one line saying so names it.

    Called while the failure is being handled (``run_folder``'s ``on_abandon``).
    """
    KEPT.append(str(folder))
    if not isinstance(sys.exc_info()[1], KeyboardInterrupt):
        print(f"biped: the unfinished output is kept in {folder}", file=sys.stderr, flush=True)


def interrupted_line(what: str) -> str:
    """The line an interrupted command ends with: ``what`` happened, and what was kept.

    Args:
        what: ``"interrupted"``, ``"terminated"``, or either with its reason.
    """
    if KEPT:
        return f"biped: {what}; the unfinished output is kept in {', '.join(KEPT)}"
    return f"biped: {what}; nothing was kept (no output had been written)"
