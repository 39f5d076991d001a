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

Measurements, logged every :data:`LOG_PERIOD_S`: :mod:`biped.robots.spatial10.free_result`.

A fall (:class:`biped.sim.monitors.FallDetector`: the pelvis ``[fall] pelvis_drop`` below its
planned height, the trunk tilted beyond ``trunk_tilt``, or anything but a sole touching the
floor) stops the run: the result says when and which joint was most saturated, and counts
only the steps finished before it.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from biped.errors import InfeasiblePlanError, ValidationError
from biped.params import ParameterSet
from biped.robots.spatial10 import JOINTS, Spatial10Params
from biped.robots.spatial10.feedforward import feedforward_torques, planned_stance
from biped.robots.spatial10.free_result import FreeWalkResult
from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk
from biped.robots.spatial10.gaits import brisk_gait, table_4_1_gait
from biped.robots.spatial10.mass_model import Spatial10MassModel
from biped.robots.spatial10.model import spatial10_mjcf, spatial10_motors, spatial10_names
from biped.robots.spatial10.params import shipped_parameters
from biped.sim.episode import Episode, run_episode
from biped.sim.episode_control import FeedForward, VoltageTracker
from biped.sim.free_walk_metrics import LOG_PERIOD_S, SETTLE_S
from biped.sim.measures import SaturationRule, foot_slip_m, margin_in_planned_polygons
from biped.sim.mjcf import FLOOR_GEOM
from biped.sim.monitors import BodyLog, FallDetector, SoleContactLog
from biped.sim.mujoco_control import VoltagePID, feedforward_voltage
from biped.sim.mujoco_plant import MujocoPlant

__all__ = [
    "CONTROLLERS",
    "LOG_PERIOD_S",
    "SETTLE_S",
    "FreeWalkResult",
    "brisk_gait",
    "run_free_walk",
    "table_4_1_gait",
]

CONTROLLERS: tuple[str, ...] = ("computed_torque", "pd_ff", "pd")
"""spatial10 joint controllers; the first is the default."""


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
    margin_plan = walk.stability_margin_m
    if min_planned_margin_m is not None and float(margin_plan.min()) < min_planned_margin_m:
        worst = int(np.argmin(margin_plan))
        raise InfeasiblePlanError(
            "spatial10", float(margin_plan[worst]), float(walk.joints.t[worst])
        )
    motors = spatial10_motors(physics)
    bound = motors[0].motor.rated_voltage_v
    base = np.array(model.qpos0)
    base[:3] = walk.pelvis_m[0]
    plant = MujocoPlant(model, JOINTS, motors, gait.dt_s, "voltage", base_qpos=base)
    joints = walk.joints
    n = joints.t.shape[0]
    stance = planned_stance(walk)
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
    every = max(1, round(LOG_PERIOD_S / gait.dt_s))
    logged = np.arange(0, n, every)
    m = logged.shape[0]
    fall = physics.section("fall")
    names = spatial10_names(stand=False)
    contacts = SoleContactLog(model, names.soles, FLOOR_GEOM, m)
    bodies = BodyLog(model, m, names.feet, qpos=np.arange(model.nq), com_of=names.trunk)
    detector = FallDetector(
        model,
        names.trunk,
        np.full(n, robot.z_cd_m),
        fall["pelvis_drop"].value,
        fall["trunk_tilt"].value,
        contacts,
    )
    monitors = (contacts, bodies, detector)
    episode = Episode(plant, tracker, n, every, monitors)
    log = run_episode(episode, joints.q[0], progress)
    fell, reason = log.stopped_at is not None, log.reason
    k = n - 1 if log.stopped_at is None else log.stopped_at
    fall_time = float(joints.t[k]) if fell else None
    row, wall, q_ref = log.rows, log.wall_s, joints.q
    sim_time = float(joints.t[k]) if fell else float(joints.t[-1])
    idx = logged[:row]
    swings = [p for p in walk.reference.phases if len(p.feet) == 1]
    done = sum(1 for p in swings if fall_time is None or p.end_s <= fall_time)
    zmp = contacts.cop_m[:row]
    polygons = [walk.footsteps.support_polygon(phase.feet) for phase in walk.reference.phases]
    margin = margin_in_planned_polygons(zmp, walk.reference.phase_index()[idx], polygons)
    feet = bodies.chosen_m[:row]
    return FreeWalkResult(
        controller=controller,
        walk=walk,
        t=joints.t[idx],
        q_ref=q_ref[idx],
        q=log.measured[idx],
        com_m=bodies.com_m[:row],
        com_plan_m=walk.com.com[idx],
        zmp_m=zmp,
        zmp_plan_m=walk.com.zmp[idx],
        margin_m=margin,
        margin_plan_m=walk.stability_margin_m[idx],
        support_margin_m=contacts.support_margin_m[:row],
        feet_m=feet,
        bodies_m=bodies.all_m[:row],
        voltage_v=log.commands[idx],
        fell=fell,
        fall_time_s=fall_time,
        fall_reason=reason,
        steps_planned=len(swings),
        steps_completed=done,
        sim_time_s=sim_time,
        wall_s=wall,
        slip_m=foot_slip_m(feet, stance[idx]),
        sinking_m=contacts.deepest_m,
        saturated_pct=SaturationRule.of_plant(plant, bound).percent(plant, log),
        model=model,
        qpos=bodies.qpos[:row],
        mjcf=xml,
    )
