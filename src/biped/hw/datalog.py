"""The run log: one CSV row a control tick, flushed often enough that a crash loses < 1 s.

Seed 000 §2.3.2 lists "save the data" among the control program's duties. Each tick's row
goes into the file's buffer; the buffer is handed to the operating system (``flush``) at
least every ``flush_interval_s`` (0.25 s by default, at most 1 s), so a program killed at
any moment leaves every row older than that on disk, and the loop never waits on the disk
(no ``fsync`` in the loop; the file is synced once, when it is closed). Events (faults,
stops) go in the row's last column and to the ``biped.hw`` logger as they happen: a fault
of the link or a board (:data:`EVENT_WARNINGS`) and a stop other than ``completed`` as a
warning, with what it means; anything else as INFO. With ``background=True`` (the
real-time programs) the loop does not even format or write: each row is handed to a writer
thread of the log's own, which formats it and writes it out at the same flush interval.
"""

from __future__ import annotations

import contextlib
import errno
import logging
import math
import os
import queue
import threading
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

from biped.errors import ValidationError

__all__ = ["EVENT_WARNINGS", "RunLog", "describe_event"]

LOGGER = logging.getLogger("biped.hw")

EVENT_WARNINGS = {
    "bad_crc": "a frame failed its CRC (corrupted on the line)",
    "sync_lost": "lost the frame sync (bytes missing or corrupted)",
    "dropped": "frames missing from the board's numbering (lost on the line)",
    "reboot": "the board is rebooting",
    "reset": "the board restarted; its counters are re-referenced on its last angles",
    "board_fault": "the board faulted",
    "skipped": "control ticks skipped (the loop fell behind its deadlines)",
    "stalled": "the control loop stalled",
    "interrupted": "interrupted (Ctrl-C)",
}
"""The events logged as warnings (``kind:where:how many``), by kind, and what each means."""


def describe_event(text: str) -> tuple[int, str]:
    """The logging level of an event and its message: the event, then what it means.

    Args:
        text: The event as the log records it, e.g. ``"bad_crc:left leg"``.
    """
    kind, _, rest = text.partition(":")
    if kind == "stop":
        level = logging.INFO if rest == "completed" else logging.WARNING
        return level, f"{text}: the run stopped ({rest})"
    meaning = EVENT_WARNINGS.get(kind)
    if meaning is None:
        return logging.INFO, text
    return logging.WARNING, f"{text}: {meaning}"


