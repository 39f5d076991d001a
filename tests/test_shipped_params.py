"""The shipped parameter files load to exactly the values they loaded to before unit checks.

``tests/data/shipped_params.json`` was recorded with the loader as it was before unit kinds,
ranges and counts were checked: every entry of every shipped file (value in SI, unit, source)
and the fields of the four records the reference robots start from. The checks must refuse
bad input only; the reference robots must not change by a bit. Added later and recorded
when added: the [verdict] sections, ``budget.toml``, ``model_file.toml``'s [planar_walk],
the planar gait's ``trunk_pitch_rad``, ``hip_ratio_min`` (0, the thesis') and
``closed_form_blends`` (False, planar6's), ``theses.toml``'s [s001_fig_3_4],
``reproduce.toml`` and ``budget.toml``'s [preview]. The sections of the former
``motors.toml`` and ``physics.toml`` moved, values unchanged, into the robot files that use
them.
"""

from __future__ import annotations

import dataclasses
import json
from importlib import resources
from pathlib import Path
from typing import Any

import pytest

from biped.params import load_data_file
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.gait import Spatial10GaitParams

RECORDED = json.loads(
    (Path(__file__).parent / "data" / "shipped_params.json").read_text(encoding="utf-8")
)
RECORDS = (Planar6Params, Spatial10Params, Planar6GaitParams, Spatial10GaitParams)


def test_every_shipped_file_was_recorded() -> None:
    shipped = resources.files("biped.robots").joinpath("data").iterdir()
    names = sorted(path.name for path in shipped if path.name.endswith(".toml"))
    assert names == sorted(RECORDED["files"]), "record a new data file in shipped_params.json"


@pytest.mark.parametrize("name", sorted(RECORDED["files"]))
def test_every_entry_loads_to_the_recorded_value_unit_and_source(name: str) -> None:
    loaded = load_data_file(name)
    recorded = RECORDED["files"][name]
    assert sorted(loaded) == sorted(recorded)
    for section, entries in recorded.items():
        assert sorted(loaded[section]) == sorted(entries), section
        for key, (value, unit, source) in entries.items():
            quantity = loaded[section][key]
            assert type(quantity.value) is float, f"{section}.{key}"
            assert quantity.value == value, f"{section}.{key}"  # exactly, not approximately
            assert (quantity.unit, quantity.source) == (unit, source), f"{section}.{key}"
    assert sum(len(entries) for entries in recorded.values()) >= 1


@pytest.mark.parametrize("record", RECORDS, ids=lambda record: record.__name__)
def test_the_reference_records_have_the_recorded_fields(record: Any) -> None:
    loaded = record.load()
    recorded = RECORDED["records"][record.__name__]
    fields = {field.name: getattr(loaded, field.name) for field in dataclasses.fields(loaded)}
    assert sorted(fields) == sorted(recorded)
    for name, value in fields.items():
        expected = recorded[name]
        if isinstance(value, tuple):
            value = list(value)
        assert value == expected, name
        assert type(value) is type(expected), name  # an int stays an int (n_preview, steps)
