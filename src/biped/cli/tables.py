"""The tables the commands print: fitted to the terminal, and the same table as CSV.

A :class:`TextTable` is a title, column headers (each with its unit in brackets where it has
one: ``"overshoot [%]"``), rows of values (text or numbers) and how each numeric column is
printed. :func:`print_table` prints it with Rich at the console's width (the terminal's, or
``COLUMNS``): as it is when it fits; else turned (one row per column, one column per row)
when that fits; else cut into parts of as many columns as fit, each repeating the row's
label columns; a single column wider than the terminal is wrapped by Rich. So no line is
longer than the terminal (``tests/cli/test_tables.py``). Prose lines (totals, "wrote …")
are wrapped at words on a terminal only: piped, each is printed whole (:func:`print_line`,
:func:`fill_line`), so a program reading the output gets each line as written.
:func:`write_table_csv` writes the same headers and values, numbers with every digit
(``repr``), atomically: what ``--csv FILE`` writes.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING

from biped.errors import ValidationError

if TYPE_CHECKING:
    from rich.console import Console
    from rich.table import Table

__all__ = [
    "CSV_HELP",
    "TextTable",
    "check_csv_path",
    "fill_line",
    "print_line",
    "print_table",
    "write_table_csv",
]

CSV_HELP = "Also write the table printed to this CSV file (same headers, numbers in full)."
"""The help of every command's ``--csv``."""

Value = str | float | int | None

_UNBOUNDED = 100_000  # characters: a width no table reaches


@dataclass(frozen=True)
class TextTable:
    """A table as printed and as written to CSV.

    Attributes:
        title: What it shows.
        headers: One per column, with the unit in brackets where the column has one.
        rows: The values, one tuple per row, one value per header: text, a number, or
            None (printed as :attr:`missing`, empty in the CSV).
        formats: How each column's numbers print (a format spec, ``".4f"``); "" for text.
        keys: How many leading columns name the row (repeated in each part of a table cut
            to fit; the columns of a turned table).
        missing: What a None prints as.
    """

    title: str
    headers: tuple[str, ...]
    rows: tuple[tuple[Value, ...], ...]
    formats: tuple[str, ...]
    keys: int = 1
    missing: str = "-"

    def __post_init__(self) -> None:
        if len(self.formats) != len(self.headers):
            raise ValueError(f"{len(self.formats)} formats for {len(self.headers)} columns")
        for row in self.rows:
            if len(row) != len(self.headers):
                raise ValueError(f"a row of {len(row)} values for {len(self.headers)} columns")
        if not 0 <= self.keys <= len(self.headers):
            raise ValueError(f"keys must be in [0, {len(self.headers)}], not {self.keys}")

    def cell(self, row: int, column: int) -> str:
        """The printed text of a value.

        Args:
            row: Row index.
            column: Column index.
        """
        value = self.rows[row][column]
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return self.missing
        if isinstance(value, str):
            return value
        return format(value, self.formats[column])

    def text_rows(self) -> list[list[str]]:
        """Every row as printed."""
        return [[self.cell(i, j) for j in range(len(self.headers))] for i in range(len(self.rows))]


def _rich(table: TextTable, columns: Sequence[int], title: str) -> Table:
    # Text, not markup: "[mm]" is a unit, not a style.
    from rich.table import Table
    from rich.text import Text

    out = Table(title=Text(title))
    for j in columns:
        numeric = bool(table.formats[j])
        out.add_column(
            Text(table.headers[j]), justify="right" if numeric else "left", overflow="fold"
        )
    for row in table.text_rows():
        out.add_row(*(Text(row[j]) for j in columns))
    return out


def _turned(table: TextTable) -> Table:
    """One row per value column, one column per row of the table (named by its keys)."""
    from rich.table import Table
    from rich.text import Text

    out = Table(title=Text(table.title))
    out.add_column(Text(" / ".join(table.headers[: table.keys])), justify="left")
    text = table.text_rows()
    for row in text:
        out.add_column(Text(" ".join(row[: table.keys])), justify="right", overflow="fold")
    for j in range(table.keys, len(table.headers)):
        out.add_row(Text(table.headers[j]), *(Text(row[j]) for row in text))
    return out


