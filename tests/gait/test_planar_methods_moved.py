"""planar6's plans are the same after its planners moved to ``biped.gait`` (planar_*).

The figures were recorded with the planners still inside ``biped.robots.planar6`` (a 4-step
Table 4.1 walk at 100 Hz): joint trajectories, the planned ZMP and support interval, the
free walk's feed-forward torques and the longest step named on a step too long.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.planar_hip import PlanarZmp
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.free_feedforward import feedforward_torques
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.hip_choice import planned_zmp
from biped.robots.planar6.model import planar6_mjcf
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.pattern import Planar6GaitParams

REL = 1e-12


@dataclass(frozen=True)
class Recorded:
    robot: Planar6Params
    gait: Planar6GaitParams
    walk: Planar6Walk
    zmp: PlanarZmp
    tau: NDArray[np.float64]


@pytest.fixture(scope="module")
def recorded() -> Recorded:
    params = shipped_parameters()
    robot = Planar6Params.from_parameters(params)
    gait = Planar6GaitParams.from_parameters(params, steps=4, rate_hz=100.0)
    walk = plan_walk(robot, gait)
    model = mujoco.MjModel.from_xml_string(planar6_mjcf(params, free=True))
    zmp = planned_zmp(walk, model)
    dofs = np.array([model.jnt_dofadr[model.joint(name).id] for name in JOINTS])
    tau = feedforward_torques(walk, model, zmp, dofs)
    return Recorded(robot, gait, walk, zmp, tau)


def test_the_joint_trajectories_are_the_recorded_ones(recorded: Recorded) -> None:
    joints = recorded.walk.joints
    assert float(np.abs(joints.q).sum()) == pytest.approx(1518.262824084573, rel=REL)
    assert float(np.abs(joints.dq).sum()) == pytest.approx(1603.2209138521746, rel=REL)
    assert float(np.abs(joints.ddq).sum()) == pytest.approx(9971.730944204099, rel=REL)
    row = [
        -0.18200539095179702,
        0.7974491956549195,
        -0.6154438047031224,
        -0.33190217265956656,
        1.1116642292830765,
        -0.4826614013740799,
    ]
    np.testing.assert_allclose(joints.q[137], row, rtol=REL, atol=0.0)


def test_the_planned_zmp_and_support_are_the_recorded_ones(recorded: Recorded) -> None:
    zmp = recorded.zmp
    assert float(np.abs(zmp.zmp_x_m).sum()) == pytest.approx(258.7742619894131, rel=REL)
    assert float(np.abs(zmp.support_m).sum()) == pytest.approx(539.2801434620908, rel=REL)
    assert zmp.min_margin_m == pytest.approx(-0.16771006061234395, rel=REL)


def test_the_feedforward_torques_are_the_recorded_ones(recorded: Recorded) -> None:
    tau = recorded.tau
    assert float(np.abs(tau).sum()) == pytest.approx(4307.965158738246, rel=1e-11)
    row = [
        -6.1827593462561765,
        -7.284609795452525,
        0.011096265410615147,
        -0.3923107165953972,
        0.38959998586756994,
        -0.02238231275711126,
    ]
    np.testing.assert_allclose(tau[137], row, rtol=1e-10, atol=1e-12)


def test_a_step_too_long_still_names_the_recorded_longest(recorded: Recorded) -> None:
    gait = recorded.gait.with_options(step_length_m=0.9)
    with pytest.raises(ValidationError, match=r"at most 0\.5517 m for these legs at hip height"):
        plan_walk(recorded.robot, gait)
