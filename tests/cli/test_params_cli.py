"""``--params`` files that must be refused: one line on stderr, exit status 2, no traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from biped.cli.app import main


@pytest.mark.parametrize(
    ("content", "valid"),
    [
        (b"[geometry]\nl1 = 0.3 # \xff\n", "UTF-8 text (byte 0xff on line 2 is not UTF-8)"),
        (b"a = " + b"[" * 5000 + b"]" * 5000, "TOML nested at most 16 deep (line 1 nests deeper)"),
        (
            b"a" + b".a" * 19_999 + b" = 1\n",
            "TOML with dotted keys of at most 16 parts (line 1 has one of 20000)",
        ),
        (None, "a regular TOML file (this is a folder)"),
    ],
)
def test_bad_files_are_one_line_naming_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes | None, valid: str
) -> None:
    params = tmp_path / "robot.toml"
    if content is None:
        params.mkdir()
    else:
        params.write_bytes(content)
    assert main(["gait", "planar6", "--steps", "2", "--params", str(params)]) == 2
    captured = capsys.readouterr()
    assert (
        captured.err
        == f"biped: error: parameter file = {str(params)!r} is invalid: must be {valid}\n"
    )


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")
def test_dev_zero_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["gait", "spatial10", "--steps", "2", "--params", "/dev/zero"]) == 2
    assert capsys.readouterr().err == (
        "biped: error: parameter file = '/dev/zero' is invalid: must be a regular TOML file "
        "(this is a device)\n"
    )
