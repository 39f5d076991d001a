"""Every free walk reports the distance walked, computed the same way: the trunk's forward
travel from the first logged sample to the last, against the plan's.

The plan's is a closed form: a walk of n steps of length L ends with the feet side by side
(n - 1) L ahead of where it started, the trunk above them. The measured one is checked
against the trunk body's own world position, logged apart (one physics step behind the
joint coordinates the distance is read from).

The four walks take about 25 s together.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np
import pytest

from biped.jobs.walk import WalkOptions, run_walk
from biped.robots import registry

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"


def _needs(module: str) -> pytest.MarkDecorator:
    return pytest.mark.skipif(
        importlib.util.find_spec(module) is None,
        reason=f"the model comes with the 'models' extra ({module})",
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    ("robot", "options", "step_length_m", "planned_tol_m", "walked_tol_m"),
    [
        # The brisk gait's 0.15 m steps; over 4 steps the preview's COM pattern ends 7 um
        # short of the last footprints (1e-10 m over 10 steps of Table 4.1).
        pytest.param("spatial10", {"gait": "brisk"}, 0.15, 1e-5, 0.01, id="spatial10"),
        # Table 4.1's 0.4 m steps; its hip spline ends exactly there.
        pytest.param("planar6", {}, 0.4, 1e-9, 0.02, id="planar6"),
        # Seed 000's hip spline ends exactly there.
        pytest.param("walker2d", {}, 0.15, 1e-9, 0.02, id="walker2d", marks=_needs("gymnasium")),
        # The model's own ZMP pass leaves the COM (and the trunk) 0.2 mm off over 10 steps.
        pytest.param(
            "gr1t2", {}, 0.15, 1e-3, 0.01, id="gr1t2", marks=_needs("fourier_robot_descriptions")
        ),
    ],
)
def test_the_distance_walked_is_the_trunks_travel_near_the_plans(
    tmp_path: Path,
    robot: str,
    options: dict[str, object],
    step_length_m: float,
    planned_tol_m: float,
    walked_tol_m: float,
) -> None:
    if robot not in ("spatial10", "planar6"):
        registry.load_file(EXAMPLES / f"{robot}.toml")
    steps = 4
    walk = WalkOptions(robot=robot, steps=steps, **options)  # type: ignore[arg-type]
    outcome = run_walk(walk, tmp_path, video=False)
    summary, result = outcome.summary, outcome.result
    assert summary["fell"] is False
    planned, walked = summary["planned_distance_m"], summary["distance_m"]
    assert isinstance(planned, float) and isinstance(walked, float)
    assert planned == pytest.approx((steps - 1) * step_length_m, abs=planned_tol_m)
    assert walked == pytest.approx(planned, abs=walked_tol_m)
    # The trunk body's world x, logged by the body log: the same travel, one physics step
    # apart (measured: 5e-5 m for planar6, below 1e-5 m for the others).
    model = mujoco.MjModel.from_xml_string(result.mjcf)
    trunk = model.body(registry.get(robot).model().names.trunk).id
    body_x_m = result.bodies_m[:, trunk, 0]
    assert walked == pytest.approx(float(body_x_m[-1] - body_x_m[0]), abs=1e-4)
    assert not np.isnan(result.trunk_x_m).any()
    page = (tmp_path / "summary.md").read_text(encoding="utf-8")
    shown = f"| distance walked (planned) | {1000 * walked:.0f} mm ({1000 * planned:.0f} mm) |"
    assert shown in page
