"""The printed tables fit the terminal, and ``--csv`` writes the same headers and numbers."""

from __future__ import annotations

import csv
import io
import sys
from pathlib import Path

import pytest

from biped.cli.app import main
from biped.cli.tables import TextTable, fill_line, fitted, print_line, print_table, write_table_csv


def _console(width: int):  # type: ignore[no-untyped-def]
    from rich.console import Console

    return Console(file=io.StringIO(), width=width, color_system=None)


def _wide(rows: int, columns: int) -> TextTable:
    headers = ("name", *(f"value {j} [mm]" for j in range(columns)))
    values = tuple(
        (f"row {i}", *(1000.0 * i + j + 0.123456 for j in range(columns))) for i in range(rows)
    )
    return TextTable("a wide table", headers, values, ("", *(".3f",) * columns))


def _printed(table: TextTable, width: int) -> str:
    console = _console(width)
    print_table(table, console)
    text: str = console.file.getvalue()  # type: ignore[attr-defined]
    return text


def _cells(text: str) -> set[str]:
    """Every cell of the tables printed (the lines between the vertical bars)."""
    cells = set()
    for line in text.splitlines():
        if line.startswith(("│", "┃")):
            cells |= {cell.strip() for cell in line.strip("│┃").replace("┃", "│").split("│")}
    return cells


@pytest.mark.parametrize(("rows", "columns"), [(3, 12), (12, 12), (1, 3), (0, 5)])
@pytest.mark.parametrize("width", [80, 50])
def test_a_table_is_printed_within_the_width_with_every_value(
    rows: int, columns: int, width: int
) -> None:
    table = _wide(rows, columns)
    text = _printed(table, width)
    assert _longest(text) <= width
    cells = _cells(text)
    for i in range(rows):
        for j in range(len(table.headers)):
            assert table.cell(i, j) in cells, (i, j)


def test_a_table_too_wide_is_turned_when_that_fits_and_cut_into_parts_otherwise() -> None:
    console = _console(80)
    few_rows = fitted(_wide(3, 12), console)
    assert len(few_rows) == 1 and len(few_rows[0].columns) == 1 + 3  # turned: a row a value
    many_rows = fitted(_wide(12, 12), console)
    assert len(many_rows) > 1  # cut into parts, each with the name column first
    assert all(str(part.columns[0].header) == "name" for part in many_rows)
    assert sum(len(part.columns) - 1 for part in many_rows) == 12
    assert str(many_rows[0].title).endswith(f"(1/{len(many_rows)})")
    narrow = fitted(_wide(12, 2), console)
    assert len(narrow) == 1 and len(narrow[0].columns) == 3  # it fits as it is


def test_a_unit_in_brackets_is_printed_not_taken_for_a_style() -> None:
    assert "value 0 [mm]" in _printed(_wide(1, 1), 80)


def test_the_csv_has_the_headers_and_every_number_in_full(tmp_path: Path) -> None:
    table = TextTable(
        "t",
        ("name", "count [1]", "x [m]"),
        (("a", 3, 0.1 + 0.2), ("b", None, 1e-17)),
        ("", "d", ".2f"),
    )
    path = write_table_csv(table, tmp_path / "t.csv")
    with path.open() as stream:
        rows = list(csv.reader(stream))
    assert rows == [["name", "count [1]", "x [m]"], ["a", "3", repr(0.1 + 0.2)], ["b", "", "1e-17"]]
    assert float(rows[1][2]) == 0.1 + 0.2  # every digit: it reads back exactly


def _longest(text: str) -> int:
    """The longest line printed, but for those naming the files written (a path is as long
    as it is)."""
    return max(len(line) for line in text.splitlines() if not line.startswith("wrote "))


