"""Report files: written whole through a temporary sibling, with the umask's mode."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from biped.report.files import atomic_write


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_a_report_file_gets_the_mode_the_umask_gives(tmp_path: Path, umask: int, mode: int) -> None:
    old = os.umask(umask)
    try:
        path = atomic_write(tmp_path / "out" / "summary.json", lambda s: s.write(b"{}\n"))
    finally:
        os.umask(old)
    assert path.read_bytes() == b"{}\n"
    assert path.stat().st_mode & 0o777 == mode
    assert [p.name for p in path.parent.iterdir()] == ["summary.json"]  # no temporary left


def test_a_failed_write_leaves_nothing(tmp_path: Path) -> None:
    def fail(stream: object) -> None:
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError):
        atomic_write(tmp_path / "plot.png", fail)
    assert list(tmp_path.iterdir()) == []
