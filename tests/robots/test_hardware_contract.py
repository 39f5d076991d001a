"""Every registered robot with boards gives ``biped emulate`` and ``biped run`` what they need:
plants of each kind, a gait whose size the budget prices, and refusals naming the option."""

from __future__ import annotations

import pytest

from biped.errors import ValidationError
from biped.hw.emulator import PLANTS
from biped.jobs.budget import costs, gait_estimate
from biped.robots import registry
from biped.robots.hardware import HardwareStack
from biped.robots.registry import make_plant

STACKS = {
    name: stack for name in registry.names() if (stack := registry.get(name).hardware()) is not None
}


def test_both_reference_robots_have_boards() -> None:
    assert {"planar6", "spatial10"} <= set(STACKS)


@pytest.mark.parametrize("name", list(STACKS))
def test_the_run_gait_is_priced_by_parts_the_budget_has(name: str) -> None:
    stack = STACKS[name]
    gait = stack.run_gait(2)
    size = gait.plan_size()
    for part in (size.plan_part, size.model_plan_part, size.plots_part, size.gif_part):
        assert part in costs()
    one, more = gait_estimate(gait), gait_estimate(gait.with_options(steps=stack.max_steps))
    assert 0.0 < one.memory_bytes <= more.memory_bytes


@pytest.mark.parametrize("name", list(STACKS))
def test_the_joint_plant_and_an_unknown_plant(name: str) -> None:
    stack: HardwareStack = STACKS[name]
    robot = registry.get(name)
    plant = make_plant(name, "joint", 0.01)
    assert len(plant.joints) == robot.dof
    assert "joint" in PLANTS
    with pytest.raises(ValidationError, match="--plant"):
        stack.plant("rubber", 0.01)


@pytest.mark.parametrize("name", list(STACKS))
def test_an_unknown_controller_is_refused_by_its_option(name: str) -> None:
    with pytest.raises(ValidationError, match="--controller"):
        STACKS[name].check_run(["/x"], "no_such_controller", 2)


def test_a_robot_without_boards_is_refused_with_those_that_have_them() -> None:
    with pytest.raises(ValidationError, match="one of planar6, spatial10"):
        make_plant("walker", "joint", 0.01)