def _run_at_80(
    argv: list[str],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> tuple[list[list[str]], set[str]]:
    """Run a command at 80 columns with --csv; check the width; the CSV's rows and the
    cells printed."""
    monkeypatch.setenv("COLUMNS", "80")
    path = tmp_path / "table.csv"
    assert main([*argv, "--csv", str(path)]) == 0
    text = capsys.readouterr().out
    assert _longest(text) <= 80, text
    with path.open() as stream:
        rows = list(csv.reader(stream))
    return rows, _cells(text)


@pytest.mark.slow
def test_zmp_compare_fits_80_columns_and_its_csv_is_its_table(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from biped.cli.zmp import study_table
    from biped.gait.zmp_study import run_zmp_study

    rows, cells = _run_at_80(["zmp", "compare"], tmp_path, capsys, monkeypatch)
    table = study_table(run_zmp_study())
    assert rows[0] == list(table.headers) and "corner x [mm]" in rows[0]
    assert set(rows[0]) <= cells  # every header printed, with its unit
    assert len(rows) == 1 + 9
    for i, row in enumerate(rows[1:]):
        assert row[:2] == [table.rows[i][0], table.rows[i][1]] and set(row[:2]) <= cells
        for j, value in enumerate(row[2:], start=2):
            assert format(float(value), ".4f") == table.cell(i, j) and table.cell(i, j) in cells
            assert float(value) == table.rows[i][j]  # in full


def test_motor_compare_fits_80_columns_and_its_csv_is_its_table(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    rows, cells = _run_at_80(["motor", "compare"], tmp_path, capsys, monkeypatch)
    assert rows[0] == [
        "controller",
        "overshoot [%]",
        "settling 2 % [s]",
        "peak |V| [V]",
        "min V [V]",
        "max V [V]",
    ]
    assert set(rows[0]) <= cells
    formats = ("", ".3g", ".3g", ".4g", ".4g", ".4g")
    for row in rows[1:]:
        assert row[0] in cells
        for value, spec in zip(row[1:], formats[1:], strict=True):
            assert (format(float(value), spec) if value else "unstable") in cells


def test_gait_planar6_fits_80_columns_and_its_csv_is_its_table(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    rows, cells = _run_at_80(["gait", "planar6", "--steps", "2"], tmp_path, capsys, monkeypatch)
    assert rows[0][0] == "joint" and rows[0][1] == "min [deg]" and len(rows) == 1 + 6
    assert set(rows[0]) <= cells
    formats = (".2f", ".2f", ".1f", ".1f", ".2f")
    for row in rows[1:]:
        assert row[0] in cells
        assert all(
            format(float(v), spec) in cells for v, spec in zip(row[1:], formats, strict=True)
        )


def test_robots_fit_the_terminal_and_the_csv_has_a_row_a_robot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("COLUMNS", "60")
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)  # on a terminal 60 wide
    path = tmp_path / "robots.csv"
    assert main(["robots", "--csv", str(path)]) == 0
    text = capsys.readouterr().out
    assert _longest(text) <= 60
    with path.open() as stream:
        rows = {row["robot"]: row for row in csv.DictReader(stream)}
    assert rows["planar6"]["dof [joints]"] == "6" and rows["spatial10"]["kind"] == "3D"
    assert " ".join(text.split()).count(rows["spatial10"]["joint names"]) == 1


def test_a_csv_that_is_a_folder_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["motor", "compare", "--csv", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("biped: error: --csv") and err.count("\n") == 1


def test_piped_prose_is_printed_whole_and_wrapped_on_a_terminal(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from rich.console import Console

    line = "distance 0.400 m, reach margin 28.4 mm, max ground penetration 1.67 mm " * 2
    piped = io.StringIO()
    print_line(Console(file=piped, width=40), line.strip())
    assert piped.getvalue() == line.strip() + "\n"
    terminal = io.StringIO()
    print_line(
        Console(file=terminal, width=40, force_terminal=True, color_system=None), line.strip()
    )
    shown = terminal.getvalue().splitlines()
    assert len(shown) == 4 and max(len(row) for row in shown) <= 40
    assert " ".join(row.strip() for row in shown) == line.strip()  # wrapped at words
    monkeypatch.setenv("COLUMNS", "40")
    assert fill_line(line.strip(), "  ") == "  " + line.strip()  # capsys: not a terminal
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    assert max(len(row) for row in fill_line(line.strip(), "  ").splitlines()) <= 40


def test_robots_piped_print_each_record_line_whole(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # Piped to a program, even with COLUMNS set, a line is never cut mid-phrase.
    monkeypatch.setenv("COLUMNS", "60")
    assert main(["robots"]) == 0
    text = capsys.readouterr().out
    source = '    source:      seed 000: "Design and Control of a 6 DOF Biped Robot" (MScEng '
    source += "thesis, 2006)"
    assert source in text.splitlines()
