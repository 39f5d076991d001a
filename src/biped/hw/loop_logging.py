"""Logging and warnings that a real-time loop can use without waiting on them.

A control loop that logs through an ordinary handler writes to stderr in the loop, and the
first record pays for whatever the handler does first (``biped``'s command line imports
Rich at its first record: 52-82 ms, five to eight periods of planar6's loop).
:func:`offloaded_logging` moves that work out of the loop for the loop's lifetime:

- every handler of the ``biped`` logger is warmed up first (a handler with a ``warm_up``
  method, such as the command line's, is asked to do its one-off work before the loop) and
  then fed from a queue by a thread of its own (:class:`logging.handlers.QueueListener`), so
  that a record costs the loop one message formatting and one queue put;
- warnings (:mod:`warnings`) go the same way as WARNING records of ``biped.warnings``
  instead of being formatted with their source line (a file read) in the loop.

On leaving, the listener drains the queue (every record is written) and the handlers and
the warnings hook are put back. Only the ``biped`` logger's own handlers move (the command
line's); a logger without handlers is left as it is, its records reaching the root's
handlers as before.
"""

from __future__ import annotations

import contextlib
import logging
import logging.handlers
import queue
import warnings
from collections.abc import Iterator
from typing import TextIO

__all__ = ["offloaded_logging"]

_WARNINGS = logging.getLogger("biped.warnings")


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """A warning as a log record, without reading its source line."""
    _WARNINGS.warning("%s:%d: %s: %s", filename, lineno, category.__name__, message)


@contextlib.contextmanager
def offloaded_logging(name: str = "biped") -> Iterator[None]:
    """Hand the records of logger ``name`` to a thread for as long as the block runs.

    Args:
        name: The logger whose handlers move to the thread (its children's records reach
            it by propagation).

    Yields:
        Nothing; the block is the loop.
    """
    logger = logging.getLogger(name)
    handlers = list(logger.handlers)
    previous = warnings.showwarning
    if not handlers:
        # Nothing to move: records go where they went (a caller's root handlers, or
        # Python's last resort on stderr, neither of which has a first-use cost).
        warnings.showwarning = _show_warning
        try:
            yield
        finally:
            warnings.showwarning = previous
        return
    for handler in handlers:
        warm_up = getattr(handler, "warm_up", None)
        if callable(warm_up):
            warm_up()
    records: queue.SimpleQueue[logging.LogRecord] = queue.SimpleQueue()
    feeder = logging.handlers.QueueHandler(records)
    listener = logging.handlers.QueueListener(records, *handlers, respect_handler_level=True)
    for handler in handlers:
        logger.removeHandler(handler)
    logger.addHandler(feeder)
    warnings.showwarning = _show_warning
    listener.start()
    try:
        yield
    finally:
        warnings.showwarning = previous
        listener.stop()  # writes every record still queued
        logger.removeHandler(feeder)
        for handler in handlers:
            logger.addHandler(handler)
