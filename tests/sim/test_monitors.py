"""The episode's contact and body monitors against direct readings of MuJoCo's state.

A rigid plate with two box soles and a knob is dropped tilted onto the floor, so that it
lands on corners and edges, rocks and settles: every sample is read by the monitors and by
:class:`biped.sim.free_support.ContactReader` (or numpy on ``data``), for both cone types.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from biped.sim.free_support import ContactReader  # noqa: E402
from biped.sim.monitors import BodyLog, SoleContactLog, SoleLoadLog  # noqa: E402

STEPS = 600
EXACT = {"rtol": 0.0, "atol": 0.0}

_MJCF = """
<mujoco>
  <option timestep="0.001" cone="{cone}" impratio="10"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="plate" pos="0 0 0.06" euler="8 5 0">
      <freejoint/>
      <geom name="left" type="box" size="0.05 0.03 0.005" pos="0 0.05 0" mass="1"/>
      <geom name="right" type="box" size="0.05 0.03 0.005" pos="0 -0.05 0" mass="1"/>
      <geom name="knob" type="sphere" size="0.008" pos="0.09 0 0.004" mass="0.1"/>
      <body name="mast" pos="0 0 0.05">
        <geom type="capsule" size="0.005" fromto="0 0 0 0 0 0.1" mass="0.2"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def _model(cone: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(_MJCF.format(cone=cone))


@pytest.mark.parametrize("cone", ["elliptic", "pyramidal"])
@pytest.mark.parametrize("along_x", [False, True])
def test_sole_contact_log_is_the_contact_reader_at_every_sample(cone: str, along_x: bool) -> None:
    model = _model(cone)
    data = mujoco.MjData(model)
    log = SoleContactLog(model, ("left", "right"), "floor", STEPS, along_x)
    geoms = mujoco.mjtObj.mjOBJ_GEOM
    soles = tuple(mujoco.mj_name2id(model, geoms, n) for n in ("left", "right"))
    reader = ContactReader(model, soles, mujoco.mj_name2id(model, geoms, "floor"))
    deepest, loaded, other = 0.0, 0, False
    for row in range(STEPS):
        mujoco.mj_step(model, data)
        assert log.observe(row, row, data) == ""
        expected = reader.read(data, along_x)
        np.testing.assert_allclose(log.cop_m[row], expected.cop, **EXACT)
        np.testing.assert_allclose(log.support_margin_m[row], expected.support_margin_m, **EXACT)
        assert log.other == expected.other
        deepest = max(deepest, expected.depth_m)
        loaded += math.isfinite(expected.support_margin_m)
        other |= expected.other
    assert log.deepest_m == deepest
    assert loaded > STEPS // 2 and other  # it landed, and the knob touched the floor


@pytest.mark.parametrize("cone", ["elliptic", "pyramidal"])
def test_sole_load_log_sums_the_normal_forces_on_each_sole(cone: str) -> None:
    model = _model(cone)
    data = mujoco.MjData(model)
    log = SoleLoadLog(model, ("left", "right"), STEPS)
    geoms = mujoco.mjtObj.mjOBJ_GEOM
    soles = [mujoco.mj_name2id(model, geoms, n) for n in ("left", "right")]
    reader = ContactReader(model, tuple(soles), -1)
    for row in range(STEPS):
        mujoco.mj_step(model, data)
        log.observe(row, row, data)
        expected = np.zeros(2)
        if data.ncon:
            normal = reader.normal_forces(data)
            for i in range(data.ncon):
                for j, sole in enumerate(soles):
                    if sole in data.contact.geom[i]:
                        expected[j] += normal[i]
        np.testing.assert_allclose(log.load_n[row], expected, **EXACT)
    weight_n = float(np.sum(model.body_mass) * -model.opt.gravity[2])
    assert log.load_n[-1].sum() == pytest.approx(weight_n, rel=0.05)  # at rest on its soles


def test_body_log_copies_positions_coordinates_and_the_centre_of_mass() -> None:
    model = _model("elliptic")
    data = mujoco.MjData(model)
    log = BodyLog(model, 3, ("mast", "plate"), qpos=(2, 6), com_of="plate")
    plain = BodyLog(model, 3)
    for row in range(3):
        for _ in range(50):
            mujoco.mj_step(model, data)
        log.observe(row, row, data)
        plain.observe(row, row, data)
        np.testing.assert_array_equal(log.all_m[row], data.xpos)
        np.testing.assert_array_equal(log.chosen_m[row], data.xpos[[2, 1]])
        np.testing.assert_array_equal(log.qpos[row], data.qpos[[2, 6]])
        np.testing.assert_array_equal(log.com_m[row], data.subtree_com[1])
    assert np.isnan(plain.com_m).all() and plain.chosen_m.shape == (3, 0, 3)
