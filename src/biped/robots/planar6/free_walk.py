"""planar6 walking free in the sagittal plane in MuJoCo, its hip chosen for ZMP margin.

The trunk has the three planar joints of :func:`biped.sim.mjcf.planar6_mjcf` with
``free=True`` (slide x, slide z, hinge about +y): nothing holds it up but the feet. The gait
is Table 4.1's (seed 000) with x_sd, x_ed either the thesis' 0.45 / 0.45 or chosen by
:func:`biped.robots.planar6.hip_choice.choose_hip_ratios` for the largest smallest ZMP margin
(Huang et al., reference [1] of seed 000), planned at the physics rate.

Control, at 1 kHz without delay (an idealised controller, not the 100 Hz serial link of the
hung experiment): the computed-torque feed-forward of the planned motion plus a voltage PD
per joint (``planar6.toml`` [free_control]), bounded by the bridges' supply, the
current held to the bridges' limit. The feed-forward is the free model's inverse dynamics on
the planned motion with the trunk's three components carried by the planned stance feet
(:func:`biped.sim.free_support.joint_torques_on_stance`; in double support the load is split
by where the planned ZMP lies between the ankles).

Drive: ``"thesis"`` uses the gear-motors and 12 V / 3 A bridges of seed 000 ([hip_motor],
[knee_ankle_motor], [h_bridge]); ``"geared"`` puts the same motors behind the stronger
gearhead and bridge of [free_drive], because the thesis' drive cannot carry the robot
(seed 000, chapter 7; measured here, docs/physics.md).

Measured: the centre of pressure of the floor's forces on the soles (the measured ZMP)
against the planned ZMP (:func:`biped.robots.planar6.hip_choice.planned_zmp`), its margin in the
planned support interval, joint tracking error, steps completed, distance walked, each by the
shared monitors and measures (:mod:`biped.sim.monitors`, :mod:`biped.sim.measures`). A fall
(:class:`biped.sim.monitors.FallDetector`: the hip ``[fall] pelvis_drop`` below its planned
height, the trunk tilted beyond ``[fall] trunk_tilt``, or anything but a sole on the floor)
ends the run with its time and reason.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco

from biped.actuation.drive import HBridge
from biped.actuation.motor import GearMotor
from biped.errors import ValidationError
from biped.gait.planar_hip import HipChoice
from biped.params import ParameterSet
from biped.robots.planar6 import JOINTS, Planar6Params
from biped.robots.planar6.free_feedforward import feedforward_torques
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.hip_choice import planned_zmp
from biped.robots.planar6.model import planar6_mjcf, planar6_motors, planar6_names
from biped.robots.planar6.params import shipped_parameters
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.sim.episode_control import FeedForward, VoltageTracker
from biped.sim.measures import SaturationRule
from biped.sim.mjcf import FLOOR_GEOM
from biped.sim.mujoco_control import VoltagePID, feedforward_voltage
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.walk_result import LOG_PERIOD_S, WalkResult
from biped.sim.walk_runner import FreeMounting, check_planned_margin, walk_free
from biped.walk.planar import PlanarPlan

__all__ = [
    "CONTROLLER",
    "DRIVES",
    "LOG_PERIOD_S",
    "Planar6FreePlan",
    "Planar6FreeResult",
    "free_motors",
    "run_planar6_free",
]

CONTROLLER = "computed_torque"
"""The free planar6's controller: computed-torque feed-forward plus a voltage PD."""


@dataclass(frozen=True)
class Planar6FreePlan(PlanarPlan):
    """A free planar6 walk's plan: the planar method's one plan record
    (:class:`~biped.walk.planar.PlanarPlan`: pattern, joints, ZMP and support at every
    sample) with planar6's whole planned walk.

    Attributes:
        walk: The planned walk (pattern, joint trajectories with their accelerations, the
            summary of ``biped gait planar6``).
    """

    walk: Planar6Walk


Planar6FreeResult = WalkResult[Planar6FreePlan]
"""A free planar6 walk's result: the one result record, its plan planar6's."""

DRIVES: tuple[str, ...] = ("geared", "thesis")
"""Drives of the free planar6; the first is the default."""


def free_motors(drive: str, params: ParameterSet | None = None) -> tuple[GearMotor, ...]:
    """Gear-motors of the free planar6, order :data:`biped.robots.planar6.JOINTS`.

    Args:
        drive: One of :data:`DRIVES` (module notes).
        params: planar6's parameters; the shipped ones when None.

    Raises:
        ValidationError: An unknown drive.
    """
    if drive not in DRIVES:
        raise ValidationError("drive", drive, f"one of {list(DRIVES)}")
    params = params or shipped_parameters()
    motors = planar6_motors(params)
    if drive == "thesis":
        return motors
    section = params.section("free_drive")
    ratio, efficiency = section["gear_ratio"].value, section["gear_efficiency"].value
    return tuple(
        GearMotor(m.motor, replace(m.gear, ratio=ratio, efficiency=efficiency), f"{m.name}_free")
        for m in motors
    )


