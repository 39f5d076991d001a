"""The episode loop's observer: called at the times it asks for, and costing no arithmetic."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from biped.sim.episode import Episode, Observer, observing, run_episode
from biped.sim.torque_pd import TorquePD
from biped.sim.torque_plant import TorquePlant

_PENDULUM = """
<mujoco>
  <option timestep="0.0005" gravity="0 0 0"/>
  <worldbody>
    <body name="link">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.02" mass="0"/>
      <geom type="sphere" size="0.05" pos="0 0 -0.5" mass="2"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="hinge_motor" joint="hinge" ctrlrange="-3 3" ctrllimited="true"/>
  </actuator>
</mujoco>
"""

DT_S = 0.001  # control period [s]
N = 100  # control periods


class _Stop:
    """A monitor that stops the episode at a given period."""

    def __init__(self, at: int) -> None:
        self.at = at

    def observe(self, row: int, k: int, data: mujoco.MjData) -> str:
        return "stop" if k >= self.at else ""


def _episode(*monitors: _Stop) -> Episode:
    model = mujoco.MjModel.from_xml_string(_PENDULUM)
    plant = TorquePlant(model, ("hinge",), ("hinge_motor",), DT_S)
    q_ref = np.full((N, 1), 0.2)
    pd = TorquePD([50.0], [2.0], plant.torque_limit_nm, DT_S, q_ref, np.zeros((N, 1)))
    return Episode(plant, pd, N, 1, monitors)


class _Seen:
    """Records each call: the time given, the state's own time and joint angle."""

    def __init__(self) -> None:
        self.t_s: list[float] = []
        self.data_time_s: list[float] = []
        self.qpos: list[float] = []
        self.models: set[int] = set()

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData, t_s: float) -> None:
        self.t_s.append(t_s)
        self.data_time_s.append(float(data.time))
        self.qpos.append(float(data.qpos[0]))
        self.models.add(id(model))


def test_the_observer_sees_every_period_s_and_the_end_with_the_state_of_that_time() -> None:
    seen = _Seen()
    log = run_episode(_episode(), np.zeros(1), observer=Observer(seen, 0.0075))
    # 7.5 ms at 1 ms periods rounds to 8 periods: k = 0, 8, ..., 96, then the end (100).
    expected = [k * DT_S for k in range(0, N, 8)] + [N * DT_S]
    np.testing.assert_allclose(seen.t_s, expected, rtol=0.0, atol=1e-12)
    # Each call sees the state at the start of the period it names (the end at the last).
    np.testing.assert_allclose(seen.data_time_s, expected, rtol=0.0, atol=1e-9)
    assert seen.qpos[0] == 0.0 < seen.qpos[1] < seen.qpos[-1]  # moving towards 0.2 rad
    assert len(seen.models) == 1 and log.stopped_at is None


def test_an_observer_sees_the_stop_and_the_walk_is_the_same_as_without_one() -> None:
    bare = run_episode(_episode(_Stop(42)), np.zeros(1))
    seen = _Seen()
    watched = run_episode(_episode(_Stop(42)), np.zeros(1), observer=Observer(seen, 0.01))
    assert seen.t_s[-1] == pytest.approx(42 * DT_S, abs=1e-12)  # the last call: the stop
    assert seen.t_s[:-1] == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04], abs=1e-12)
    assert watched.stopped_at == bare.stopped_at == 42
    np.testing.assert_array_equal(watched.commands, bare.commands)
    np.testing.assert_array_equal(watched.measured, bare.measured)


def test_observing_reaches_every_episode_run_inside_it_and_only_those() -> None:
    seen = _Seen()
    with observing(Observer(seen, 0.05)):
        run_episode(_episode(), np.zeros(1))
        run_episode(_episode(), np.zeros(1))
    run_episode(_episode(), np.zeros(1))  # outside: not seen
    assert seen.t_s == pytest.approx([0.0, 0.05, 0.1] * 2, abs=1e-12)
    assert len(seen.models) == 2  # each episode its own model


def test_an_observer_raising_stops_the_episode_there() -> None:
    def closed(model: mujoco.MjModel, data: mujoco.MjData, t_s: float) -> None:
        if t_s > 0.02:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_episode(_episode(), np.zeros(1), observer=Observer(closed, 0.01))


@pytest.mark.parametrize("period_s", [0.0, -1.0, float("nan"), float("inf")])
def test_an_observer_period_must_be_positive_and_finite(period_s: float) -> None:
    with pytest.raises(ValueError, match="period"):
        Observer(lambda model, data, t: None, period_s)
