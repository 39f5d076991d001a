"""Reading a parameter file the user names: what is refused, and that it is refused fast."""

from __future__ import annotations

import json
import os
import sys
import threading
import time
import tomllib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from biped import param_file
from biped.errors import ValidationError
from biped.param_file import MAX_FILE_BYTES, MAX_KEY_PARTS, MAX_NESTING, load_toml


def refusal(path: Path) -> str:
    """The ``valid`` text of the error load_toml raises for ``path``."""
    with pytest.raises(ValidationError) as caught:
        load_toml(path)
    assert (caught.value.field, caught.value.value) == ("parameter file", path)
    assert "\n" not in str(caught.value)
    return caught.value.valid


def write(tmp_path: Path, text: str | bytes, name: str = "p.toml") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def test_the_shipped_files_load_as_tomllib_reads_them() -> None:
    shipped = sorted((Path(__file__).parents[1] / "src/biped/robots/data").glob("*.toml"))
    # budget, model_file, planar6, reproduce, reproduce_bands, spatial10, theses, zmp_study
    assert len(shipped) == 8
    for path in shipped:
        assert load_toml(path) == tomllib.loads(path.read_text(encoding="utf-8")), path.name
    planar6 = next(path for path in shipped if path.name == "planar6.toml")
    assert load_toml(planar6)["h_bridge"]["pwm_bits"]["value"] == 8


