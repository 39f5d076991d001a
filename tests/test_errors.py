"""Error messages: one line, a short excerpt of the value, the value itself kept whole."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from biped.errors import EXCERPT_CHARS, UnitError, ValidationError, excerpt


def test_the_message_quotes_the_value_with_its_unit() -> None:
    error = ValidationError("geometry.l1", 17, "a length", unit="deg")
    assert (error.field, error.value, error.valid, error.unit) == (
        "geometry.l1",
        17,
        "a length",
        "deg",
    )
    assert str(error) == "geometry.l1 = 17 deg is invalid: must be a length"
    # Dimensionless units read badly after the number and are left out of the message.
    assert str(ValidationError("gait.n_preview", 1.5, "whole", unit="count")) == (
        "gait.n_preview = 1.5 is invalid: must be whole"
    )
    assert (
        str(ValidationError("steps", "x", "an integer"))
        == "steps = 'x' is invalid: must be an integer"
    )


def test_a_unit_error_carries_both_kinds() -> None:
    error = UnitError("gait.dt", 0.06, "deg", "angle", "time", ("s", "ms"))
    assert isinstance(error, ValidationError)
    assert (error.kind, error.expected, error.units, error.unit) == (
        "angle",
        "time",
        ("s", "ms"),
        "deg",
    )
    assert (
        str(error)
        == "gait.dt = 0.06 deg is invalid: must be a time in s or ms ('deg' is a unit of angle)"
    )
    unknown = UnitError("gait.dt", 1, ["s"], None, "time", ("s", "ms"))
    assert unknown.unit is None
    assert str(unknown) == "gait.dt = 1 is invalid: must be a time in s or ms (unknown unit ['s'])"


def test_a_10_mb_value_gives_a_short_message() -> None:
    huge = "x" * 10_000_000
    error = ValidationError("geometry.l1", huge, "a number", unit="m")
    assert error.value is huge
    assert str(error) == f"geometry.l1 = '{'x' * 98}… m is invalid: must be a number"


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (0.3, "0.3"),
        (-90, "-90"),
        (math.nan, "nan"),
        ("deg", "'deg'"),
        pytest.param(10**5000, "<integer of 5001 digits>", id="int-5001-digits"),  # no str()
        ((0.5, 0.25), "(0.5, 0.25)"),
    ],
)
def test_excerpts_of_short_values_are_their_repr(value: object, text: str) -> None:
    assert excerpt(value) == text


def test_excerpts_of_long_or_deep_values_are_cut() -> None:
    deep: list[Any] = []
    inner = deep
    for _ in range(100_000):  # repr() of it would exceed the recursion limit
        inner.append([])
        inner = inner[0]
    for value in ("y" * 10**6, {"value": "z" * 10**6}, b"b" * 10**6):
        text = excerpt(value)
        assert len(text) == EXCERPT_CHARS and text.endswith("…"), text
    assert excerpt("y" * 10**6) == "'" + "y" * 98 + "…"
    assert excerpt(deep) == "[[[[...]]]]"
    assert excerpt(list(range(10**5))) == "[0, 1, 2, 3, 4, 5, ...]"
    assert excerpt(7**500) == "<integer of 423 digits>"


def test_paths_are_quoted_whole() -> None:
    path = Path("/" + "d" * 100) / "robot.toml"
    assert excerpt(path) == repr(str(path))
    assert str(ValidationError("parameter file", path, "x")).startswith(
        f"parameter file = '{path}'"
    )
