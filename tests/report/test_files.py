"""Report files: written whole through a temporary sibling, with the umask's mode."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from biped.errors import ValidationError
from biped.report.files import RunFolder, atomic_write, fresh_run_folder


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


def _names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_a_run_folder_appears_whole_at_commit(tmp_path: Path) -> None:
    target = tmp_path / "runs" / "walk"
    run = RunFolder(target)
    (run.path / "summary.json").write_text("{}")
    assert not target.exists()  # nothing under the target's name until the run is done
    assert run.path.parent == target.parent and run.path.name.startswith(".walk.")
    assert run.commit() == target
    assert _names(target) == ["summary.json"]
    assert _names(target.parent) == ["walk"]  # no temporary left


def test_a_non_empty_folder_is_refused_unless_overwritten_whole(tmp_path: Path) -> None:
    target = tmp_path / "walk"
    target.mkdir()
    (target / "old_log.csv").write_text("1,2\n")
    with pytest.raises(ValidationError) as error:
        RunFolder(target)
    assert error.value.field == "--out" and "--overwrite" in str(error.value)
    assert _names(tmp_path) == ["walk"]  # the refusal made nothing
    run = RunFolder(target, overwrite=True)
    (run.path / "summary.json").write_text("{}")
    assert _names(target) == ["old_log.csv"]  # the old run stays until the new one is done
    run.commit()
    assert _names(target) == ["summary.json"]  # replaced whole: no file of the old run
    assert _names(tmp_path) == ["walk"]


def test_a_refused_folder_is_described_by_what_it_holds(tmp_path: Path) -> None:
    own = tmp_path / "own"
    own.mkdir()
    (own / "notes.txt").write_text("mine\n")
    with pytest.raises(ValidationError) as error:
        RunFolder(own)
    assert error.value.valid == (
        "an empty or new folder (this one holds 1 entry that no run of biped wrote: notes.txt; "
        "choose an empty folder, or --overwrite to delete it and replace the folder whole)"
    )
    for name in ("a.txt", "b.txt", "c.txt"):
        (own / name).write_text("")
    with pytest.raises(ValidationError) as error:
        RunFolder(own)
    assert "holds 4 entries that no run of biped wrote: a.txt, b.txt, c.txt, ...;" in str(
        error.value
    )
    earlier = tmp_path / "earlier"
    earlier.mkdir()
    for name in ("joints.csv", "summary.json"):
        (earlier / name).write_text("")
    with pytest.raises(ValidationError) as error:
        RunFolder(earlier)
    assert error.value.valid == (
        "an empty or new folder (this one holds an earlier run: 2 entries, e.g. summary.json; "
        "pass --overwrite to replace it whole, or name another folder)"
    )


def test_an_empty_existing_folder_is_taken(tmp_path: Path) -> None:
    target = tmp_path / "walk"
    target.mkdir()
    run = RunFolder(target)
    (run.path / "a.txt").write_text("a")
    run.commit()
    assert _names(target) == ["a.txt"]


def test_an_interrupted_run_leaves_its_partial_files_under_a_clear_name(tmp_path: Path) -> None:
    target = tmp_path / "walk"
    run = RunFolder(target)
    (run.path / "log.csv").write_text("t\n0\n")
    kept = run.abandon()
    assert kept is not None and kept.name.startswith("walk.incomplete-")
    assert _names(tmp_path) == [kept.name]  # and nothing named like a finished run
    assert _names(kept) == ["log.csv"]
    empty = RunFolder(target)
    assert empty.abandon() is None
    assert _names(tmp_path) == [kept.name]


@pytest.mark.parametrize("where", ["/proc/biped-out", "/proc/self/biped-out"])
def test_a_folder_that_cannot_be_written_is_one_error_before_any_work(where: str) -> None:
    with pytest.raises(ValidationError) as error:
        RunFolder(Path(where))
    assert error.value.field == "--out" and error.value.value == where
    assert "a folder this user can write" in str(error.value)


def test_a_file_is_not_a_folder(tmp_path: Path) -> None:
    target = tmp_path / "walk"
    target.write_text("x")
    with pytest.raises(ValidationError, match="this is a file"):
        RunFolder(target)


def test_a_run_folder_gets_the_mode_the_umask_gives(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        run = RunFolder(tmp_path / "walk")
    finally:
        os.umask(old)
    assert run.commit().stat().st_mode & 0o777 == 0o755  # mkdtemp alone would give 0700


def test_fresh_run_names_never_collide(tmp_path: Path) -> None:
    first = fresh_run_folder(tmp_path, "spatial10")
    first.mkdir()
    second = fresh_run_folder(tmp_path, "spatial10")
    assert second != first and second.name.startswith(first.name)
    assert first.name.startswith("spatial10-") and len(first.name) == len("spatial10-") + 15
