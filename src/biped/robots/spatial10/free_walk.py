"""spatial10 walking free on flat ground in MuJoCo: the whole chain of seed 001 in the loop.

ZMP-preview COM pattern + swing trajectory + solid-geometry IK
(:func:`biped.robots.spatial10.gait.plan_walk`) give the joint references; joint controllers at
1 kHz (the gait's T) drive the ten geared motors (:mod:`biped.sim.mjcf`) of a robot whose
pelvis is free. Nothing steers the pelvis: it goes where the legs and the contacts take it.

Controllers (:data:`CONTROLLERS`), each a voltage PID (``spatial10.toml`` [control])
bounded by the rated 24 V plus a feed-forward (:mod:`biped.sim.mujoco_control`):

- ``pd``: no feed-forward;
- ``pd_ff``: gravity and friction feed-forward, the static torques of the planned posture;
- ``computed_torque``: the inverse dynamics of the planned motion (default).

Floating base: the feed-forward torques are those the joints must add once the floor, through
the planned stance feet, carries the pelvis (:mod:`biped.robots.spatial10.feedforward`).

Gaits: Table 4.1's and a brisk one (:mod:`biped.robots.spatial10.gaits`).

The runner (:func:`biped.sim.walk_runner.walk_free`) logs and measures the walk, every
:data:`LOG_PERIOD_S`, into the one result record (:class:`biped.sim.walk_result.WalkResult`).

A fall (:class:`biped.sim.monitors.FallDetector`: the pelvis ``[fall] pelvis_drop`` below its
planned height, the trunk tilted beyond ``trunk_tilt``, or anything but a sole touching the
floor) stops the run: the result says when and which joint was most saturated, and counts
only the steps finished before it.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from biped.errors import ValidationError
from biped.params import ParameterSet
from biped.robots.spatial10 import JOINTS, Spatial10Params
from biped.robots.spatial10.feedforward import feedforward_torques, planned_stance
from biped.robots.spatial10.gait import Spatial10GaitParams, Spatial10Walk, plan_walk
from biped.robots.spatial10.gaits import brisk_gait, table_4_1_gait
from biped.robots.spatial10.mass_model import Spatial10MassModel
from biped.robots.spatial10.model import spatial10_mjcf, spatial10_motors, spatial10_names
from biped.robots.spatial10.params import shipped_parameters
from biped.sim.episode_control import FeedForward, VoltageTracker
from biped.sim.measures import SaturationRule
from biped.sim.mjcf import FLOOR_GEOM
from biped.sim.mujoco_control import VoltagePID, feedforward_voltage
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.walk_result import LOG_PERIOD_S, SETTLE_S, WalkResult
from biped.sim.walk_runner import (
    FreeMounting,
    PlannedWalk,
    check_planned_margin,
    walk_free,
    zmp_steps,
)

__all__ = [
    "CONTROLLERS",
    "LOG_PERIOD_S",
    "SETTLE_S",
    "FreeWalkResult",
    "Spatial10Walk",
    "brisk_gait",
    "run_free_walk",
    "table_4_1_gait",
]

CONTROLLERS: tuple[str, ...] = ("computed_torque", "pd_ff", "pd")
"""spatial10 joint controllers; the first is the default."""

FreeWalkResult = WalkResult[Spatial10Walk]
"""A free spatial10 walk's result: the one result record, its plan spatial10's."""


def run_free_walk(
    gait: Spatial10GaitParams | None = None,
    controller: str = "computed_torque",
    progress: Callable[[float], None] | None = None,
    zmp_passes: int = 0,
    min_planned_margin_m: float | None = None,
    params: ParameterSet | None = None,
) -> FreeWalkResult:
    """Walk spatial10 free on flat ground in MuJoCo.

    Args:
        gait: Gait parameters; Table 4.1's walk of seed 001 section 4.3 when None.
        controller: One of :data:`CONTROLLERS`.
        progress: Called now and then with the fraction of the walk simulated.
        zmp_passes: Second-stage preview passes that correct the COM pattern for the
            model's leg masses (:class:`biped.robots.spatial10.mass_model.Spatial10MassModel`);
            0 walks the thesis' plan, which takes the legs as massless.
        min_planned_margin_m: Refuse, before simulating, a plan whose ZMP comes closer than
            this to the edge of its planned support polygon in [m] (no check when None).
        params: spatial10's parameters (geometry, masses, motors, drive, gains, physics,
            fall); the shipped ones when None.

    Returns:
        The log and figures of merit; a fall is reported in it, never raised.

    Raises:
        ValidationError: An unknown controller, or a gait whose period is not the physics
            timestep.
        UnreachableError: The plan asks a leg for more than it reaches.
        JointLimitError: The plan leaves a joint's range.
        InfeasiblePlanError: The plan's ZMP leaves its support (``min_planned_margin_m``).
    """
    if controller not in CONTROLLERS:
        raise ValidationError("controller", controller, f"one of {list(CONTROLLERS)}")
    physics = params or shipped_parameters()
    gait = gait or table_4_1_gait(params=physics)
    robot = Spatial10Params.from_parameters(physics)
    if abs(gait.dt_s - physics.timestep_s) > 1e-12:
        raise ValidationError("dt_s", gait.dt_s, f"the physics timestep, {physics.timestep_s} s")
    if isinstance(zmp_passes, bool) or not isinstance(zmp_passes, int) or zmp_passes < 0:
        raise ValidationError("zmp_passes", zmp_passes, "an integer >= 0")
    xml = spatial10_mjcf(physics)
    model = mujoco.MjModel.from_xml_string(xml)
    if zmp_passes:
        masses = Spatial10MassModel.from_model(model, robot)
        walk = plan_walk(robot, gait, masses.zmp_m, zmp_passes)
    else:
        walk = plan_walk(robot, gait)
    joints = walk.joints
    n = joints.t.shape[0]
    stance = planned_stance(walk)
    support, ends, feet, starts = zmp_steps(walk.footsteps, walk.reference)
    planned = PlannedWalk(
        t=joints.t,
        q=joints.q,
        trunk_height_m=np.full(n, robot.z_cd_m),
        zmp_m=walk.com.zmp,
        margin_m=walk.stability_margin_m,
        support=support,
        feet_down=np.asarray(stance, dtype=bool),
        step_ends_s=ends,
        step_feet=feet,
        step_starts_s=starts,
        distance_m=float(walk.pelvis_m[-1, 0] - walk.pelvis_m[0, 0]),
        com_m=walk.com.com,
    )
    check_planned_margin("spatial10", planned, min_planned_margin_m)
    motors = spatial10_motors(physics)
    bound = motors[0].motor.rated_voltage_v
    base = np.array(model.qpos0)
    base[:3] = walk.pelvis_m[0]
    plant = MujocoPlant(model, JOINTS, motors, gait.dt_s, "voltage", base_qpos=base)
    if controller == "pd":
        v_ff = np.zeros((n, len(JOINTS)))
    else:
        dynamic = controller == "computed_torque"
        tau = feedforward_torques(walk, model, plant, stance, dynamic=dynamic)
        speed = joints.dq if controller == "computed_torque" else np.zeros_like(joints.dq)
        v_ff = feedforward_voltage(motors, tau, speed)
    gains = physics.section("control")
    pid = VoltagePID(
        gains["kp"].value, gains["kd"].value, gains["ki"].value, gait.dt_s, bound, len(JOINTS)
    )
    tracker = FeedForward(VoltageTracker(pid, joints.q, joints.dq), v_ff)
    names = spatial10_names(stand=False)
    fall = physics.section("fall")
    mounting = FreeMounting.on_floor(names.trunk, names.feet, names.soles, FLOOR_GEOM, fall)
    rule = SaturationRule.of_plant(plant, bound)
    return walk_free(
        "spatial10",
        controller,
        JOINTS,
        walk,
        planned,
        plant,
        tracker,
        mounting,
        rule,
        xml,
        progress,
    )
