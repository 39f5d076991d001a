"""What a robot file's walk would need, before anything is simulated (``biped robot check``).

:func:`check_robot_file` plans the walk ``biped walk --robot-file`` would simulate (the
planners of ``biped gait file``, unchanged), then computes the plan's feed-forward joint
torques as the walk computes them (inverse dynamics of the planned motion with the trunk
carried by the planned stance soles: :func:`biped.robots.model_file.plan_torques.
plan_torques_nm`, which the plan of ``biped gait file`` carries) and compares
each joint's peak with its torque limit, its planned angles with its range and its planned
speed with nothing but itself (a model file gives no speed limit that MuJoCo keeps).

A plan that cannot be made (a step the legs cannot reach, an IK sample that fails) is a
:class:`CheckResult` whose ``error`` says so, so that the command prints everything it found.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError
from biped.params import ParameterSet
from biped.robots.model_file.file_robot import FileRobot
from biped.robots.model_file.gait_plan import plan_file_gait

__all__ = ["TORQUE_SHARE", "CheckResult", "JointNeed", "check_robot"]

Array = NDArray[np.float64]

TORQUE_SHARE = 0.8
"""Largest share of a joint's torque limit the plan's feed-forward may take: the rest is the
PD's and the stabilizer's, for what the plan does not foresee."""

RANGE_MARGIN_RAD = math.radians(0.5)
"""Least distance of a planned angle from its joint's limit: the PD's error must not end on a
limit."""


@dataclass(frozen=True)
class JointNeed:
    """What the plan asks of one leg joint.

    Attributes:
        joint: The joint.
        peak_torque_nm: Largest feed-forward torque magnitude of the plan in [N·m].
        limit_nm: The torque limit in force in [N·m].
        standing_torque_nm: The static torque of the first (standing) sample in [N·m].
        q_min_rad: Smallest planned angle [rad].
        q_max_rad: Largest planned angle [rad].
        range_rad: The joint's limits [rad].
        max_speed_rad_s: Largest planned speed [rad/s].
    """

    joint: str
    peak_torque_nm: float
    limit_nm: float
    standing_torque_nm: float
    q_min_rad: float
    q_max_rad: float
    range_rad: tuple[float, float]
    max_speed_rad_s: float

    @property
    def torque_ratio(self) -> float:
        """Peak torque over the limit."""
        return self.peak_torque_nm / self.limit_nm

    @property
    def range_clearance_rad(self) -> float:
        """Least distance of a planned angle from a limit [rad] (< 0: outside)."""
        return min(self.q_min_rad - self.range_rad[0], self.range_rad[1] - self.q_max_rad)

    def shortfalls(self) -> list[str]:
        """What this joint lacks, one phrase each (empty: nothing)."""
        out = []
        if self.torque_ratio > TORQUE_SHARE:
            out.append(
                f"{self.joint}: the plan needs {self.peak_torque_nm:.1f} N*m, "
                f"{100 * self.torque_ratio:.0f} % of its {self.limit_nm:.1f} N*m limit (over "
                f"{100 * TORQUE_SHARE:.0f} % leaves the PD and the stabilizer too little): raise "
                f"[drive.{self.joint}] torque_limit, or plan less: a shorter [walk] step_length, "
                "a longer step_period (a knee: a com_height nearer the straight legs')"
            )
        if self.range_clearance_rad < RANGE_MARGIN_RAD:
            out.append(
                f"{self.joint}: planned {math.degrees(self.q_min_rad):.1f}.."
                f"{math.degrees(self.q_max_rad):.1f} deg, range "
                f"{math.degrees(self.range_rad[0]):.1f}..{math.degrees(self.range_rad[1]):.1f} "
                f"deg (less than {math.degrees(RANGE_MARGIN_RAD):.1f} deg left)"
            )
        return out


@dataclass(frozen=True)
class CheckResult:
    """A robot file checked against its planned walk.

    Attributes:
        robot: The robot's name.
        planar: Whether it walks by the planar method.
        mass_kg: The walk model's mass [kg].
        joints: Each leg joint's needs (empty when the plan failed).
        min_margin_m: The plan's smallest ZMP margin in its support [m] (NaN: no plan).
        reach_ratio: Each leg's largest reach over its reference (NaN: no plan).
        error: Why the walk could not be planned ("" when it was).
        notes: Other findings, one line each.
    """

    robot: str
    planar: bool
    mass_kg: float
    joints: tuple[JointNeed, ...]
    min_margin_m: float
    reach_ratio: tuple[float, float]
    error: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def shortfalls(self) -> list[str]:
        """Everything the walk lacks, one line each (empty: the plan fits the robot)."""
        out = [f"the walk cannot be planned: {self.error}"] if self.error else []
        for need in self.joints:
            out += need.shortfalls()
        if not self.error and self.min_margin_m < 0.005:
            out.append(
                f"the planned ZMP comes within {1e3 * self.min_margin_m:.1f} mm of its support's "
                "edge (less than the verdict's 5 mm): shorten [walk] step_length, or widen the "
                "soles ([feet])"
            )
        return out

    @property
    def worst(self) -> JointNeed | None:
        """The joint nearest its torque limit."""
        return max(self.joints, key=lambda need: need.torque_ratio, default=None)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready mapping of the check."""
        return {
            "robot": self.robot,
            "planar": self.planar,
            "mass_kg": self.mass_kg,
            "planned": not self.error,
            "error": self.error,
            "min_planned_margin_m": self.min_margin_m,
            "reach_ratio": list(self.reach_ratio),
            "joints": {
                need.joint: {
                    "peak_torque_nm": need.peak_torque_nm,
                    "limit_nm": need.limit_nm,
                    "torque_ratio": need.torque_ratio,
                    "standing_torque_nm": need.standing_torque_nm,
                    "min_deg": math.degrees(need.q_min_rad),
                    "max_deg": math.degrees(need.q_max_rad),
                    "range_deg": [math.degrees(v) for v in need.range_rad],
                    "max_speed_deg_s": math.degrees(need.max_speed_rad_s),
                }
                for need in self.joints
            },
            "shortfalls": self.shortfalls,
            "notes": list(self.notes),
        }


