"""Reading a parameter file given by the user: a small, regular, UTF-8 TOML file.

:func:`load_toml` refuses, with one :class:`~biped.errors.ValidationError` that names the
file and says what would be valid, anything that is not such a file: a folder, a FIFO or a
device (``/dev/zero``, which would be read until memory runs out; a FIFO, which would block
until a writer comes), a file over :data:`MAX_FILE_BYTES`, text that is not UTF-8, and TOML
whose shape no parameter file has and on which the standard parser is slow or fails: a
dotted key of more than :data:`MAX_KEY_PARTS` parts (``tomllib`` takes time and memory
quadratic in their number: 15-30 s and 1.5-2.5 GB for 20,000 parts, measured), tables and
arrays nested more than :data:`MAX_NESTING` deep (``tomllib`` recurses and overflows the
stack). The path is checked with ``stat`` before it is opened, and what was opened (without
blocking) again with ``fstat`` before anything is read, so that neither a FIFO nor a file
swapped for one after the first check can block.
"""

from __future__ import annotations

import codecs
import os
import re
import stat
import sys
import tomllib
from pathlib import Path
from typing import Any

from biped.errors import ValidationError

__all__ = ["MAX_FILE_BYTES", "MAX_KEY_PARTS", "MAX_NESTING", "load_toml"]

MAX_FILE_BYTES = 256 * 1024
"""Largest parameter file in bytes (the largest shipped file has 19 kB)."""

MAX_KEY_PARTS = 16
"""Most parts a dotted key may have (``[gait]`` ``step_length.value`` has 2)."""

MAX_NESTING = 16
"""Deepest nesting of tables and arrays (an entry ``{ value = 1, … }`` in a section is 1)."""

_FIELD = "parameter file"

# A string (multi-line basic, multi-line literal, basic, literal) or a comment; each pattern
# accepts at least what TOML does, and none backtracks (possessive loops of disjoint cases).
_STRING_OR_COMMENT = re.compile(
    r'"""(?:[^"\\]|\\.|"(?!""))*+"""(?:""?)?'
    r"|'''(?:[^']|'(?!''))*+'''(?:''?)?"
    r'|"(?:[^"\\\n]|\\[^\n])*+"'
    r"|'[^'\n]*+'"
    r"|#[^\n]*+",
    re.DOTALL,
)
# A key of more than MAX_KEY_PARTS parts, once strings are a placeholder word.
_LONG_KEY = re.compile(
    rf"(?<![\w.-])[\w-]++(?:[ \t]*+\.[ \t]*+[\w-]++){{{MAX_KEY_PARTS},}}", re.ASCII
)
_BRACKETS = re.compile(r"[^\[\]{}\n]++")
_NOT_REGULAR = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a device"),
    (stat.S_ISBLK, "a device"),
    (stat.S_ISSOCK, "a socket"),
)


def load_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a TOML parameter file named by the user.

    Args:
        path: The file (``--params``).

    Returns:
        Its tables, as :func:`tomllib.loads` returns them.

    Raises:
        ValidationError: ``path`` is missing or unreadable, not a regular file, larger than
            :data:`MAX_FILE_BYTES`, not UTF-8, not TOML, or of a shape no parameter file has
            (see the module's notes); the error names the file and what would be valid.
    """
    path = Path(path)
    data = _read_regular_file(path)
    if data.startswith(codecs.BOM_UTF8):  # as some editors write it
        data = data[len(codecs.BOM_UTF8) :]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        byte = data[error.start]
        raise ValidationError(
            _FIELD, path, f"UTF-8 text (byte 0x{byte:02x} on line {line} is not UTF-8)"
        ) from None
    _check_shape(path, text)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValidationError(_FIELD, path, f"valid TOML ({error})") from None
    except ValueError:  # Python refuses to convert an integer of that many digits
        digits = sys.get_int_max_str_digits()
        raise ValidationError(
            _FIELD, path, f"TOML whose integers have at most {digits} digits"
        ) from None


def _read_regular_file(path: Path) -> bytes:
    # stat first: a folder, FIFO, device or large file is refused before it is opened; then
    # open without blocking and check again what was opened (it may have been swapped).
    try:
        _check_regular(path, os.stat(path))
        flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
        descriptor = os.open(path, flags)
        try:
            _check_regular(path, os.fstat(descriptor))
            with os.fdopen(descriptor, "rb", closefd=False) as stream:
                data = stream.read(MAX_FILE_BYTES + 1)  # a file that grew since fstat stops here
        finally:
            os.close(descriptor)
    except (OSError, ValueError) as error:  # ValueError: a NUL in the name
        raise _unreadable(path, error) from None
    if len(data) > MAX_FILE_BYTES:
        raise _too_large(path, len(data))
    return data


def _unreadable(path: Path, error: OSError | ValueError) -> ValidationError:
    if isinstance(error, ValidationError):
        return error
    if isinstance(error, FileNotFoundError):
        return ValidationError(_FIELD, path, "an existing TOML file")
    reason = error.strerror if isinstance(error, OSError) else str(error)
    return ValidationError(_FIELD, path, f"a readable TOML file ({reason})")


def _check_regular(path: Path, status: os.stat_result) -> None:
    mode = status.st_mode
    if not stat.S_ISREG(mode):
        what = next((name for test, name in _NOT_REGULAR if test(mode)), "not a regular file")
        raise ValidationError(_FIELD, path, f"a regular TOML file (this is {what})")
    if status.st_size > MAX_FILE_BYTES:
        raise _too_large(path, status.st_size)


def _too_large(path: Path, size: int) -> ValidationError:
    return ValidationError(_FIELD, path, f"at most {MAX_FILE_BYTES} bytes (it has {size} or more)")


def _check_shape(path: Path, text: str) -> None:
    """Refuse long dotted keys and deep nesting before ``tomllib`` sees them (linear time)."""
    code = _without_strings(text)
    long_key = _LONG_KEY.search(code)
    if long_key is not None:
        line = code.count("\n", 0, long_key.start()) + 1
        parts = long_key.group().count(".") + 1
        raise ValidationError(
            _FIELD,
            path,
            f"TOML with dotted keys of at most {MAX_KEY_PARTS} parts "
            f"(line {line} has one of {parts})",
        )
    depth, line = 0, 1
    for char in _BRACKETS.sub("", code):
        if char == "\n":
            line += 1
        elif char in "[{":
            depth += 1
            if depth > MAX_NESTING:
                raise ValidationError(
                    _FIELD,
                    path,
                    f"TOML nested at most {MAX_NESTING} deep (line {line} nests deeper)",
                )
        else:
            depth -= 1


def _without_strings(text: str) -> str:
    """``text`` with each string replaced by ``S`` and each comment removed, lines kept.

    In a file that is not TOML (a string that does not end) the rest may be misread; the
    checks then refuse it or ``tomllib`` does.
    """
    return _STRING_OR_COMMENT.sub(_placeholder, text)


def _placeholder(token: re.Match[str]) -> str:
    text = token.group()
    return "" if text[0] == "#" else "S" + "\n" * text.count("\n")