class RunLog:
    """A CSV log written row by row; a write error never raises, it sets :attr:`error`.

    Rows go to the file in whole rows only: the log is written from its own buffer with
    ``os.write``, and when a write fails (a full disk, a vanished drive) the file is cut
    back to the end of the last row that was written whole, the log stops taking rows and
    :attr:`error` says why. The control programs check it every tick and stop the robot
    safely (stop reason ``log_error``).

    Args:
        path: The file (its folder is created), or None to keep nothing on disk.
        columns: Column names (an ``event`` column is added at the end).
        header: Comment lines written first (``# `` is prepended).
        flush_interval_s: Longest time between two flushes in [s], in (0, 1].
        background: Format and write the rows in a thread of the log's own, so that
            :meth:`row` only queues them (:attr:`error` is then set by that thread, a row
            or two after the failing write).

    Raises:
        ValidationError: The path is a folder, or the file cannot be created.
    """

    def __init__(
        self,
        path: Path | None,
        columns: Sequence[str],
        header: Sequence[str] = (),
        flush_interval_s: float = 0.25,
        background: bool = False,
    ) -> None:
        if not (math.isfinite(flush_interval_s) and 0.0 < flush_interval_s <= 1.0):
            raise ValidationError("flush_interval_s", flush_interval_s, "in (0, 1] s")
        self.path = path
        self.flush_interval_s = float(flush_interval_s)
        self.events: list[str] = []
        self._pending: list[str] = []
        self.rows = 0
        self.error: str | None = None
        self._fd: int | None = None
        self._buffer: list[str] = []
        self._written = 0  # bytes on disk, every one of them part of a whole line
        self._last_flush = time.monotonic()
        if path is not None:
            if path.exists() and path.is_dir():
                raise ValidationError("--log", str(path), "a file path (this is a folder)")
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
            except OSError as error:
                raise ValidationError(
                    "--log", str(path), f"a file that can be written ({error.strerror})"
                ) from error
            self._buffer = [f"# {line}\n" for line in header]
            self._buffer.append(",".join([*columns, "event"]) + "\n")
            self.flush()
            if self.error is not None:
                raise ValidationError(
                    "--log", str(path), f"a file that can be written ({self.error})"
                )
        # Rows (values, events) or comment lines (None, text); None ends the thread.
        self._queue: queue.SimpleQueue[tuple[Sequence[float] | None, str] | None] | None = None
        self._writer: threading.Thread | None = None
        if background and self._fd is not None:
            self._queue = queue.SimpleQueue()
            self._writer = threading.Thread(target=self._write_rows, name="run log", daemon=True)
            self._writer.start()

    def event(self, text: str) -> None:
        """Record an event; it goes into the next row and to the logger.

        Args:
            text: Short description, e.g. ``"bad_crc:left"``.
        """
        self.events.append(text)
        level, message = describe_event(text)
        LOGGER.log(level, "%s", message)
        self._pending.append(text)

    def row(self, values: Iterable[float]) -> None:
        """Write one tick's row (and the events since the last row).

        Args:
            values: One number per column.
        """
        pending, self._pending = self._pending, []
        self.rows += 1
        if self._queue is not None:
            if self.error is None:  # a copy: the caller may reuse its array
                self._queue.put(([float(v) for v in values], ";".join(pending)))
            return
        if self._fd is None:
            return
        self._buffer.append(_line(values, pending))
        now = time.monotonic()
        if now - self._last_flush >= self.flush_interval_s:
            self.flush()
            self._last_flush = now

    def comment(self, text: str) -> None:
        """Write a comment line (``# text``) after the rows so far, e.g. a run's summary.

        Args:
            text: One line.
        """
        if self._queue is not None:
            self._queue.put((None, text))
        elif self._fd is not None:
            self._buffer.append(f"# {text}\n")

    def _write_rows(self) -> None:
        """The writer thread: format the queued rows, write them every flush interval."""
        rows = self._queue
        if rows is None:
            return
        while True:
            wait_s = self._last_flush + self.flush_interval_s - time.monotonic()
            item: tuple[Sequence[float] | None, str] | tuple[()] | None
            try:
                item = rows.get(timeout=max(wait_s, 1e-3))
            except queue.Empty:
                item = ()  # time to flush
            if item is None:
                self.flush()
                return
            if item and self._fd is not None:
                values, events = item
                if values is None:
                    self._buffer.append(f"# {events}\n")
                else:
                    self._buffer.append(_line(values, [events] if events else []))
            now = time.monotonic()
            if now - self._last_flush >= self.flush_interval_s:
                self.flush()
                self._last_flush = now

    def flush(self) -> None:
        """Hand the buffered rows to the operating system; on failure see :attr:`error`."""
        if self._fd is None or not self._buffer:
            return
        data = "".join(self._buffer).encode("utf-8")
        self._buffer = []
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as error:
            self._fail(error)
            return
        self._written += len(data)

    def _fail(self, error: OSError) -> None:
        """A write failed: cut the file back to its last whole row and stop writing."""
        self.error = f"writing the log {self.path} failed: {error.strerror or error}"
        LOGGER.error(self.error)
        fd, self._fd = self._fd, None
        if fd is None:
            return
        with contextlib.suppress(OSError):  # a device such as /dev/full cannot be cut
            os.ftruncate(fd, self._written)
        with contextlib.suppress(OSError):
            os.close(fd)

    def _open_fd(self) -> int | None:
        return self._fd

    def close(self) -> None:
        """Flush, sync and close the file (idempotent)."""
        if self._writer is not None and self._queue is not None:
            if self._pending:
                self._queue.put((None, f"events after the last row: {';'.join(self._pending)}"))
                self._pending = []
            self._queue.put(None)
            self._writer.join()
            self._writer = None
        if self._fd is None:
            return
        if self._pending:
            self._buffer.append(f"# events after the last row: {';'.join(self._pending)}\n")
        self.flush()
        fd = self._open_fd()
        if fd is None:  # the flush failed
            return
        try:
            os.fsync(fd)
        except OSError as error:
            if error.errno not in (errno.EINVAL, errno.EROFS):  # fsync of a pipe or device
                self._fail(error)
                return
        os.close(fd)
        self._fd = None


def _line(values: Iterable[float], events: Sequence[str]) -> str:
    """One CSV row: the values in their shortest exact decimals, then the events."""
    text = ",".join(repr(float(v)) for v in values)
    return f"{text},{';'.join(events)}\n"