def run_planar6_free(
    gait: Planar6GaitParams,
    drive: str = "geared",
    current_limit_a: float | None = None,
    progress: Callable[[float], None] | None = None,
    min_planned_margin_m: float | None = None,
    params: ParameterSet | None = None,
    hip: HipChoice | None = None,
) -> Planar6FreeResult:
    """Walk planar6 free in the sagittal plane in MuJoCo.

    Args:
        gait: Gait parameters (its ``rate_hz`` is replaced by the physics rate).
        drive: One of :data:`DRIVES`.
        current_limit_a: Override of the bridges' current limit in [A] (the drive's own:
            3 A of seed 000 for ``"thesis"``, [free_drive] for ``"geared"``).
        progress: Called now and then with the fraction of the walk simulated.
        min_planned_margin_m: Refuse, before simulating, a plan whose ZMP comes closer than
            this to the end of its planned support in [m] (no check when None).
        params: planar6's parameters (geometry, motors, drive, gains, physics, fall); the
            shipped ones when None.
        hip: The hip search that chose the gait's x_sd, x_ed, kept in the plan record
            (:func:`biped.robots.planar6.hip_choice.choose_hip_ratios`; None when the gait
            came with its own).

    Returns:
        The log and figures of merit; a fall is reported in it, never raised.

    Raises:
        ValidationError: An unknown drive, or a gait the legs cannot follow.
        JointLimitError: The plan leaves a joint's range.
        InfeasiblePlanError: The plan's ZMP leaves its support (``min_planned_margin_m``).
    """
    physics = params or shipped_parameters()
    robot = Planar6Params.from_parameters(physics)
    motors = free_motors(drive, physics)
    dt_s = physics.timestep_s
    start = time.perf_counter()
    walk = plan_walk(robot, gait.with_options(rate_hz=1.0 / dt_s))
    xml = planar6_mjcf(physics, free=True, motors=motors)
    model = mujoco.MjModel.from_xml_string(xml)
    bridge = HBridge.from_section(physics.section("h_bridge"))
    if drive == "geared":
        section = physics.section("free_drive")
        bridge = replace(
            bridge,
            supply_voltage_v=section["supply_voltage"].value,
            current_limit_a=section["current_limit"].value,
        )
    if current_limit_a is not None:
        bridge = replace(bridge, current_limit_a=current_limit_a)
    plant = MujocoPlant(model, JOINTS, motors, dt_s, "voltage", bridge)
    planned = planned_zmp(walk, model)
    joints = walk.joints
    record = Planar6FreePlan(
        gait=walk.pattern.gait,
        feet=robot,
        pattern=walk.pattern,
        q=joints.q,
        dq=joints.dq,
        zmp=planned,
        hip=hip,
        trunk_height_m=walk.pattern.pose.hip_xz[:, 1],
        distance_m=walk.summary.distance_m,
        plan_wall_s=time.perf_counter() - start,
        walk=walk,
    )
    plan = record.planned_walk()
    check_planned_margin("planar6", plan, min_planned_margin_m)
    torques = feedforward_torques(walk, model, planned, plant.dof_index)
    v_ff = feedforward_voltage(motors, torques, joints.dq)
    gains = physics.section("free_control")
    bound = bridge.supply_voltage_v
    pid = VoltagePID(gains["kp"].value, gains["kd"].value, 0.0, dt_s, bound, len(JOINTS))
    names = planar6_names(free=True)
    base = [int(model.jnt_qposadr[model.joint(j).id]) for j in names.base_joints]
    fall = physics.section("fall")
    mounting = FreeMounting.on_floor(
        names.trunk, names.feet, names.soles, FLOOR_GEOM, fall, (base[0], base[2])
    )
    tracker = FeedForward(VoltageTracker(pid, joints.q, joints.dq), v_ff)
    gait_used = walk.pattern.gait
    details = {
        "hung": False,
        "drive": drive,
        "x_sd_ratio": gait_used.x_sd_ratio,
        "x_ed_ratio": gait_used.x_ed_ratio,
        "x_sd_m": gait_used.x_sd_ratio * gait_used.step_length_m,
        "x_ed_m": gait_used.x_ed_ratio * gait_used.step_length_m,
    }
    return walk_free(
        "planar6",
        CONTROLLER,
        JOINTS,
        record,
        plan,
        plant,
        tracker,
        mounting,
        SaturationRule.of_plant(plant, bound),
        xml,
        progress,
        details,
    )
