"""CSV streamed to disk in chunks: the same bytes as the table written whole, every N-th row."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.report.files import write_csv, write_csv_columns

HEADER = ["t", "a", "b_x", "b_y", "c"]


def _columns(rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    size = max(rows, 6)
    t = np.arange(size) * 1e-3
    a = rng.standard_normal(size) * 10.0 ** rng.integers(-300, 300, size)
    b = rng.standard_normal((size, 2))
    c = np.round(rng.standard_normal(size), 2)
    # Values whose text is easy to get wrong: signed zero, integers, tiny and huge numbers,
    # the non-finite ones.
    a[:6] = [0.0, -0.0, 1.0, 1e-310, np.inf, np.nan]
    c[:3] = [-np.inf, 3.0, 1e300]
    return t[:rows], a[:rows], b[:rows], c[:rows]


@pytest.mark.parametrize(("rows", "chunk_rows"), [(0, 4), (1, 4), (50, 7), (64, 8), (1000, 8192)])
def test_a_streamed_table_is_the_table_written_whole_byte_for_byte(
    tmp_path: Path, rows: int, chunk_rows: int
) -> None:
    columns = _columns(rows)
    whole = write_csv(tmp_path / "whole.csv", HEADER, np.column_stack(columns))
    streamed = write_csv_columns(tmp_path / "streamed.csv", HEADER, columns, chunk_rows=chunk_rows)
    assert streamed.read_bytes() == whole.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["streamed.csv", "whole.csv"]


@pytest.mark.parametrize(("rows", "every", "chunk_rows"), [(50, 3, 4), (49, 7, 2), (10, 20, 3)])
def test_decimation_keeps_rows_0_n_2n_exactly(
    tmp_path: Path, rows: int, every: int, chunk_rows: int
) -> None:
    columns = _columns(rows)
    table = np.column_stack(columns)
    path = write_csv_columns(tmp_path / "every.csv", HEADER, columns, every, chunk_rows)
    reference = write_csv(tmp_path / "reference.csv", HEADER, table[::every])
    assert path.read_bytes() == reference.read_bytes()
    lines = path.read_text().splitlines()
    full = write_csv_columns(tmp_path / "full.csv", HEADER, columns).read_text().splitlines()
    assert lines == [full[0], *full[1:][::every]]
    assert len(lines) - 1 == -(-rows // every)
    back = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    np.testing.assert_array_equal(back, table[::every])  # %.17g reads back exactly


def test_a_table_that_fails_part_way_leaves_no_file(tmp_path: Path) -> None:
    values = np.array([1.0, 2.0, 3.0, "not a number"], dtype=object)
    with pytest.raises(TypeError):
        write_csv_columns(tmp_path / "bad.csv", ["v"], [values], chunk_rows=2)
    assert list(tmp_path.iterdir()) == []


def test_bad_tables_are_refused(tmp_path: Path) -> None:
    t, a, b, _ = _columns(5)
    with pytest.raises(ValueError, match="different lengths"):
        write_csv_columns(tmp_path / "x.csv", ["t", "a"], [t, a[:4]])
    with pytest.raises(ValueError, match="3 header names for a table of 4 columns"):
        write_csv_columns(tmp_path / "x.csv", ["t", "a", "b"], [t, a, b])
    with pytest.raises(ValidationError, match="every = 0"):
        write_csv_columns(tmp_path / "x.csv", ["t"], [t], every=0)
    assert list(tmp_path.iterdir()) == []
