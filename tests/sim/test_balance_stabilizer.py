"""The balance stabilizer on GR1T2's model: its pelvis shift, leg length and ankle moments."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from biped.control.stabilizer import StabilizerGains
from biped.robots import registry
from biped.robots.model_file.file_robot import FileRobot
from biped.robots.model_file.walk3d_experiment import FileWalk
from biped.robots.model_file.walk3d_plan import standing_pose
from biped.robots.model_file.walk_model import WalkModel
from biped.sim.stabilizer import BalanceStabilizer

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "robots"

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("fourier_robot_descriptions") is None,
    reason="the GR1T2 model comes with the 'models' extra (fourier-robot-descriptions)",
)


class _Null:
    def reset(self) -> None:
        pass

    def step(self, k: int, q: np.ndarray, bias: np.ndarray, out: np.ndarray) -> None:
        out[:] = bias


@pytest.fixture(scope="module")
def standing() -> tuple[FileRobot, WalkModel, np.ndarray]:
    robot = registry.load_file(EXAMPLES / "gr1t2.toml")
    assert isinstance(robot, FileRobot)
    experiment = robot.walk_experiments()["free"]
    assert isinstance(experiment, FileWalk)
    walk = experiment.walk_model(robot.parameters())
    return robot, walk, standing_pose(walk, 0.8)[0]


def _stabilizer(
    robot: FileRobot, walk: WalkModel, qpos: np.ndarray, com_ref: np.ndarray
) -> tuple[BalanceStabilizer, mujoco.MjData]:
    model = walk.model
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    dofs = np.array([model.jnt_dofadr[model.joint(j).id] for j in robot.joints])
    stabilizer = BalanceStabilizer(
        _Null(),
        model,
        data,
        walk.names.trunk,
        walk.names.legs,
        walk.names.soles,
        walk.floor,
        dofs,
        np.ones(12),
        com_ref,
        np.full((com_ref.shape[0], 2), 0.5),
        math.sqrt(9.81 / 0.8),
        1e-3,
        StabilizerGains(enabled=True),
    )
    return stabilizer, data


def test_the_references_move_the_trunk_against_the_soles(
    standing: tuple[FileRobot, WalkModel, np.ndarray],
) -> None:
    robot, walk, stand = standing
    model = walk.model
    stabilizer, data = _stabilizer(robot, walk, stand, np.zeros((1, 2)))
    stabilizer.refresh_sensitivity()
    soles = [model.geom(s).id for s in walk.names.soles]
    trunk = model.body(walk.names.trunk).id
    address = np.array([model.jnt_qposadr[model.joint(j).id] for j in robot.joints])
    before = data.geom_xpos[soles] - data.xpos[trunk]
    for command, moved in (
        ([0.01, 0.0, 0.0], [[-0.01, 0, 0], [-0.01, 0, 0]]),
        ([0.0, 0.01, 0.0], [[0, -0.01, 0], [0, -0.01, 0]]),
        ([0.0, 0.0, 0.01], [[0, 0, -0.005], [0, 0, 0.005]]),  # the right leg longer
    ):
        shifted = mujoco.MjData(model)
        shifted.qpos[:] = stand
        shifted.qpos[address] += stabilizer.sensitivity @ np.array(command)
        mujoco.mj_kinematics(model, shifted)
        after = shifted.geom_xpos[soles] - shifted.xpos[trunk]
        # The first-order move, within 0.2 mm of 10 mm (the legs' curvature).
        assert np.abs(after - before - np.array(moved)).max() < 2e-4


def test_a_com_ahead_gives_ankle_moments_that_move_the_pressure_forward(
    standing: tuple[FileRobot, WalkModel, np.ndarray],
) -> None:
    robot, walk, stand = standing
    model = walk.model
    stabilizer, data = _stabilizer(robot, walk, stand, np.zeros((1, 2)))
    shift = np.array([0.02, -0.01])
    torque = np.zeros(12)
    stabilizer.ankle_torques(shift, 0, torque)
    load = 0.5 * float(np.sum(model.body_mass)) * 9.81
    wanted = -np.array([shift[1] * load, -shift[0] * load])  # -ΔM on each foot
    for leg in walk.names.legs:
        moment = np.zeros(3)
        for joint in leg[-2:]:
            moment += torque[robot.joints.index(joint)] * data.xaxis[model.joint(joint).id]
        # The ankle axes are nearly the foot's x and y: the moment within 1 % of -ΔM.
        assert np.abs(moment[:2] - wanted).max() < 0.01 * np.abs(wanted).max()
    # Forward CoP: the toe pressed down, a positive torque about each pitch axis (+y).
    pitch = [robot.joints.index(leg[-2]) for leg in walk.names.legs]
    assert all(torque[i] > 0.0 for i in pitch)


def test_the_soles_loads_are_mujocos_contact_forces(
    standing: tuple[FileRobot, WalkModel, np.ndarray],
) -> None:
    robot, walk, stand = standing
    model = walk.model
    stabilizer, data = _stabilizer(robot, walk, stand, np.zeros((1, 2)))
    for _ in range(50):  # settle on the floor, the joints free
        mujoco.mj_step(model, data)
    assert data.ncon > 4
    expected = np.zeros(2)
    wrench = np.zeros(6)
    for i in range(data.ncon):
        mujoco.mj_contactForce(model, data, i, wrench)
        for side, sole in enumerate(stabilizer.sole_ids):
            if sole in (data.contact.geom[i, 0], data.contact.geom[i, 1]):
                expected[side] += wrench[0]
    loads = stabilizer.sole_loads_n()
    assert expected.min() > 10.0  # both soles are down (the joints give way: not all the weight)
    np.testing.assert_allclose(loads, expected, rtol=1e-12)


def test_a_standing_robot_on_its_pattern_gets_no_correction(
    standing: tuple[FileRobot, WalkModel, np.ndarray],
) -> None:
    robot, walk, stand = standing
    model = walk.model
    probe = mujoco.MjData(model)
    probe.qpos[:] = stand
    mujoco.mj_forward(model, probe)
    com = probe.subtree_com[model.body(walk.names.trunk).id, :2].copy()
    stabilizer, _ = _stabilizer(robot, walk, stand, np.tile(com, (3, 1)))
    out = np.zeros(12)
    for k in range(3):
        stabilizer.step(k, np.zeros(12), np.zeros(12), out)
    # The COM on its pattern: no shift, no moment; only the load loop (no contacts here:
    # a measured split of nothing) stays at zero too.
    assert np.abs(stabilizer.command).max() < 1e-12
    assert np.abs(out).max() < 1e-9
