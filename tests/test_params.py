"""Parameter entries: unit kinds, ranges, counts, and errors in the terms the user wrote."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pytest

from biped.errors import EXCERPT_CHARS, UnitError, ValidationError
from biped.params import Quantity, in_file_terms, load_data_file, merge_overrides
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.gait import Spatial10GaitParams
from biped.units import UNIT_KINDS, kind_of_unit, to_si

PLANAR6 = load_data_file("planar6.toml")
SPATIAL10 = load_data_file("spatial10.toml")
DOCS = Path(__file__).parents[1] / "docs" / "parameters.md"


def merged(overrides: dict[str, Any], base: dict[str, Any] | None = None) -> dict[str, Any]:
    return merge_overrides(PLANAR6 if base is None else base, overrides, "test")


# --- kinds of units --------------------------------------------------------------------


def test_each_unit_belongs_to_one_kind_and_the_shipped_files_use_only_known_units() -> None:
    units = [unit for kind in UNIT_KINDS for unit in kind.unit_names]
    assert len(units) == len(set(units)) == 33
    used = set()
    for path in (Path(__file__).parents[1] / "src/biped/robots/data").glob("*.toml"):
        used |= set(re.findall(r'unit = "([^"]*)"', path.read_text(encoding="utf-8")))
    assert len(used) == 28 and used <= set(units)
    assert kind_of_unit("deg") is kind_of_unit("rad") is UNIT_KINDS[1]
    assert kind_of_unit("furlong") is None and kind_of_unit(["m"]) is None


def test_every_kind_is_in_the_docs_table_with_its_units_and_range() -> None:
    rows = {
        cells[0]: cells[1:3]
        for line in DOCS.read_text(encoding="utf-8").splitlines()
        if line.startswith("| ")
        and len(cells := [c.strip() for c in line.strip("|").split("|")]) == 4
    }
    for kind in UNIT_KINDS:
        units, valid = rows[kind.name]
        assert units == ", ".join(f"`{unit}`" for unit in kind.unit_names)
        in_some_unit = {kind.describe(unit).split(" in ", 1)[1] for unit in kind.unit_names}
        assert valid in in_some_unit, kind.name
    assert len(rows) == len(UNIT_KINDS) + 1  # and the header


@pytest.mark.parametrize(
    ("value", "unit", "si"),
    [
        (35, "cm", 0.35),
        (150, "mm", 0.15),
        (15, "deg", 15 * math.pi / 180),
        (-90, "deg", -math.pi / 2),
        (1, "ms", 1e-3),
        (50, "%", 0.5),
        (1200, "count", 1200.0),
        (1200.0, "count", 1200.0),
        (-0.32, "1", -0.32),
        (3600, "deg", 20 * math.pi),  # the bounds themselves are valid
        (1000, "m", 1000.0),
        (0, "kg", 0.0),
    ],
)
def test_valid_values_convert_to_si(value: float, unit: str, si: float) -> None:
    assert to_si("entry", value, unit) == pytest.approx(si, rel=1e-15, abs=0)


@pytest.mark.parametrize(
    ("value", "unit", "valid"),
    [
        (-0.001, "m", "a finite length in [0, 1000] m"),
        (1000.001, "m", "a finite length in [0, 1000] m"),
        (-5, "mm", "a finite length in [0, 1e+06] mm"),
        (3600.001, "deg", "a finite angle in [-3600, 3600] deg"),
        (-1, "s", "a finite time in [0, 1e+06] s"),
        (101, "%", "a finite duty cycle in [0, 100] %"),
        (-1, "V/rad", "a finite voltage per angle in [0, 1e+06] V/rad"),
        (math.nan, "1", "a finite number in [-1e+15, 1e+15]"),
        (math.inf, "m", "a finite length in [0, 1000] m"),
        (-math.inf, "deg", "a finite angle in [-3600, 3600] deg"),
        (1.5, "count", "a whole number in [0, 2147483647]"),
        (-1, "count", "a whole number in [0, 2147483647]"),
        (2**31, "count", "a whole number in [0, 2147483647]"),
        (10**400, "m", "a finite length in [0, 1000] m"),  # beyond the largest float
        (True, "m", "a finite length in [0, 1000] m"),
        ("0.3", "m", "a finite length in [0, 1000] m"),
    ],
)
def test_values_outside_their_kind_are_refused_in_the_unit_written(
    value: object, unit: str, valid: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        to_si("entry", value, unit)
    error = caught.value
    assert type(error) is ValidationError
    assert (error.field, error.unit, error.valid) == ("entry", unit, valid)
    assert error.value is value  # as written, not converted


# --- overrides: the kind of the entry --------------------------------------------------


@pytest.mark.parametrize(
    ("base", "section", "key", "unit", "kind", "expected"),
    [
        ("planar6", "geometry", "l1", "deg", "angle", "length"),
        ("planar6", "limits", "hip_min", "V", "voltage", "angle"),
        ("planar6", "gait", "period", "m", "length", "time"),
        ("planar6", "gait", "apex_time_ratio", "kg", "mass", "ratio"),
        ("planar6", "geometry", "knee_sign", "count", "count", "number"),
        ("spatial10", "gait", "dt", "deg", "angle", "time"),
        ("spatial10", "gait", "n_preview", "s", "time", "count"),
        ("spatial10", "mass", "m_c", "furlong", None, "mass"),
    ],
)
def test_an_override_in_a_unit_of_another_kind_is_refused(
    base: str, section: str, key: str, unit: str, kind: str | None, expected: str
) -> None:
    sections = PLANAR6 if base == "planar6" else SPATIAL10
    with pytest.raises(UnitError) as caught:
        merged({section: {key: {"value": 17, "unit": unit}}}, sections)
    error = caught.value
    assert (error.field, error.value, error.unit) == (f"{section}.{key}", 17, unit)
    assert (error.kind, error.expected) == (kind, expected)
    assert error.units == next(k.unit_names for k in UNIT_KINDS if k.name == expected)
    given = f"'{unit}' is a unit of {kind}" if kind else f"unknown unit '{unit}'"
    assert str(error).endswith(f"({given})") and "\n" not in str(error)


def test_the_reported_case_a_length_in_degrees_is_refused_by_the_robot_loader() -> None:
    with pytest.raises(UnitError) as caught:
        Planar6Params.load({"geometry": {"l1": {"value": 17, "unit": "deg"}}})
    assert str(caught.value) == (
        "geometry.l1 = 17 deg is invalid: must be a length in m, mm or cm "
        "('deg' is a unit of angle)"
    )


def test_an_override_in_another_unit_of_the_same_kind_converts_and_keeps_what_was_written() -> None:
    sections = merged(
        {
            "geometry": {"l_af": {"value": 150, "unit": "mm"}, "l1": 0.32},
            "limits": {"hip_max": {"value": 1.2, "unit": "rad"}},
        }
    )
    assert sections["geometry"]["l_af"] == Quantity(0.15, "mm", "test")
    assert sections["geometry"]["l_af"].value_as_written == 150
    assert sections["geometry"]["l1"] == Quantity(0.32, "m", "test")
    assert sections["limits"]["hip_max"] == Quantity(1.2, "rad", "test")
    assert sections["limits"]["hip_min"] == PLANAR6["limits"]["hip_min"]  # untouched
    # spatial10's dt in seconds instead of milliseconds: the same plan setting.
    gait = Spatial10GaitParams.load({"gait": {"dt": {"value": 0.002, "unit": "s"}}})
    assert gait.dt_s == 0.002


@pytest.mark.parametrize(
    ("overrides", "field", "value", "unit"),
    [
        ({"geometry": {"l3": math.nan}}, "geometry.l3", math.nan, "m"),
        ({"geometry": {"l6": math.nan}}, "geometry.l6", math.nan, "m"),
        ({"geometry": {"l6": math.inf}}, "geometry.l6", math.inf, "m"),
        ({"geometry": {"l1": math.inf}}, "geometry.l1", math.inf, "m"),
        ({"geometry": {"l1": 1e200}}, "geometry.l1", 1e200, "m"),  # was an OverflowError
        ({"geometry": {"l3": -0.1}}, "geometry.l3", -0.1, "m"),
        ({"limits": {"hip_max": math.inf}}, "limits.hip_max", math.inf, "deg"),
        ({"limits": {"hip_min": -math.inf}}, "limits.hip_min", -math.inf, "deg"),
        ({"geometry": {"knee_sign": math.nan}}, "geometry.knee_sign", math.nan, "1"),
        ({"gait": {"period": {"value": -500, "unit": "ms"}}}, "gait.period", -500, "ms"),
    ],
)
def test_values_not_finite_or_out_of_range_are_refused(
    overrides: dict[str, Any], field: str, value: float, unit: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        Planar6Params.load(overrides)
    error = caught.value
    assert (error.field, error.unit) == (field, unit)
    assert error.value == value or (math.isnan(value) and math.isnan(error.value))  # type: ignore[arg-type]
    assert error.valid.startswith("a finite ")


def test_an_integer_of_400_digits_is_refused_with_a_short_message() -> None:
    with pytest.raises(ValidationError) as caught:
        Planar6Params.load({"geometry": {"l1": int("1" * 400)}})
    error = caught.value
    assert error.field == "geometry.l1" and error.value == int("1" * 400)
    assert str(error) == (
        "geometry.l1 = <integer of 400 digits> m is invalid: must be a finite length in [0, 1000] m"
    )


@pytest.mark.parametrize(
    ("knee_sign", "field", "valid"),
    [
        (1.5, "geometry.knee_sign", "+1 or -1"),  # int() would have made it 1
        (0, "geometry.knee_sign", "+1 or -1"),
        (math.nan, "geometry.knee_sign", "a finite number in [-1e+15, 1e+15]"),
    ],
)
def test_knee_sign_must_be_plus_or_minus_one(knee_sign: float, field: str, valid: str) -> None:
    with pytest.raises(ValidationError) as caught:
        Planar6Params.load({"geometry": {"knee_sign": knee_sign}})
    assert (caught.value.field, caught.value.valid) == (field, valid)
    assert Planar6Params.load({"geometry": {"knee_sign": -1}}).knee_sign == -1
    assert Planar6Params.load({"geometry": {"knee_sign": -1.0}}).knee_sign == -1


def test_counts_must_be_whole_numbers_never_rounded() -> None:
    with pytest.raises(ValidationError) as caught:
        Spatial10GaitParams.load({"gait": {"n_preview": 1.5}})
    error = caught.value
    assert (error.field, error.value, error.unit) == ("gait.n_preview", 1.5, "count")
    assert str(error) == (
        "gait.n_preview = 1.5 is invalid: must be a whole number in [0, 2147483647]"
    )
    gait = Spatial10GaitParams.load({"gait": {"n_preview": 600.0}})
    assert gait.n_preview == 600 and isinstance(gait.n_preview, int)


def test_a_hand_made_section_with_a_fractional_count_is_refused_by_the_gait() -> None:
    gait = dict(SPATIAL10["gait"])
    gait["n_preview"] = Quantity(1.5, "count", "hand-made")
    with pytest.raises(ValidationError) as caught:
        Spatial10GaitParams.from_section(gait)
    assert (caught.value.field, caught.value.value) == ("gait.n_preview", 1.5)


@pytest.mark.parametrize(
    ("entry", "fragment"),
    [
        ({"value": 5, "unti": "mm"}, "unknown ['unti']"),  # a typo must not keep the old unit
        ({"unit": "mm"}, "no value"),
    ],
)
def test_an_override_table_needs_a_value_and_only_known_fields(
    entry: dict[str, Any], fragment: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        merged({"geometry": {"l_an": entry}})
    assert caught.value.field == "geometry.l_an" and caught.value.value == entry
    assert caught.value.valid == f"a number or a table of value, unit, source ({fragment})"


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"geometry": 3}, "geometry"),
        ({"geometry": {"l1": {"value": 0.3, "unit": ["m"]}}}, "geometry.l1"),
        (["geometry"], "overrides"),
    ],
)
def test_overrides_of_the_wrong_shape_are_refused(overrides: Any, field: str) -> None:
    with pytest.raises(ValidationError) as caught:
        merged(overrides)
    assert caught.value.field == field


def test_meta_is_ignored_and_the_origin_becomes_the_source() -> None:
    sections = merged({"meta": {"robot": "mine"}, "gait": {"period": 0.9}})
    assert sections["gait"]["period"] == Quantity(0.9, "s", "test")
    assert sections.keys() == PLANAR6.keys()


# --- errors in the user's terms ----------------------------------------------------------


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (
            {"posture": {"z_cd": {"value": 56, "unit": "cm"}}},
            "posture.z_cd = 56 cm is invalid: must be between 0.0000 m and 0.5600 m "
            "(the right leg's reach)",
        ),
        (
            {"geometry": {"foot_width": {"value": 0, "unit": "mm"}}},
            "geometry.foot_width = 0 mm is invalid: must be a finite length > 0 m",
        ),
        (
            {"posture": {"theta01": {"value": -1.2, "unit": "rad"}}},
            "posture.theta01 = -1.2 rad is invalid: must be within [-1.0472, 1.5708] rad",
        ),
    ],
)
def test_robot_checks_name_the_file_key_and_the_value_as_written(
    overrides: dict[str, Any], message: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        Spatial10Params.load(overrides)
    assert str(caught.value) == message


def test_planar6_checks_quote_the_value_as_written() -> None:
    with pytest.raises(ValidationError) as caught:
        Planar6Params.load({"geometry": {"l2": {"value": 0, "unit": "cm"}}})
    assert str(caught.value) == "geometry.l2 = 0 cm is invalid: must be a length > 0 m"


def test_an_error_about_no_single_entry_is_left_as_it_is() -> None:
    error = ValidationError("limits of r_knee", (1.0, 0.5), "lower < upper")
    assert in_file_terms(error, PLANAR6) is error
    assert in_file_terms(ValidationError("geometry.l9", 1, "x"), PLANAR6).field == "geometry.l9"


def test_a_10_mb_string_gives_a_short_message_and_keeps_the_value() -> None:
    huge = "x" * 10_000_000
    with pytest.raises(ValidationError) as caught:
        Planar6Params.load({"geometry": {"l1": huge}})
    assert caught.value.value is huge
    message = str(caught.value)
    quoted = message.split(" = ", 1)[1].split(" m is invalid", 1)[0]
    assert len(quoted) == EXCERPT_CHARS and quoted.endswith("…")
    assert len(message) < 2 * EXCERPT_CHARS


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"period": 0}, "gait.period = 0 s is invalid: must be a finite number > 0 s"),
        ({"step_length": {"value": 0, "unit": "cm"}}, "gait.step_length = 0 cm is invalid"),
        ({"apex_height": {"value": 0, "unit": "mm"}}, "gait.apex_height = 0 mm is invalid"),
        ({"hip_height": 0.0}, "gait.hip_height = 0.0 m is invalid"),
        ({"double_support_ratio": 0.6}, "gait.double_support_ratio = 0.6 is invalid"),
        ({"apex_time_ratio": 1.5}, "gait.apex_time_ratio = 1.5 is invalid: must be in ("),
        ({"apex_forward_ratio": 2.5}, "gait.apex_forward_ratio = 2.5 is invalid: must be in (0"),
        ({"x_sd_ratio": 1}, "gait.x_sd_ratio = 1 is invalid: must be in [0, 1)"),
        ({"x_ed_ratio": 1.0}, "gait.x_ed_ratio = 1.0 is invalid: must be in [0, 1)"),
        ({"toe_off_angle": 95}, "gait.toe_off_angle = 95 deg is invalid: must be in (0, 90) deg"),
        (
            {"heel_strike_angle": {"value": 2, "unit": "rad"}},
            "gait.heel_strike_angle = 2 rad is invalid: must be in (0, 90) deg",
        ),
    ],
)
def test_planar6_gait_checks_name_the_file_key_of_an_override(
    entry: dict[str, Any], message: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        Planar6GaitParams.load({"gait": entry})
    assert str(caught.value).startswith(message)
    (key,) = entry
    assert caught.value.field == f"gait.{key}"


def test_planar6_gait_options_are_named_as_options() -> None:
    # The option wins over the file, and its error names the option's field in SI.
    assert Planar6GaitParams.load({"gait": {"period": 0}}, period_s=0.8).period_s == 0.8
    with pytest.raises(ValidationError) as caught:
        Planar6GaitParams.load({"gait": {"period": 0.9}}, period_s=-1.0)
    assert (caught.value.field, caught.value.value, caught.value.unit) == ("period", -1.0, None)
    # A shipped value that an option makes invalid is not blamed on a file.
    with pytest.raises(ValidationError) as caught:
        Planar6GaitParams.load({"gait": {"period": 0.9}}, apex_time_ratio=0.1)
    assert caught.value.field == "double_support_ratio (T_d/T_c)"


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"step_period": 0}, "gait.step_period = 0 s is invalid: must be a finite number > 0 s"),
        ({"dt": 0}, "gait.dt = 0 ms is invalid: must be a finite number > 0 s"),
        ({"g": 0}, "gait.g = 0 m/s^2 is invalid: must be a finite number > 0 m/s²"),
        ({"double_support": 10}, "gait.double_support = 10 s is invalid: must be in [0, step_"),
        ({"dt": {"value": 6, "unit": "s"}}, "gait.dt = 6 s is invalid: must be at most the sin"),
    ],
)
def test_spatial10_gait_checks_name_the_file_key_of_an_override(
    entry: dict[str, Any], message: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        Spatial10GaitParams.load({"gait": entry})
    assert str(caught.value).startswith(message)
    with pytest.raises(ValidationError) as caught:
        Spatial10GaitParams.load({"gait": {"dt": 2}}, dt_s=0.0)
    assert (caught.value.field, caught.value.value) == ("dt_s", 0.0)
