"""The lock files of requirements/ agree with pyproject.toml, and the check sees when not."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
from packaging.requirements import Requirement

_SPEC = importlib.util.spec_from_file_location(
    "lock_tool", Path(__file__).resolve().parent.parent / "tools" / "lock.py"
)
assert _SPEC is not None and _SPEC.loader is not None
lock = importlib.util.module_from_spec(_SPEC)
sys.modules["lock_tool"] = lock
_SPEC.loader.exec_module(lock)

_PINS = """\
numpy==2.4.6 \\
    --hash=sha256:00
scipy==1.17.1 ; python_full_version >= '3.11' \\
    --hash=sha256:11
    --hash=sha256:22
rich==15.0.0
"""


def test_the_shipped_locks_agree_with_pyproject(capsys: pytest.CaptureFixture[str]) -> None:
    assert lock.check() == 0
    assert "5 lock files agree" in capsys.readouterr().out


def test_every_set_pins_each_of_its_requirements_exactly_once_per_version() -> None:
    for extras in lock.SETS:
        pins = lock.read_pins(lock.lock_path(extras))
        names = {pin.name for pin in pins}
        for requirement in lock.requirements_of(extras):
            assert lock.canonicalize_name(requirement.name) in names, (extras, requirement)
        assert all(pin.hashed for pin in pins), extras


def test_the_sets_pin_the_same_versions() -> None:
    widest = {pin.name: pin.version for pin in lock.read_pins(lock.lock_path(lock.WIDEST))}
    for extras in lock.SETS:
        for pin in lock.read_pins(lock.lock_path(extras)):
            assert widest[pin.name] == pin.version, (extras, pin.name)


def test_a_pin_is_read_with_its_marker_and_hashes(tmp_path: Path) -> None:
    path = tmp_path / "x.txt"
    path.write_text(_PINS, encoding="utf-8")
    pins = lock.read_pins(path)
    assert [(p.name, str(p.version), p.hashed) for p in pins] == [
        ("numpy", "2.4.6", True),
        ("scipy", "1.17.1", True),
        ("rich", "15.0.0", False),
    ]
    assert str(pins[1].marker) == 'python_full_version >= "3.11"'


def test_the_check_names_a_range_the_pin_is_outside_a_missing_pin_and_no_hash(
    tmp_path: Path,
) -> None:
    path = lock.ROOT / "requirements" / "dev.txt"
    assert lock.disagreements([Requirement("numpy>=1.26")], path, ("dev",)) == []
    (outside,) = lock.disagreements([Requirement("numpy>=99")], path, ("dev",))
    assert "pins numpy==" in outside and ">=99" in outside
    (missing,) = lock.disagreements([Requirement("no-such-package>=1")], path, ("dev",))
    assert "does not pin no-such-package" in missing
    # A requirement of another extra only is not asked of this set.
    other = Requirement('drake>=1.30; extra == "drake"')
    assert lock.disagreements([other], path, ("dev",)) == []
    assert lock.disagreements([other], path, ("dev", "drake")) != []
    unhashed = tmp_path / "requirements" / "x.txt"
    unhashed.parent.mkdir()
    unhashed.write_text(_PINS, encoding="utf-8")
    root = lock.ROOT
    try:
        lock.ROOT = tmp_path
        (problem,) = lock.disagreements([Requirement("rich>=13")], unhashed, ())
        (gone,) = lock.disagreements([], tmp_path / "requirements" / "none.txt", ())
    finally:
        lock.ROOT = root
    assert "rich==15.0.0 has no --hash lines" in problem
    assert gone == "requirements/none.txt is missing: run `make lock`"
