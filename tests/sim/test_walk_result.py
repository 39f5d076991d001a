"""The one result record, its summary schema, and the one saturation rule of every walk."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.errors import ValidationError
from biped.sim.episode import EpisodeLog
from biped.sim.measures import SaturationRule
from biped.sim.walk_result import LOG_PERIOD_S, SUMMARY_KEYS, WalkResult, schema_summary
from biped.sim.walk_runner import _pitch_rad


def _result(planar: bool, fell: bool = False) -> WalkResult[None]:
    m = 50
    t = np.arange(m) * LOG_PERIOD_S
    zmp = np.full(m, 0.01) if planar else np.full((m, 2), 0.01)
    com = None if planar else np.zeros((m, 3))
    return WalkResult(
        robot="test",
        controller="pd",
        joints=("a", "b"),
        plan=None,
        t=t,
        q_ref=np.zeros((m, 2)),
        q=np.zeros((m, 2)),
        trunk=np.column_stack([np.linspace(0.0, 0.2, m), np.ones(m), np.zeros(m)]),
        zmp_m=zmp,
        zmp_plan_m=np.zeros_like(zmp),
        margin_m=np.full(m, 0.05),
        margin_plan_m=np.full(m, 0.04),
        support_margin_m=np.full(m, 0.03),
        min_planned_margin_m=0.02,  # the plan's, over every sample: not the logged 0.04
        planned_distance_m=0.25,
        bodies_m=np.zeros((m, 1, 3)),
        commands=np.zeros((m, 2)),
        command_unit="v",
        fell=fell,
        fall_time_s=0.3 if fell else None,
        fall_reason="trunk tilted 31.0 deg" if fell else "",
        steps_planned=4,
        steps_completed=1,
        sim_time_s=float(t[-1]),
        wall_s=0.1,
        slip_m=0.001,
        sinking_m=0.0002,
        saturated_pct=np.array([0.0, 2.5]),
        com_m=com,
        com_plan_m=None if com is None else np.full((m, 2), 0.003),
        step_feet=("right", "left", "right", "left"),
        details={"drive": "geared"},
    )


def test_every_walk_has_the_one_summary_schema_then_its_own_entries() -> None:
    planar, spatial = _result(True).summary(), _result(False, fell=True).summary()
    assert list(planar)[: len(SUMMARY_KEYS)] == list(SUMMARY_KEYS)
    assert list(spatial)[: len(SUMMARY_KEYS)] == list(SUMMARY_KEYS)
    assert planar["drive"] == "geared" and len(planar) == len(SUMMARY_KEYS) + 1
    # A planar walk logs no COM; a 3D one's error is the distance to its plan in x-y.
    assert planar["com_max_error_m"] is None and planar["com_rms_error_m"] is None
    assert spatial["com_max_error_m"] == pytest.approx(0.003 * math.sqrt(2.0), rel=1e-12)
    # The planned margin is the plan's over every sample, not the logged samples' minimum.
    assert planar["min_planned_margin_m"] == 0.02
    # The ZMP error: in x for a planar walk, in x-y for a 3D one.
    assert planar["zmp_rms_error_m"] == pytest.approx(0.01, rel=1e-12)
    assert spatial["zmp_rms_error_m"] == pytest.approx(0.01 * math.sqrt(2.0), rel=1e-12)
    assert planar["distance_m"] == pytest.approx(0.2, rel=1e-12)
    # The step under way at a fall: the one after the last finished, and its foot.
    assert (spatial["fall_step"], spatial["fall_foot"]) == (2, "left")
    assert (planar["fall_step"], planar["fall_foot"]) == (None, None)
    assert planar["most_saturated_joint"] == "b"


def test_a_walk_that_measures_less_fills_the_schema_with_none() -> None:
    summary = schema_summary({"robot": "hung", "fell": False, "steps_completed": 3})
    assert list(summary) == list(SUMMARY_KEYS)
    assert summary["robot"] == "hung" and summary["steps_completed"] == 3
    assert summary["zmp_rms_error_m"] is None and summary["com_max_error_m"] is None
    with pytest.raises(ValidationError, match="zmp_error"):
        schema_summary({"zmp_error": 0.0})


def _log(commands: np.ndarray, stopped_at: int | None) -> EpisodeLog:
    zeros = np.zeros_like(commands)
    return EpisodeLog(commands, zeros, zeros, zeros, 0, stopped_at, "", 0.0)


def test_a_torque_drive_is_saturated_within_a_thousandth_of_its_limit() -> None:
    rule = SaturationRule(torque_limit_nm=(10.0, 2.0))
    torque = np.array([[9.9905, 0.0], [-9.98, 1.999], [10.0, -2.0], [0.0, 0.0]])
    asked = rule.saturated(torque, np.zeros_like(torque))
    assert asked.tolist() == [[True, False], [False, True], [True, True], [False, False]]


def test_a_motor_drive_counts_its_voltage_bound_and_current_limit() -> None:
    rule = SaturationRule(bound_v=12.0, current_limit_a=3.0)
    volts = np.array([[11.99, 0.0], [0.0, 0.0]])
    amps = np.array([[0.0, 0.0], [0.0, -2.9971]])
    assert rule.saturated(volts, amps).tolist() == [[True, False], [False, True]]


def test_a_rule_needs_one_bound() -> None:
    with pytest.raises(ValidationError, match="bound_v"):
        SaturationRule()
    with pytest.raises(ValidationError, match="bound_v"):
        SaturationRule(bound_v=12.0, torque_limit_nm=(1.0,))


def test_the_share_counts_only_the_periods_before_a_fall() -> None:
    from biped.sim.torque_plant import TorquePlant

    # A torque plant's commands are its torques: the rule reads them as they are (no state
    # of the plant is read, so an unbuilt one serves).
    plant = object.__new__(TorquePlant)
    rule = SaturationRule(torque_limit_nm=(1.0,))
    commands = np.array([[1.0], [1.0], [0.0], [1.0]])
    # Stopped after three periods: 2 of 3 saturated; the fourth never ran.
    assert rule.percent(plant, _log(commands, 3)).tolist() == pytest.approx([200.0 / 3.0])
    assert rule.percent(plant, _log(commands, None)).tolist() == pytest.approx([75.0])


@pytest.mark.parametrize("pitch_rad", [-1.2, -0.3, 0.0, 0.4, 1.5])
def test_the_trunk_pitch_of_a_free_joint_is_its_rotation_about_y(pitch_rad: float) -> None:
    about_y = np.array([[math.cos(pitch_rad / 2.0), 0.0, math.sin(pitch_rad / 2.0), 0.0]])
    assert _pitch_rad(about_y)[0] == pytest.approx(pitch_rad, abs=1e-12)
    # A yaw of the whole trunk does not change its pitch.
    yaw = 0.7
    q_yaw = np.array([math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)])
    w1, x1, y1, z1 = q_yaw
    w2, x2, y2, z2 = about_y[0]
    both = np.array(
        [
            [
                w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            ]
        ]
    )
    assert _pitch_rad(both)[0] == pytest.approx(pitch_rad, abs=1e-12)
