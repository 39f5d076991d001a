"""The walk's verdict: the contact-polygon margin, the edge time, and fell/stable/tracked."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.typing import NDArray

from biped.robots.planar6.params import shipped_parameters as planar6_parameters
from biped.sim.free_support import sole_contacts, support_margin_m
from biped.sim.walk_result import LOG_PERIOD_S, SETTLE_S, WalkResult
from biped.sim.walk_verdict import (
    Check,
    VerdictLimits,
    WalkVerdict,
    free_walk_verdict,
    hung_verdict,
)

Array = NDArray[np.float64]

SQUARE = np.array([[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]])


def test_margin_in_a_rectangle_is_the_distance_to_the_nearest_side() -> None:
    # Inside: the nearer of the four sides; outside: minus the distance to the rectangle.
    assert support_margin_m(SQUARE, np.array([0.1, 0.05])) == pytest.approx(0.05, abs=1e-15)
    assert support_margin_m(SQUARE, np.array([0.03, 0.05])) == pytest.approx(0.03, abs=1e-15)
    assert support_margin_m(SQUARE, np.array([0.25, 0.05])) == pytest.approx(-0.05, abs=1e-15)
    assert support_margin_m(SQUARE, np.array([0.23, 0.14])) == pytest.approx(-0.05, abs=1e-15)


def test_margin_ignores_the_order_of_the_contact_points_and_points_inside() -> None:
    shuffled = np.vstack([SQUARE[[2, 0, 3, 1]], [[0.1, 0.05], [0.05, 0.02]]])
    assert support_margin_m(shuffled, np.array([0.15, 0.07])) == pytest.approx(0.03, abs=1e-15)


def test_a_foot_on_one_edge_has_no_margin() -> None:
    # Collinear contacts (a sole on its edge): zero on the edge, negative off it.
    edge = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]])
    assert support_margin_m(edge, np.array([0.05, 0.0])) == pytest.approx(0.0, abs=1e-15)
    assert support_margin_m(edge, np.array([0.05, 0.02])) == pytest.approx(-0.02, abs=1e-15)
    assert support_margin_m(edge[:2], np.array([0.13, 0.04])) == pytest.approx(-0.05, abs=1e-15)
    point = np.array([[0.1, 0.1]])
    assert support_margin_m(point, np.array([0.13, 0.14])) == pytest.approx(-0.05, abs=1e-15)


def test_margin_along_x_is_the_distance_to_the_nearer_end() -> None:
    # y does not count for a robot that cannot fall sideways.
    points = np.array([[0.0, -0.04], [0.0, 0.04], [0.23, 0.04]])
    assert support_margin_m(points, np.array([0.2, 0.3]), along_x=True) == pytest.approx(0.03)
    assert support_margin_m(points, np.array([-0.01, 0.0]), along_x=True) == pytest.approx(-0.01)


_BOX = """
<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="foot" pos="0 0 {height}" euler="{roll} 0 0">
      <freejoint/>
      <geom name="sole" type="box" size="0.12 0.09 0.02" mass="2"/>
    </body>
  </worldbody>