def _width(console: Console, rich_table: Table) -> int:
    from rich.measure import Measurement

    # Measured without the console's width, which would cap it.
    unbounded = console.options.update_width(_UNBOUNDED)
    return Measurement.get(console, unbounded, rich_table).maximum


def fitted(table: TextTable, console: Console) -> list[Table]:
    """The Rich tables that show ``table`` within the console's width (module notes).

    Args:
        table: The table.
        console: Where it is printed (its width).
    """
    width = console.width
    keys = list(range(table.keys))
    whole = _rich(table, range(len(table.headers)), table.title)
    if _width(console, whole) <= width:
        return [whole]
    if table.rows and table.keys:
        turned = _turned(table)
        if _width(console, turned) <= width:
            return [turned]
    # Parts of as many value columns as fit, each with the key columns.
    parts: list[list[int]] = []
    for j in range(table.keys, len(table.headers)):
        if parts and _width(console, _rich(table, [*keys, *parts[-1], j], "")) <= width:
            parts[-1].append(j)
        else:
            parts.append([j])
    if len(parts) <= 1:
        return [whole]  # nothing to cut: Rich wraps it
    n = len(parts)
    return [
        _rich(table, [*keys, *part], f"{table.title} ({i}/{n})")
        for i, part in enumerate(parts, start=1)
    ]


def print_table(table: TextTable, console: Console | None = None) -> None:
    """Print ``table`` fitted to the console's width (module notes).

    Args:
        table: The table.
        console: Where to print; a Rich console on stdout when None.
    """
    if console is None:
        from rich.console import Console

        console = Console()
    for part in fitted(table, console):
        console.print(part)


def print_line(console: Console, text: str) -> None:
    """Print one line of prose: wrapped at words on a terminal, whole when not a terminal.

    Args:
        console: Where to print.
        text: The line.
    """
    console.print(text, soft_wrap=not console.is_terminal)


def fill_line(text: str, initial_indent: str = "", subsequent_indent: str = "") -> str:
    """A line of prose for ``print``: filled to the terminal's width (at least 40) on a
    terminal, whole (after ``initial_indent``) when stdout is not a terminal.

    Args:
        text: The line.
        initial_indent: Put before its first line.
        subsequent_indent: Put before each further line, when it is wrapped.
    """
    import shutil
    import sys
    import textwrap

    if not sys.stdout.isatty():
        return initial_indent + text
    width = max(40, shutil.get_terminal_size().columns)
    return textwrap.fill(
        text, width, initial_indent=initial_indent, subsequent_indent=subsequent_indent
    )


def check_csv_path(path: Path | None, overwrite: bool = True) -> None:
    """Refuse a ``--csv`` path that cannot be a file, before any work.

    Args:
        path: The ``--csv`` path, or None.
        overwrite: Whether an existing file may be replaced.

    Raises:
        ValidationError: It is a folder, or it exists and may not be replaced.
    """
    if path is None:
        return
    if path.is_dir():
        raise ValidationError("--csv", str(path), "a file name, not a folder")
    if path.exists() and not overwrite:
        raise ValidationError("--csv", str(path), "a file that does not exist yet")


def _csv_value(value: Value) -> str:
    """A value as CSV text: numbers with every digit (numpy's as Python's)."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def write_table_csv(table: TextTable, path: Path) -> Path:
    """Write ``table`` as CSV, atomically: its headers, then each row, numbers in full.

    Args:
        table: The table.
        path: The file.

    Returns:
        ``path``.
    """
    from biped.report.files import atomic_write

    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(table.headers)
    for row in table.rows:
        writer.writerow([_csv_value(v) for v in row])
    encoded = text.getvalue().encode("utf-8")

    def write(stream: IO[bytes]) -> None:
        stream.write(encoded)

    return atomic_write(path, write)
