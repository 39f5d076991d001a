"""One motor-driven joint in MuJoCo against the joint-level plant (same motor, same load)."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from biped.actuation.drive import HBridge  # noqa: E402
from biped.actuation.motor import gear_motor_from_section  # noqa: E402
from biped.actuation.sensors import QuadratureEncoder  # noqa: E402
from biped.errors import ValidationError  # noqa: E402
from biped.robots.planar6.params import shipped_parameters as planar6_parameters  # noqa: E402
from biped.sim.joint_loads import ChainLink, JointLoads  # noqa: E402
from biped.sim.joint_plant import JointPlant  # noqa: E402
from biped.sim.mjcf import single_joint_mjcf  # noqa: E402
from biped.sim.mujoco_plant import MujocoPlant  # noqa: E402
from biped.sim.plant import Plant  # noqa: E402

MASS_KG, COM_M, LENGTH_M = 0.25, 0.18, 0.3  # a planar6 shank hanging from its knee
INERTIA_KGM2 = MASS_KG * LENGTH_M**2 / 12.0
DT_S = 0.01
# Stated tolerance: the angles agree within 0.5 % of the range swept and the currents
# within 0.05 A over 3 s (measured: 0.27-0.32 % and 0.02 A).
ANGLE_TOLERANCE = 0.005
CURRENT_TOLERANCE_A = 0.05


def _pair(kind: str, bridge: HBridge | None) -> tuple[MujocoPlant, JointPlant]:
    motor = gear_motor_from_section(
        planar6_parameters().section("knee_ankle_motor"), "planar6_knee_ankle_motor"
    )
    model = mujoco.MjModel.from_xml_string(single_joint_mjcf(motor, MASS_KG, COM_M, INERTIA_KGM2))
    physics = MujocoPlant(model, ["joint"], [motor], DT_S, kind, bridge)  # type: ignore[arg-type]
    link = ChainLink(0, 1.0, 0.0, -LENGTH_M, 0.0, -COM_M, MASS_KG, INERTIA_KGM2)
    loads = JointLoads(("joint",), np.array([INERTIA_KGM2 + MASS_KG * COM_M**2]), ((link,),))
    joint = JointPlant([motor], loads, DT_S, 1e-3, kind, bridge, sweeps=10)  # type: ignore[arg-type]
    return physics, joint


@pytest.mark.parametrize("kind", ["voltage", "duty"])
def test_single_joint_matches_the_joint_level_plant(kind: str) -> None:
    bridge = (
        HBridge.from_section(planar6_parameters().section("h_bridge")) if kind == "duty" else None
    )
    physics, joint = _pair(kind, bridge)
    assert isinstance(physics, Plant)
    physics.reset([0.3])
    joint.reset([0.3])
    t = np.arange(300) * DT_S
    if kind == "voltage":
        commands = 6.0 * np.sin(2.0 * np.pi * t)
    else:  # square duty waves that drive the bridge into its 3 A limit
        commands = 0.5 + 0.2 * np.sign(np.sin(2.0 * np.pi * t))
    q_physics, q_joint, i_physics, i_joint = [], [], [], []
    for command in commands:
        q_physics.append(physics.step([command]).q_rad[0])
        q_joint.append(joint.step([command]).q_rad[0])
        i_physics.append(physics.current_a[0])
        i_joint.append(joint.state[0, 2])
    span = np.ptp(q_joint)
    assert span > 2.0  # the joint really moves (rad)
    assert np.max(np.abs(np.subtract(q_physics, q_joint))) < ANGLE_TOLERANCE * span
    assert np.max(np.abs(np.subtract(i_physics, i_joint))) < CURRENT_TOLERANCE_A
    if bridge is not None:
        assert np.max(np.abs(i_joint)) == pytest.approx(bridge.current_limit_a, abs=0.02)


@pytest.mark.parametrize(
    ("kind", "sensors", "bound_v"),
    [("voltage", "ideal", None), ("voltage", "ideal", 4.0), ("duty", "encoders", None)],
)
def test_step_into_gives_the_numbers_of_step(
    kind: str, sensors: str, bound_v: float | None
) -> None:
    motor = gear_motor_from_section(
        planar6_parameters().section("knee_ankle_motor"), "planar6_knee_ankle_motor"
    )
    xml = single_joint_mjcf(motor, MASS_KG, COM_M, INERTIA_KGM2)
    bridge = (
        HBridge.from_section(planar6_parameters().section("h_bridge")) if kind == "duty" else None
    )
    encoders = (
        [QuadratureEncoder.from_section(planar6_parameters().section("encoder"), motor.gear.ratio)]
        if sensors == "encoders"
        else None
    )
    plants = [
        MujocoPlant(
            mujoco.MjModel.from_xml_string(xml),
            ["joint"],
            [motor],
            DT_S,
            kind,  # type: ignore[arg-type]
            bridge,
            encoders,
            voltage_bound_v=bound_v,
        )
        for _ in range(2)
    ]
    stepped, into = plants
    t = np.arange(150) * DT_S
    wave = np.sin(2.0 * np.pi * t)
    commands = 0.5 + 0.3 * wave if kind == "duty" else 6.0 * wave
    first = stepped.reset([0.3])
    q, electric = np.zeros(1), np.zeros((2, 1))
    np.testing.assert_array_equal(into.reset([0.3]).q_rad, first.q_rad)
    path = []
    for command in commands:
        measurement = stepped.step([command])
        into.step_into(np.array([command]), q, electric)
        np.testing.assert_array_equal(q, measurement.q_rad)
        np.testing.assert_array_equal(electric[0], stepped.current_a)
        np.testing.assert_array_equal(electric[1], stepped.last_voltage)
        np.testing.assert_array_equal(into.data.qpos, stepped.data.qpos)
        path.append(q[0])
    assert np.ptp(path) > 0.5  # it moved (rad)


def test_step_into_refuses_a_wrong_shape_and_a_duty_outside_0_1() -> None:
    motor = gear_motor_from_section(
        planar6_parameters().section("knee_ankle_motor"), "planar6_knee_ankle_motor"
    )
    model = mujoco.MjModel.from_xml_string(single_joint_mjcf(motor, MASS_KG, COM_M, INERTIA_KGM2))
    plant = MujocoPlant(
        model,
        ["joint"],
        [motor],
        DT_S,
        "duty",
        HBridge.from_section(planar6_parameters().section("h_bridge")),
    )
    plant.reset([0.0])
    q, electric = np.zeros(1), np.zeros((2, 1))
    with pytest.raises(ValidationError):
        plant.step_into(np.array([0.5, 0.5]), q, electric)
    with pytest.raises(ValidationError):
        plant.step_into(np.array([0.5]), np.zeros(2), electric)
    with pytest.raises(ValidationError, match="duty"):
        plant.step_into(np.array([1.5]), q, electric)
