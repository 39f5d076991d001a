"""Where the ``biped`` logger's records go: stderr, through Rich, at the level asked for.

``biped -v CMD`` shows INFO records, ``-vv`` DEBUG ones, ``--log-level LEVEL`` any level
(it wins over ``-v``); WARNING by default, so that what the hardware link reports as it
happens (a frame that failed its CRC, dropped frames, a board that reset:
:mod:`biped.hw.datalog`) is seen without asking. Rich is imported at the first record, not
before: a command that logs nothing (a help screen) never loads it; a real-time loop has
it loaded before its first tick and its records written by a thread of their own
(:func:`biped.hw.loop_logging.offloaded_logging`).
"""

from __future__ import annotations

import io
import logging

from biped.errors import ValidationError

__all__ = ["LOG_LEVELS", "configure_logging", "log_level"]

LOG_LEVELS = ("debug", "info", "warning", "error", "critical")
"""What ``--log-level`` takes."""

_VERBOSE = (logging.WARNING, logging.INFO, logging.DEBUG)  # by the number of -v given


class _LazyRichHandler(logging.Handler):
    """A handler that makes its ``rich.logging.RichHandler`` (on stderr) at the first record."""

    def __init__(self) -> None:
        super().__init__()
        self._rich: logging.Handler | None = None

    def emit(self, record: logging.LogRecord) -> None:
        """Hand the record to the Rich handler, made on the first call.

        Args:
            record: The record.
        """
        self._rich = self._rich or self.warm_up()
        self._rich.handle(record)

    def warm_up(self) -> logging.Handler:
        """Make the Rich handler now (its import and first use take tens of milliseconds):
        a real-time loop calls this before its first tick
        (:func:`biped.hw.loop_logging.offloaded_logging`)."""
        if self._rich is None:
            self._rich = _rich_handler(None)
            # Rich's first record costs another ~20 ms (imports, first rendering): one
            # record to a console that writes nowhere pays it here.
            _rich_handler(io.StringIO()).handle(
                logging.LogRecord("biped", logging.WARNING, __file__, 0, "warm-up", None, None)
            )
        return self._rich


def _rich_handler(file: io.StringIO | None) -> logging.Handler:
    """A Rich handler writing to ``file``, or to stderr when None."""
    from rich.console import Console
    from rich.logging import RichHandler

    console = Console(stderr=True) if file is None else Console(file=file, width=80)
    return RichHandler(
        console=console,
        show_path=False,
        markup=False,
        rich_tracebacks=False,
        log_time_format="%H:%M:%S",
    )


_installed: list[logging.Handler] = []  # the handler of the last configure_logging


def log_level(verbose: int, level: str | None) -> int:
    """The level ``-v`` (given ``verbose`` times) and ``--log-level`` ask for.

    Args:
        verbose: How many times ``-v`` was given.
        level: ``--log-level``, any case; None when not given.

    Raises:
        ValidationError: ``level`` is not one of :data:`LOG_LEVELS`.
    """
    if level is not None:
        if level.lower() not in LOG_LEVELS:
            raise ValidationError("--log-level", level, f"one of {', '.join(LOG_LEVELS)}")
        return int(logging.getLevelName(level.upper()))
    return _VERBOSE[min(max(verbose, 0), len(_VERBOSE) - 1)]


def configure_logging(verbose: int = 0, level: str | None = None) -> logging.Logger:
    """Send the ``biped`` logger's records at or above the level asked for to stderr.

    A second call replaces the handler of the first (a program that runs several commands,
    as the tests do, gets one line a record).

    Args:
        verbose: How many times ``-v`` was given (1: INFO, 2: DEBUG).
        level: ``--log-level``; wins over ``verbose`` when given.

    Returns:
        The ``biped`` logger.
    """
    logger = logging.getLogger("biped")
    logger.setLevel(log_level(verbose, level))
    while _installed:
        logger.removeHandler(_installed.pop())
    handler = _LazyRichHandler()
    logger.addHandler(handler)
    _installed.append(handler)
    return logger
