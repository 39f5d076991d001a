"""The torque-motor plant and the joint PD in torque."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from biped.sim.episode import Episode, run_episode
from biped.sim.torque_pd import TorquePD
from biped.sim.torque_plant import TorquePlant

_PENDULUM = """
<mujoco>
  <option timestep="0.001" gravity="0 0 0"/>
  <worldbody>
    <body name="link">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <geom type="sphere" size="0.05" pos="0 0 -0.5" mass="2"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="hinge_motor" joint="hinge" ctrlrange="-3 3" ctrllimited="true"/>
  </actuator>
</mujoco>
"""


def _plant() -> TorquePlant:
    model = mujoco.MjModel.from_xml_string(_PENDULUM)
    return TorquePlant(model, ("hinge",), ("hinge_motor",), 0.001)


def test_a_torque_beyond_the_limit_is_clipped_and_accelerates_the_inertia() -> None:
    plant = _plant()
    plant.reset([0.0])
    plant.step([10.0])
    assert plant.torque_nm[0] == pytest.approx(3.0)
    inertia = 2.0 * 0.5**2 + 0.4 * 2.0 * 0.05**2  # point mass at 0.5 m plus the sphere's own
    assert plant.data.qvel[0] == pytest.approx(3.0 / inertia * 0.001, rel=1e-6)
    assert plant.command_kind == "torque" and not plant.current_a.any()


def test_the_limit_in_force_is_the_tightest_clamp_and_is_what_mujoco_applies() -> None:
    # The joint's actuator force range (a URDF's effort) clamps below the control range.
    xml = _PENDULUM.replace('type="hinge"', 'type="hinge" actuatorfrcrange="-2 2"')
    model = mujoco.MjModel.from_xml_string(xml)
    plant = TorquePlant(model, ("hinge",), ("hinge_motor",), 0.001)
    np.testing.assert_array_equal(plant.torque_limit_nm, [2.0])
    plant.reset([0.0])
    for command in (10.0, -10.0, 1.5):
        plant.step([command])
        applied = plant.data.qfrc_actuator[plant.dof_index]
        np.testing.assert_array_equal(applied, plant.torque_nm)
        assert plant.torque_nm[0] == pytest.approx(max(-2.0, min(2.0, command)), abs=0)


def test_the_pd_holds_a_step_reference_in_the_episode_loop() -> None:
    plant = _plant()
    n = 2000
    q_ref = np.full((n, 1), 0.1)
    pd = TorquePD([200.0], [10.0], plant.torque_limit_nm, 0.001, q_ref, np.zeros((n, 1)))
    log = run_episode(Episode(plant, pd, n), np.zeros(1))
    assert log.commands[0, 0] == pytest.approx(3.0)  # 200 * 0.1 = 20 N*m, bounded to 3
    assert log.measured[-1, 0] == pytest.approx(0.1, abs=1e-4)
