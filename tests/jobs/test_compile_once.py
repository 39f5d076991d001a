"""``biped walk`` compiles each MuJoCo model once per run."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import mujoco
import pytest

from biped.jobs.walk import WalkOptions, run_walk


@pytest.fixture
def compiled(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[int]]:
    """Counts every ``MjModel.from_xml_string`` call."""
    calls: list[int] = []
    compile_model = mujoco.MjModel.from_xml_string

    def counted(xml: str, *args: Any, **kwargs: Any) -> Any:
        calls.append(len(xml))
        return compile_model(xml, *args, **kwargs)

    monkeypatch.setattr(mujoco.MjModel, "from_xml_string", counted)
    yield calls


def test_a_free_planar6_walk_compiles_its_search_and_walk_models_once(
    compiled: list[int], tmp_path: Path
) -> None:
    # Two models: the hip search's (the thesis' motors) and the walk's (its drive's).
    run_walk(WalkOptions(robot="planar6", steps=3), tmp_path / "out", video=False)
    assert len(compiled) == 2


def test_a_hung_planar6_walk_and_its_report_compile_the_model_once(
    compiled: list[int], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("BIPED_NO_GL", "1")
    options = WalkOptions(robot="planar6", hung=True, controller="computed_torque", steps=3)
    run_walk(options, tmp_path / "out", video=True)
    assert len(compiled) == 1