</mujoco>
"""


def _settled_contacts(roll_deg: float) -> tuple[float, Array]:
    # The box's lowest points 0.1 mm into the floor: the contacts push back at once.
    mujoco = pytest.importorskip("mujoco")
    roll = math.radians(roll_deg)
    height = 0.09 * math.sin(roll) + 0.02 * math.cos(roll) - 1e-4
    model = mujoco.MjModel.from_xml_string(_BOX.format(roll=roll_deg, height=height))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    floor, sole = model.geom("floor").id, model.geom("sole").id
    contacts = sole_contacts(model, data, (sole,), floor)
    return contacts.support_margin_m, contacts.cop


def test_a_flat_box_on_the_floor_has_half_its_width_of_margin() -> None:
    # A 0.24 x 0.18 m sole flat on the floor: four corner contacts, the CoP at its centre,
    # 0.09 m from the nearer (long) sides.
    margin, cop = _settled_contacts(0.0)
    assert cop == pytest.approx([0.0, 0.0], abs=1e-9)
    assert margin == pytest.approx(0.09, abs=1e-9)


def test_a_box_rolled_onto_its_edge_has_none() -> None:
    # Rolled 10 deg about x, it touches along one long edge only: the polygon has no area.
    margin, _ = _settled_contacts(10.0)
    assert margin == pytest.approx(0.0, abs=1e-9)


def _log(
    support: Array, slip_m: float = 0.0, error_deg: float = 1.0, zmp_m: float = 0.0
) -> WalkResult[None]:
    """A free walk's log made up for the test: its measured ZMP ``zmp_m`` off the plan's."""
    n = support.shape[0]
    t = np.arange(n) * LOG_PERIOD_S
    q_ref = np.zeros((n, 2))
    q = q_ref.copy()
    q[n // 2, 1] = math.radians(error_deg)
    return WalkResult(
        robot="test",
        controller="pd",
        joints=("a", "b"),
        plan=None,
        t=t,
        q_ref=q_ref,
        q=q,
        trunk=np.zeros((n, 3)),
        zmp_m=np.full(n, zmp_m),
        zmp_plan_m=np.zeros(n),
        margin_m=support,
        margin_plan_m=support,
        support_margin_m=support,
        min_planned_margin_m=float(np.nanmin(support)),
        planned_distance_m=0.0,
        bodies_m=np.zeros((n, 1, 3)),
        commands=np.zeros((n, 2)),
        command_unit="v",
        fell=False,
        fall_time_s=None,
        fall_reason="",
        steps_planned=2,
        steps_completed=2,
        sim_time_s=float(t[-1]),
        wall_s=1.0,
        slip_m=slip_m,
        sinking_m=0.0,
        saturated_pct=np.zeros(2),
    )


LIMITS = VerdictLimits(
    support_margin_m=0.005,
    edge_time_s=0.05,
    foot_slip_m=0.02,
    zmp_rms_m=0.04,
    joint_error_rad=math.radians(10.0),
    hung_steady_error_rad=math.radians(10.0),
)


def test_edge_time_is_the_longest_stretch_near_the_edge_after_settling() -> None:
    support = np.full(100, 0.05)
    settle = round(SETTLE_S / LOG_PERIOD_S)
    support[: settle - 1] = 0.0  # before the contacts built up: not counted
    support[20:23] = 0.004  # 3 samples within 5 mm
    support[40:47] = -0.01  # 7 samples outside
    support[60] = np.nan  # in the air breaks nothing and counts nothing
    log = _log(support)
    assert log.longest_edge_time_s(0.005) == pytest.approx(7 * LOG_PERIOD_S, abs=1e-12)
    assert log.longest_edge_time_s(0.0041) == pytest.approx(7 * LOG_PERIOD_S, abs=1e-12)
    assert log.longest_edge_time_s(-0.02) == 0.0
    assert log.min_support_margin_m == pytest.approx(-0.01)


def test_a_walk_on_its_edge_for_longer_than_the_limit_is_unstable() -> None:
    support = np.full(100, 0.05)
    support[30:35] = 0.001  # 50 ms: at the limit, still stable
    assert free_walk_verdict(_log(support), LIMITS).status == "ok"
    support[30:36] = 0.001  # 60 ms
    verdict = free_walk_verdict(_log(support), LIMITS)
    assert verdict.status == "unstable" and verdict.stable is False and verdict.tracked
    assert [c.name for c in verdict.failed()] == ["longest_edge_time_s"]
    assert verdict.failed()[0].value == pytest.approx(0.06, abs=1e-12)


def test_slip_makes_a_walk_unstable_and_plan_errors_make_it_off_plan() -> None:
    support = np.full(50, 0.05)
    assert free_walk_verdict(_log(support, slip_m=0.0201), LIMITS).status == "unstable"
    assert free_walk_verdict(_log(support, slip_m=0.0199), LIMITS).status == "ok"
    off = free_walk_verdict(_log(support, zmp_m=0.041), LIMITS)
    assert off.status == "off_plan" and off.stable is True and off.tracked is False
    assert free_walk_verdict(_log(support, error_deg=10.5), LIMITS).status == "off_plan"
    assert free_walk_verdict(_log(support, error_deg=9.5), LIMITS).status == "ok"


def test_a_fall_outranks_every_other_answer() -> None:
    checks = (Check("x", "stable", 0.0, 1.0, True), Check("y", "tracked", 2.0, 1.0, False))
    assert WalkVerdict(True, checks).status == "fell"
    assert WalkVerdict(False, checks).status == "unstable"
    assert WalkVerdict(False, checks[1:]).status == "off_plan"
    assert WalkVerdict(False, checks[1:], applies_stable=False).stable is None


def test_nan_never_passes_and_limits_are_inclusive() -> None:
    assert not Check("x", "stable", math.nan, 0.0, True).passed
    assert not Check("x", "stable", math.nan, 0.0, False).passed
    assert Check("x", "stable", 1.0, 1.0, True).passed
    assert Check("x", "stable", 1.0, 1.0, False).passed
    assert Check("x", "tracked", 1.5, 1.0, False).describe() == "x 1.5 > 1"


def test_hung_walks_answer_only_tracking() -> None:
    assert hung_verdict(9.9, LIMITS).status == "ok"
    verdict = hung_verdict(10.1, LIMITS)
    assert verdict.status == "off_plan" and verdict.stable is None
    assert verdict.summary()["checks"] == {
        "max_steady_state_error_deg": {
            "question": "tracked",
            "value": 10.1,
            "limit": pytest.approx(10.0, abs=1e-12),
            "bound": "max",
            "passed": False,
        }
    }


def test_shipped_limits_are_read_in_si() -> None:
    limits = VerdictLimits.from_section(planar6_parameters().section("verdict"))
    assert limits == VerdictLimits(
        support_margin_m=pytest.approx(0.005, abs=1e-15),  # type: ignore[arg-type]
        edge_time_s=pytest.approx(0.05, abs=1e-15),  # type: ignore[arg-type]
        foot_slip_m=pytest.approx(0.02, abs=1e-15),  # type: ignore[arg-type]
        zmp_rms_m=pytest.approx(0.04, abs=1e-15),  # type: ignore[arg-type]
        joint_error_rad=pytest.approx(math.radians(10.0), abs=1e-15),  # type: ignore[arg-type]
        hung_steady_error_rad=pytest.approx(math.radians(10.0), abs=1e-15),  # type: ignore[arg-type]
    )