def _limits_nm(model: mujoco.MjModel, joints: tuple[str, ...]) -> Array:
    """Each joint's torque limit in force: its actuator force range (the loader sets it)."""
    return np.array([float(model.jnt_actfrcrange[model.joint(j).id, 1]) for j in joints])


def _ankle_pitch(model: mujoco.MjModel, leg: tuple[str, ...]) -> str | None:
    """The lowest joint of a leg whose axis is the trunk's y at the reference pose."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    pitches = [j for j in leg if abs(data.xaxis[model.joint(j).id][1]) > math.cos(0.26)]
    return pitches[-1] if pitches else None


def check_robot(
    robot: FileRobot, params: ParameterSet, given: Mapping[str, object] | None = None
) -> CheckResult:
    """Plan a robot file's walk and compare what it needs with what the robot has.

    Args:
        robot: The robot (:func:`biped.robots.registry.load_file`).
        params: Its parameters.
        given: The walk's options (``steps``, ``step_length_m``, ...), as ``biped gait file``
            takes them; None: the file's.
    """
    model = robot.model(params=params)
    compiled = mujoco.MjModel.from_xml_string(model.xml)
    mass = float(compiled.body_subtreemass[0])
    limits = _limits_nm(compiled, robot.joints)
    ranges = np.array([compiled.jnt_range[compiled.joint(j).id] for j in robot.joints])
    notes = []
    pitch = _ankle_pitch(compiled, robot.description.legs[0])
    if pitch is not None:
        limit = float(limits[robot.joints.index(pitch)])
        notes.append(
            f"the ankle {pitch} moves the centre of pressure at most "
            f"{1e3 * limit / (mass * 9.81):.0f} mm from the ankle with the whole {mass:.1f} kg "
            f"on one foot ({limit:.1f} N*m)"
        )
    try:
        planned = plan_file_gait(robot, params, dict(given or {}))
    except BipedError as error:
        return CheckResult(
            robot.name,
            robot.planar,
            mass,
            (),
            math.nan,
            (math.nan, math.nan),
            str(error),
            tuple(notes),
        )
    joints, torques = planned.joints, planned.torques_nm
    needs = tuple(
        JointNeed(
            joint=name,
            peak_torque_nm=planned.torques[j].peak_nm,
            limit_nm=planned.torques[j].limit_nm,
            standing_torque_nm=float(torques[0, j]),
            q_min_rad=float(joints.q[:, j].min()),
            q_max_rad=float(joints.q[:, j].max()),
            range_rad=(float(ranges[j, 0]), float(ranges[j, 1])),
            max_speed_rad_s=float(np.abs(joints.dq[:, j]).max()),
        )
        for j, name in enumerate(robot.joints)
    )
    return CheckResult(
        robot.name,
        robot.planar,
        mass,
        needs,
        float(planned.margin_m.min()),
        planned.reach_ratio,
        "",
        tuple(notes),
    )


def check_robot_file(path: Path, given: Mapping[str, object] | None = None) -> CheckResult:
    """:func:`check_robot` of a robot file, loaded.

    Args:
        path: The robot file.
        given: The walk's options; None: the file's.

    Raises:
        ValidationError: The file is wrong (its field named).
    """
    robot = FileRobot.from_file(path)
    return check_robot(robot, robot.parameters(), given)
