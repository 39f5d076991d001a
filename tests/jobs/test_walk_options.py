"""``WalkOptions``: the registry picks the experiment, the experiment checks its options."""

from __future__ import annotations

import pytest

from biped.errors import ValidationError
from biped.jobs.walk import WalkOptions
from biped.robots.planar6.experiments import Planar6FreeOptions, Planar6HungOptions
from biped.robots.spatial10.experiments import Spatial10WalkOptions
from biped.robots.spatial10.params import shipped_parameters as spatial10_parameters


def test_each_experiment_gets_its_own_options_with_its_defaults() -> None:
    spatial = WalkOptions().experiment_options
    assert spatial == Spatial10WalkOptions(controller="computed_torque", gait="table_4_1")
    assert spatial.zmp_passes == 1 and spatial.gait_params(spatial10_parameters()).steps == 10
    assert (
        WalkOptions(gait="brisk").experiment_options.gait_params(spatial10_parameters()).steps == 20
    )
    free = WalkOptions(robot="planar6", step_length_m=0.3).experiment_options
    assert free == Planar6FreeOptions(steps=10, step_length_m=0.3, hip="zmp", drive="geared")
    hung = WalkOptions(robot="planar6", hung=True, controller="all").experiment_options
    assert hung == Planar6HungOptions(controller="all", steps=10)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (
            {"robot": "walker"},
            "--robot = 'walker' is invalid: must be one of ['planar6', 'spatial10']",
        ),
        ({"hung": True}, "--hung = True is invalid: must be used with --robot planar6 only"),
        (
            {"robot": "planar6", "hung": True, "drive": "geared"},
            "--drive = 'geared' is invalid: must be left out for planar6 hung: only planar6 free "
            "takes it",
        ),
        (
            {"robot": "planar6", "step_period_s": 1.0, "n_preview": 10},
            "--preview = 10 is invalid: must be left out for planar6 free: only spatial10 takes it",
        ),
        (
            {"step_length_m": 0.2, "hip": "zmp"},
            "--hip = 'zmp' is invalid: must be left out for spatial10: only planar6 free takes it",
        ),
        (
            {"robot": "planar6", "steps": 1},
            "--steps = 1 is invalid: must be an integer >= 2 (a walk is at least a half step "
            "out of standstill and a closing half step)",
        ),
        (
            {"robot": "planar6", "hung": True, "steps": 2},
            "--steps = 2 is invalid: must be an integer >= 3 with --hung (a start-up step, a "
            "steady step and a stop: its errors are measured on the steady steps; a free walk "
            "takes 2)",
        ),
        ({"steps": 1}, "--steps = 1 is invalid: must be an integer >= 2 (a walk is at least"),
        ({"zmp_passes": 6}, "--zmp-passes = 6 is invalid: must be an integer from 0 to 5"),
        (
            {"robot": "planar6", "controller": "pid_II"},
            "one of ['computed_torque'] (the others run with --hung)",
        ),
    ],
)
def test_bad_options_name_the_option_and_what_is_valid(
    options: dict[str, object], message: str
) -> None:
    with pytest.raises(ValidationError) as error:
        WalkOptions(**options)  # type: ignore[arg-type]
    assert message in str(error.value)


def test_a_free_planar6_walk_takes_two_steps_as_every_walk_and_hung_takes_three() -> None:
    # 2 swings, a half step out and a closing half step, are a walk; the hung experiment
    # measures steady steps and needs a third.
    assert WalkOptions(robot="planar6", steps=2).steps == 2
    assert WalkOptions(robot="planar6", hung=True, steps=3).steps == 3
    with pytest.raises(ValidationError, match=r"--steps = 2 is invalid: must be an integer >= 3"):
        WalkOptions(robot="planar6", hung=True, steps=2)
