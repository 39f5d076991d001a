"""``--params`` files that must be refused: one line on stderr, exit status 2, no traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from biped.cli.app import main

MB_STRING = "x" * 200_000


@pytest.mark.parametrize(
    ("robot", "text", "message"),
    [
        (
            "planar6",
            '[geometry]\nl1 = { value = 17, unit = "deg" }\n',
            "geometry.l1 = 17 deg is invalid: must be a length in m, mm or cm "
            "('deg' is a unit of angle)",
        ),
        (
            "planar6",
            "[geometry]\nl1 = inf\n",  # was a table of NaN and exit 0
            "geometry.l1 = inf m is invalid: must be a finite length in [0, 1000] m",
        ),
        (
            "planar6",
            "[geometry]\nl6 = 1e400\n",
            "geometry.l6 = inf m is invalid: must be a finite length in [0, 1000] m",
        ),
        (
            "planar6",
            "[limits]\nhip_max = inf\n",
            "limits.hip_max = inf deg is invalid: must be a finite angle in [-3600, 3600] deg",
        ),
        (
            "planar6",
            "[geometry]\nknee_sign = nan\n",  # was a ValueError traceback
            "geometry.knee_sign = nan is invalid: must be a finite number in [-1e+15, 1e+15]",
        ),
        (
            "planar6",
            "[geometry]\nl1 = " + "1" * 400 + "\n",  # was an OverflowError traceback
            "geometry.l1 = <integer of 400 digits> m is invalid: must be a finite length in "
            "[0, 1000] m",
        ),
        (
            "planar6",
            f'[geometry]\nl1 = "{MB_STRING}"\n',
            f"geometry.l1 = '{'x' * 98}… m is invalid: must be a finite length in [0, 1000] m",
        ),
        (
            "spatial10",
            "[gait]\nn_preview = 1.5\n",  # was rounded to 2
            "gait.n_preview = 1.5 is invalid: must be a whole number in [0, 2147483647]",
        ),
        (
            "spatial10",
            '[gait]\ndt = { value = 0.06, unit = "deg" }\n',  # changed the plan
            "gait.dt = 0.06 deg is invalid: must be a time in s or ms ('deg' is a unit of angle)",
        ),
    ],
)
def test_bad_entries_are_one_line_in_the_terms_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], robot: str, text: str, message: str
) -> None:
    params = tmp_path / "robot.toml"
    params.write_text(text, encoding="utf-8")
    assert main(["gait", robot, "--steps", "2", "--params", str(params), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == f"biped: error: {message}\n"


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
