"""The run log: one CSV row a control tick, flushed often enough that a crash loses < 1 s.

Seed 000 §2.3.2 lists "save the data" among the control program's duties. Each tick's row
goes into the file's buffer; the buffer is handed to the operating system (``flush``) at
least every ``flush_interval_s`` (0.25 s by default, at most 1 s), so a program killed at
any moment leaves every row older than that on disk, and the loop never waits on the disk
(no ``fsync`` in the loop; the file is synced once, when it is closed). Events (faults,
stops) go in the row's last column and to the ``biped.hw`` logger.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO

from biped.errors import ValidationError

__all__ = ["RunLog"]

LOGGER = logging.getLogger("biped.hw")


class RunLog:
    """A CSV log written row by row.

    Args:
        path: The file (its folder is created), or None to keep nothing on disk.
        columns: Column names (an ``event`` column is added at the end).
        header: Comment lines written first (``# `` is prepended).
        flush_interval_s: Longest time between two flushes in [s], in (0, 1].
    """

    def __init__(
        self,
        path: Path | None,
        columns: Sequence[str],
        header: Sequence[str] = (),
        flush_interval_s: float = 0.25,
    ) -> None:
        if not (math.isfinite(flush_interval_s) and 0.0 < flush_interval_s <= 1.0):
            raise ValidationError("flush_interval_s", flush_interval_s, "in (0, 1] s")
        self.path = path
        self.flush_interval_s = float(flush_interval_s)
        self.events: list[str] = []
        self._pending: list[str] = []
        self.rows = 0
        self._stream: IO[str] | None = None
        self._last_flush = time.monotonic()
        if path is not None:
            if path.exists() and path.is_dir():
                raise ValidationError("--log", str(path), "a file path (this is a folder)")
            path.parent.mkdir(parents=True, exist_ok=True)
            self._stream = path.open("w", encoding="utf-8", buffering=1 << 16)
            for line in header:
                self._stream.write(f"# {line}\n")
            self._stream.write(",".join([*columns, "event"]) + "\n")
            self._stream.flush()

    def event(self, text: str) -> None:
        """Record an event; it goes into the next row and to the logger.

        Args:
            text: Short description, e.g. ``"bad_crc:left"``.
        """
        self.events.append(text)
        LOGGER.info(text)
        self._pending.append(text)

    def row(self, values: Sequence[float]) -> None:
        """Write one tick's row (and the events since the last row).

        Args:
            values: One number per column.
        """
        pending, self._pending = self._pending, []
        self.rows += 1
        if self._stream is None:
            return
        text = ",".join(repr(float(v)) for v in values)  # shortest exact decimal
        self._stream.write(f"{text},{';'.join(pending)}\n")
        now = time.monotonic()
        if now - self._last_flush >= self.flush_interval_s:
            self._stream.flush()
            self._last_flush = now

    def close(self) -> None:
        """Flush, sync and close the file (idempotent)."""
        if self._stream is None:
            return
        if self._pending:
            self._stream.write(f"# events after the last row: {';'.join(self._pending)}\n")
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        self._stream = None