def test_missing_folder_and_nul_are_refused(tmp_path: Path) -> None:
    assert refusal(tmp_path / "none.toml") == "an existing TOML file"
    assert refusal(tmp_path) == "a regular TOML file (this is a folder)"
    assert refusal(tmp_path / "a\0b.toml") == "a readable TOML file (embedded null byte)"
    file = write(tmp_path, "a = 1\n")
    below = refusal(file / "below.toml")  # the OS says why, in its words
    if sys.platform != "win32":
        assert below == "a readable TOML file (Not a directory)"


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")
def test_dev_zero_is_refused_without_reading_it() -> None:
    started = time.perf_counter()
    assert refusal(Path("/dev/zero")) == "a regular TOML file (this is a device)"
    assert time.perf_counter() - started < 1.0  # it used to read until MemoryError


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this OS")
def test_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    outcome: list[str] = []

    def load() -> None:
        try:
            load_toml(fifo)
        except ValidationError as error:
            outcome.append(error.valid)

    reader = threading.Thread(target=load, daemon=True)  # a blocked open() must not hang CI
    reader.start()
    reader.join(timeout=10.0)
    assert not reader.is_alive(), "load_toml blocked on a FIFO"
    assert outcome == ["a regular TOML file (this is a FIFO)"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this OS")
@pytest.mark.parametrize("swapped", ["fifo", "folder"])
def test_a_file_swapped_after_the_check_is_refused_without_blocking(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, swapped: str
) -> None:
    # stat() sees a regular file; what is opened is a FIFO (opened blocking, it would wait
    # for a writer) or a folder.
    regular = os.stat(write(tmp_path, "a = 1\n"))
    target = tmp_path / swapped
    os.mkfifo(target) if swapped == "fifo" else target.mkdir()
    real_stat = os.stat

    def stat(path: object, *args: object, **kwargs: object) -> os.stat_result:
        return regular if path == target else real_stat(path, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(param_file.os, "stat", stat)
    outcome: list[str] = []

    def load() -> None:
        try:
            load_toml(target)
        except ValidationError as error:
            outcome.append(error.valid)

    reader = threading.Thread(target=load, daemon=True)
    reader.start()
    reader.join(timeout=10.0)
    assert not reader.is_alive(), "load_toml blocked on a FIFO"
    what = "a FIFO" if swapped == "fifo" else "a folder"
    assert outcome == [f"a regular TOML file (this is {what})"]


@pytest.mark.skipif(sys.platform == "win32" or os.geteuid() == 0, reason="root reads anything")
def test_an_unreadable_file_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "a = 1\n")
    path.chmod(0)
    assert refusal(path) == "a readable TOML file (Permission denied)"


def test_the_size_cap_is_checked_before_reading(tmp_path: Path) -> None:
    at_cap = write(tmp_path, "#" * (MAX_FILE_BYTES - 1) + "\n", "at_cap.toml")
    assert at_cap.stat().st_size == MAX_FILE_BYTES == 262_144
    assert load_toml(at_cap) == {}
    sparse = tmp_path / "sparse.toml"
    with sparse.open("wb") as stream:
        stream.truncate(10 * 2**30)  # 10 GiB of holes: refused on its size, never read
    started = time.perf_counter()
    assert refusal(sparse) == f"at most 262144 bytes (it has {10 * 2**30} or more)"
    assert time.perf_counter() - started < 1.0


def test_text_that_is_not_utf8_is_refused_with_its_line(tmp_path: Path) -> None:
    path = write(tmp_path, b"[geometry]\nl1 = 0.3\n# \xff\xfe\n")
    assert refusal(path) == "UTF-8 text (byte 0xff on line 3 is not UTF-8)"
    assert load_toml(write(tmp_path, b"\xef\xbb\xbf[gait]\nperiod = 1.0\n")) == {
        "gait": {"period": 1.0}
    }


def test_toml_syntax_errors_and_huge_integers_are_refused(tmp_path: Path) -> None:
    bad = write(tmp_path, "[geometry\nl1 = 0.3\n", "bad.toml")
    assert refusal(bad).startswith("valid TOML (Expected ']' at the end of a table declaration")
    digits = write(tmp_path, "a = " + "1" * 5000 + "\n", "digits.toml")
    assert refusal(digits) == "TOML whose integers have at most 4300 digits"


@pytest.mark.parametrize("parts", [MAX_KEY_PARTS + 1, 20_000])
def test_long_dotted_keys_are_refused_before_parsing(tmp_path: Path, parts: int) -> None:
    path = write(tmp_path, "[gait]\n\n" + ".".join(["a"] * parts) + " = 1\n")
    started = time.perf_counter()
    valid = refusal(path)
    assert time.perf_counter() - started < 1.0  # tomllib alone: 15-30 s and 2.5 GB at 20,000
    assert valid == f"TOML with dotted keys of at most 16 parts (line 3 has one of {parts})"


@pytest.mark.parametrize(
    "text",
    [
        "[" + ".".join(["t"] * 17) + "]\n",
        "[[" + " . ".join(["t"] * 17) + "]]\n",
        ".".join(['"q"'] * 17) + " = 1\n",
        "a = { " + ".".join(["'q'"] * 17) + " = 1 }\n",
    ],
)
def test_headers_quoted_and_inline_keys_count_their_parts(tmp_path: Path, text: str) -> None:
    assert refusal(write(tmp_path, text)).endswith("(line 1 has one of 17)")


def test_a_key_of_16_parts_loads(tmp_path: Path) -> None:
    tables = load_toml(write(tmp_path, ".".join(["a"] * 15) + '."b" = 1\n'))
    inner = tables
    for _ in range(15):
        inner = inner["a"]
    assert inner == {"b": 1}


@pytest.mark.parametrize(
    ("text", "deep"),
    [
        ("a = " + "[" * MAX_NESTING + "]" * MAX_NESTING + "\n", False),
        ("a = " + "[" * (MAX_NESTING + 1) + "]" * (MAX_NESTING + 1) + "\n", True),
        ("x = 1\n\na = " + "[" * 5000 + "]" * 5000 + "\n", True),  # RecursionError before
        ("a = " + "{b = " * 5000 + "1" + "}" * 5000 + "\n", True),
        ("a = [" + "[1], " * 20_000 + "]\n", False),  # wide, not deep
    ],
)
def test_deep_nesting_is_refused_before_parsing(tmp_path: Path, text: str, deep: bool) -> None:
    path = write(tmp_path, text)
    if deep:
        line = 3 if text.startswith("x") else 1
        assert refusal(path) == f"TOML nested at most 16 deep (line {line} nests deeper)"
    else:
        assert "a" in load_toml(path)


def test_brackets_dots_and_hashes_in_strings_and_comments_do_not_count(tmp_path: Path) -> None:
    many = ".".join(["x"] * 40)
    text = (
        f'a = "{many} [[[[[[[[[[[[[[[[[[[[ #"\n'
        f"b = '{many} {{{{{{{{{{{{{{{{{{{{'\n"
        f'c = """\n{many}\n\\"""\n[[[[[[[[[[[[[[[[[[[[[[\n"""\n'
        f"d = '''{many}\n]]]]''''\n"
        f"# {many} [[[[[[[[[[[[[[[[[[[[[[\n"
        f'"{many}" = 2\n'
    )
    tables = load_toml(write(tmp_path, text))
    assert tables["a"] == f"{many} [[[[[[[[[[[[[[[[[[[[ #"
    assert tables["c"] == f'{many}\n"""\n[[[[[[[[[[[[[[[[[[[[[[\n'
    assert tables["d"] == f"{many}\n]]]]'"
    assert tables[many] == 2


@settings(max_examples=200, deadline=None)
@given(st.lists(st.text(alphabet=st.sampled_from("ab.[]{}#'\"\\\n\t é"), max_size=30), max_size=8))
def test_any_strings_load_as_written(
    tmp_path_factory: pytest.TempPathFactory, texts: list[str]
) -> None:
    # Basic strings (JSON escapes are TOML escapes), and literal ones where TOML allows.
    lines = [f"b{i} = {json.dumps(text)}" for i, text in enumerate(texts)]
    lines += [f"l{i} = '{t}'" for i, t in enumerate(texts) if not set("'\n") & set(t)]
    lines += [f"m{i} = '''{t}'''" for i, t in enumerate(texts) if "'" not in t]
    path = write(tmp_path_factory.mktemp("strings"), "\n".join(lines) + "\n")
    tables = load_toml(path)
    for i, text in enumerate(texts):
        assert tables[f"b{i}"] == text
        if f"m{i}" in tables:  # a newline right after ''' is dropped, as TOML says
            assert tables[f"m{i}"] == text.removeprefix("\n")
