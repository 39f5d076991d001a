"""The runner: one back end that walks any robot, free on the floor or hung from a track.

A walk method (seed 000's splines, seed 001's ZMP preview, on a built-in robot or a model
file) gives the runner what it planned as one record, :class:`PlannedWalk`; the robot's
side gives the plant, the controller stack and where the robot is mounted
(:class:`FreeMounting`: the trunk, feet, soles and floor, and the fall limits). The runner
then does what every walk does alike: it logs the soles' contacts, the bodies and the state
every :data:`~biped.sim.walk_result.LOG_PERIOD_S`, stops at a fall
(:class:`biped.sim.monitors.FallDetector`), runs the episode loop
(:func:`biped.sim.episode.run_episode`), and measures the log by the shared rules of
:mod:`biped.sim.measures` (saturation by :class:`~biped.sim.measures.SaturationRule`,
foot slip, the centre of pressure against the planned support) into the one result record,
:class:`~biped.sim.walk_result.WalkResult`.

A robot hung from a driven track (:class:`TrackMounting`, seed 000's chapter 6) is another
mounting of the same runner (:func:`walk_on_track`): the trolley follows the plan's hip, the
runner logs every period the track's position, the soles' loads and the bodies, and measures
saturation by the same rule; it has no support to leave and no fall to detect.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeVar

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import InfeasiblePlanError, ValidationError
from biped.gait.footsteps import FootstepPlan
from biped.gait.zmp import ZmpReference
from biped.params import Section
from biped.sim.episode import Episode, run_episode
from biped.sim.episode_control import Controller
from biped.sim.measures import (
    SaturationRule,
    foot_slip_m,
    margin_in_planned_interval,
    margin_in_planned_polygons,
)
from biped.sim.model_parts import ActuatorSchedule
from biped.sim.monitors import BodyLog, FallDetector, SoleContactLog, SoleLoadLog
from biped.sim.mujoco_plant import MujocoPlant
from biped.sim.torque_plant import TorquePlant
from biped.sim.walk_result import LOG_PERIOD_S, WalkResult

__all__ = [
    "FreeMounting",
    "IntervalSupport",
    "PlannedWalk",
    "PolygonSupport",
    "TrackMounting",
    "TrackWalk",
    "check_planned_margin",
    "walk_free",
    "walk_on_track",
    "zmp_steps",
]

Array = NDArray[np.float64]
Plan = TypeVar("Plan")


@dataclass(frozen=True)
class PolygonSupport:
    """A 3D plan's support: a polygon per phase.

    Attributes:
        polygons: The support polygon of each phase, (p_i, 2) each in [m].
        phase_of: The phase at each sample of the plan, shape (n,).
    """

    polygons: tuple[Array, ...]
    phase_of: NDArray[np.intp]

    def margin_m(self, cop_m: Array, samples: NDArray[np.intp]) -> Array:
        """Signed distance of the measured centre of pressure to the planned polygon in [m].

        Args:
            cop_m: The centre of pressure (x, y) at the logged samples in [m], (m, 2).
            samples: The plan's sample at each logged one, shape (m,).
        """
        return margin_in_planned_polygons(cop_m, self.phase_of[samples], self.polygons)


@dataclass(frozen=True)
class IntervalSupport:
    """A plan's support along x, for a walk in the sagittal plane.

    Attributes:
        interval_m: The support's (rear end, front end) at each sample in [m], (n, 2).
    """

    interval_m: Array

    def margin_m(self, cop_m: Array, samples: NDArray[np.intp]) -> Array:
        """Signed distance of the measured centre of pressure x to the nearer end in [m].

        Args:
            cop_m: The centre of pressure x at the logged samples in [m], shape (m,).
            samples: The plan's sample at each logged one, shape (m,).
        """
        return margin_in_planned_interval(cop_m, self.interval_m[samples])


@dataclass(frozen=True)
class PlannedWalk:
    """What the runner needs of a plan, whichever method made it, at every control period.

    Attributes:
        t: Sample times in [s], shape (n,), one a control period.
        q: Joint references in [rad], shape (n, k).
        trunk_height_m: Planned height of the trunk body's origin in [m], shape (n,).
        zmp_m: The plan's ZMP in [m]: x, shape (n,), in the sagittal plane; (x, y), (n, 2).
        margin_m: Margin of the plan's ZMP in its support in [m], shape (n,).
        support: The planned support (its polygons, or its interval along x).
        feet_down: Whether the plan has the right, left foot down and at rest, (n, 2).
        step_ends_s: When each planned step's foot is down again in [s].
        step_feet: The foot each planned step moves (``"right"``, ``"left"``).
        step_starts_s: When each step's swing starts in [s].
        distance_m: How far the plan takes the trunk forward in [m].
        com_m: Planned COM (x, y) in [m], shape (n, 2); None where the method plans none.
    """

    t: Array
    q: Array
    trunk_height_m: Array
    zmp_m: Array
    margin_m: Array
    support: PolygonSupport | IntervalSupport
    feet_down: NDArray[np.bool_]
    step_ends_s: tuple[float, ...]
    step_feet: tuple[str, ...]
    step_starts_s: tuple[float, ...]
    distance_m: float
    com_m: Array | None = None

    @property
    def planar(self) -> bool:
        """Whether the walk is in the sagittal plane (its ZMP along x alone)."""
        return self.zmp_m.ndim == 1


@dataclass(frozen=True)
class FreeMounting:
    """A robot standing free on the floor: what the runner watches, and its fall limits.

    Attributes:
        trunk: The trunk body.
        feet: The right and left foot bodies.
        soles: The sole geoms.
        floor: The floor geom.
        drop_m: A fall: the trunk this far below its planned height in [m].
        tilt_rad: A fall: the trunk tilted this far in [rad] (from the planned pitch, for a
            planar trunk).
        base_qpos: For a planar trunk, the ``qpos`` addresses of its slide x and its pitch
            hinge; None for a free joint (x first, then height, then the orientation).
        planned_pitch_rad: A planar trunk's planned pitch in [rad] (its tilt is counted
            from it).
    """

    trunk: str
    feet: tuple[str, str]
    soles: tuple[str, ...]
    floor: str
    drop_m: float
    tilt_rad: float
    base_qpos: tuple[int, int] | None = None
    planned_pitch_rad: float = 0.0

    @classmethod
    def on_floor(
        cls,
        trunk: str,
        feet: tuple[str, str],
        soles: tuple[str, ...],
        floor: str,
        fall: Section,
        base_qpos: tuple[int, int] | None = None,
        planned_pitch_rad: float = 0.0,
    ) -> FreeMounting:
        """The mounting of a robot's names and its ``[fall]`` (``pelvis_drop``,
        ``trunk_tilt``).

        Args:
            trunk: The trunk body.
            feet: The right and left foot bodies.
            soles: The sole geoms.
            floor: The floor geom.
            fall: The robot's ``[fall]`` section.
            base_qpos: A planar trunk's slide x and pitch ``qpos`` addresses.
            planned_pitch_rad: A planar trunk's planned pitch in [rad].
        """
        return cls(
            trunk,
            feet,
            soles,
            floor,
            float(fall["pelvis_drop"].value),
            float(fall["trunk_tilt"].value),
            base_qpos,
            planned_pitch_rad,
        )


_OTHER = {"right": "left", "left": "right"}


def zmp_steps(
    footsteps: FootstepPlan, reference: ZmpReference
) -> tuple[PolygonSupport, tuple[float, ...], tuple[str, ...], tuple[float, ...]]:
    """A ZMP plan's support polygons and its steps: each single support is a step.

    Args:
        footsteps: The plan's footprints.
        reference: Its ZMP reference and support phases.

    Returns:
        The support, and each step's end [s], foot and start [s]: a swing's support is one
        footprint, so the step moves the other foot.
    """
    phases = reference.phases
    support = PolygonSupport(
        tuple(footsteps.support_polygon(p.feet) for p in phases), reference.phase_index()
    )
    swings = [p for p in phases if len(p.feet) == 1]
    return (
        support,
        tuple(p.end_s for p in swings),
        tuple(_OTHER[footsteps.foot[p.feet[0]]] for p in swings),
        tuple(float(p.start_s) for p in swings),
    )


def check_planned_margin(robot: str, planned: PlannedWalk, least_m: float | None) -> None:
    """Refuse, before anything is simulated, a plan whose own ZMP leaves its support.

    Args:
        robot: The robot's name (for the error).
        planned: The plan.
        least_m: The least margin a plan must keep in [m]; no check when None.

    Raises:
        InfeasiblePlanError: The plan's ZMP comes closer than ``least_m`` to the edge.
    """
    if least_m is not None and float(planned.margin_m.min()) < least_m:
        worst = int(np.argmin(planned.margin_m))
        raise InfeasiblePlanError(robot, float(planned.margin_m[worst]), float(planned.t[worst]))


def _pitch_rad(quaternion: Array) -> Array:
    """Pitch (about y) of (w, x, y, z) quaternions in [rad], shape (m,)."""
    w, x, y, z = quaternion.T
    pitch: Array = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    return pitch


def walk_free(
    robot: str,
    controller: str,
    joints: Sequence[str],
    plan: Plan,
    planned: PlannedWalk,
    plant: MujocoPlant | TorquePlant,
    control: Controller,
    mounting: FreeMounting,
    saturation: SaturationRule,
    mjcf: str,
    progress: Callable[[float], None] | None = None,
    details: Mapping[str, object] | None = None,
) -> WalkResult[Plan]:
    """Walk a robot free on the floor by a plan, and measure the walk (module notes).

    Args:
        robot: The robot's name.
        controller: The controller's name (for the result).
        joints: The driven joints, in the plant's order.
        plan: The method's own plan record, kept in the result for its report.
        planned: What the runner needs of it.
        plant: The plant, its base placed where the plan starts.
        control: The controller stack (tracking, feed-forward, stabilizer).
        mounting: The trunk, feet, soles and floor, and the fall limits.
        saturation: The drive's saturation rule.
        mjcf: The model's MJCF text (for the video).
        progress: Called now and then with the fraction simulated.
        details: The method's and robot's own summary entries.

    Returns:
        The log and figures of merit; a fall is reported in it, never raised.

    Raises:
        ValidationError: A plan whose period is not the plant's.
    """
    model: mujoco.MjModel = plant.model
    n = planned.t.shape[0]
    dt_s = float(planned.t[1] - planned.t[0]) if n > 1 else plant.dt_s
    if abs(dt_s - plant.dt_s) > 1e-9:
        raise ValidationError("dt_s", dt_s, f"the plant's control period, {plant.dt_s} s")
    every = max(1, round(LOG_PERIOD_S / plant.dt_s))
    logged = np.arange(0, n, every)
    m = logged.shape[0]
    contacts = SoleContactLog(model, mounting.soles, mounting.floor, m, along_x=planned.planar)
    pitch_qpos = None
    if mounting.base_qpos is not None:  # the trunk's x and pitch, then every coordinate
        slide_x, pitch_qpos = mounting.base_qpos
        qpos_logged: Sequence[int] = (slide_x, pitch_qpos, *range(model.nq))
        bodies = BodyLog(model, m, (*mounting.feet, mounting.trunk), qpos=qpos_logged)
    else:
        bodies = BodyLog(
            model,
            m,
            (*mounting.feet, mounting.trunk),
            qpos=np.arange(model.nq),
            com_of=mounting.trunk,
        )
    detector = FallDetector(
        model,
        mounting.trunk,
        planned.trunk_height_m,
        mounting.drop_m,
        mounting.tilt_rad,
        contacts,
        pitch_qpos=pitch_qpos,
        planned_pitch_rad=mounting.planned_pitch_rad,
    )
    episode = Episode(plant, control, n, every, (contacts, bodies, detector))
    log = run_episode(episode, planned.q[0], progress)
    fell = log.stopped_at is not None
    k_end = n - 1 if log.stopped_at is None else log.stopped_at
    fall_time = float(planned.t[k_end]) if fell else None
    row = log.rows
    idx = logged[:row]
    done = sum(1 for end in planned.step_ends_s if fall_time is None or end <= fall_time)
    chosen = bodies.chosen_m[:row]
    if mounting.base_qpos is not None:
        zmp = contacts.cop_m[:row, 0]
        trunk = np.column_stack([bodies.qpos[:row, 0], chosen[:, 2, 2], bodies.qpos[:row, 1]])
        qpos = bodies.qpos[:row, 2:]
        com_m = None
    else:
        zmp = contacts.cop_m[:row]
        qpos = bodies.qpos[:row]
        trunk = np.column_stack([qpos[:, 0], chosen[:, 2, 2], _pitch_rad(qpos[:, 3:7])])
        com_m = bodies.com_m[:row]
    return WalkResult(
        robot=robot,
        controller=controller,
        joints=tuple(joints),
        plan=plan,
        t=planned.t[idx],
        q_ref=planned.q[idx],
        q=log.measured[idx],
        trunk=trunk,
        zmp_m=zmp,
        zmp_plan_m=planned.zmp_m[idx],
        margin_m=planned.support.margin_m(zmp, idx),
        margin_plan_m=planned.margin_m[idx],
        support_margin_m=contacts.support_margin_m[:row],
        min_planned_margin_m=float(planned.margin_m.min()),
        planned_distance_m=planned.distance_m,
        bodies_m=bodies.all_m[:row],
        commands=log.commands[idx],
        command_unit="nm" if isinstance(plant, TorquePlant) else "v",
        fell=fell,
        fall_time_s=fall_time,
        fall_reason=log.reason,
        steps_planned=len(planned.step_ends_s),
        steps_completed=done,
        sim_time_s=float(planned.t[k_end]),
        wall_s=log.wall_s,
        slip_m=foot_slip_m(chosen[:, :2], planned.feet_down[idx]),
        sinking_m=contacts.deepest_m,
        saturated_pct=saturation.percent(plant, log),
        com_m=com_m,
        com_plan_m=None if planned.com_m is None else planned.com_m[idx],
        feet_m=chosen[:, :2],
        step_feet=planned.step_feet,
        step_starts_s=planned.step_starts_s,
        body_parents=tuple(int(b) for b in model.body_parentid),
        details=dict(details or {}),
        qpos=qpos,
        mjcf=mjcf,
    )


@dataclass(frozen=True)
class TrackMounting:
    """A trunk hung from a track whose trolley is driven along the plan.

    Attributes:
        track_qpos: ``qpos`` address of the track's slide joint.
        actuators: The trolley's actuators (position, velocity).
        schedule: Their inputs per control period, shape (n, len(actuators)).
        soles: The sole geoms (their loads are logged).
    """

    track_qpos: int
    actuators: tuple[str, ...]
    schedule: Array
    soles: tuple[str, ...]


@dataclass(frozen=True)
class TrackWalk:
    """A walk hung from a track, logged every control period.

    Attributes:
        measured: The measured joint angles in [rad], shape (n, k).
        voltage_v: Armature voltage applied in each period in [V], shape (n, k).
        current_a: Armature current at the start of each period in [A] (the end of the one
            before; 0 at the start), shape (n, k).
        trunk_x_m: The trunk's position on the track in [m], shape (n,).
        sole_load_n: Normal force of the floor on each sole in [N], shape (n, len(soles)).
        bodies_m: World positions of every body in [m], shape (n, nbody, 3).
        saturated_pct: Share of the periods each joint was saturated in [%], shape (k,).
        wall_s: Wall-clock time of the closed loop in [s].
    """

    measured: Array
    voltage_v: Array
    current_a: Array
    trunk_x_m: Array
    sole_load_n: Array
    bodies_m: Array
    saturated_pct: Array
    wall_s: float


def walk_on_track(
    plant: MujocoPlant,
    control: Controller,
    q0: Array,
    mounting: TrackMounting,
    saturation: SaturationRule,
    progress: Callable[[float], None] | None = None,
) -> TrackWalk:
    """Walk a robot hung from a track (module notes): every period logged.

    Args:
        plant: The plant, its track placed where the plan starts.
        control: The controller stack (delays and feed-forward inside it).
        q0: The joint angles at the start in [rad], shape (k,).
        mounting: The track, its trolley's schedule and the soles.
        saturation: The drive's saturation rule.
        progress: Called now and then with the fraction simulated.
    """
    model: mujoco.MjModel = plant.model
    n = mounting.schedule.shape[0]
    trolley = ActuatorSchedule(model, mounting.actuators, mounting.schedule)
    bodies = BodyLog(model, n, qpos=(mounting.track_qpos,))
    loads = SoleLoadLog(model, mounting.soles, n)
    episode = Episode(plant, control, n, monitors=(bodies, loads), parts=(trolley,))
    log = run_episode(episode, q0, progress, max(1, n // 50))
    k = log.current_a.shape[1]
    return TrackWalk(
        measured=log.measured,
        voltage_v=log.voltage_v,
        current_a=np.vstack([np.zeros((1, k)), log.current_a[:-1]]),
        trunk_x_m=bodies.qpos[:, 0],
        sole_load_n=loads.load_n,
        bodies_m=bodies.all_m,
        saturated_pct=saturation.percent(plant, log),
        wall_s=log.wall_s,
    )
