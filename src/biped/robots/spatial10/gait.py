"""The spatial10 walk of seed 001, chapter 4: footsteps → ZMP → COM → feet → IK → joints.

1. Footprints of a straight walk from standing (:func:`biped.gait.footsteps.straight_walk`),
   the left foot first as in §4.2, ``step_length`` between successive footprints.
2. The zigzag ZMP reference of Figs 4.8-4.9 (:func:`biped.gait.zmp.zmp_reference`): in single
   support at the centre of the stance foot, moving straight to the next foot's centre in
   double support.
3. The COM pattern in x and y from the discrete LQ preview servo (3.46)-(3.47) with N future
   reference values (:func:`biped.gait.com_pattern.plan_com_preview`).
4. The pelvis centre on the COM at the constant height z_cd (the thesis' mass model puts the
   COM at the pelvis centre, (2.22)-(2.23)); the swing ankle on the arc of (4.30)-(4.31) or a
   smooth profile (:mod:`biped.gait.swing`); stance ankles at their footprints. Ankle
   heights are measured from the ankle joints (z = 0 on the ground), as the thesis does.
5. The ten joint angles by the solid-geometry IK and their rates from the leg Jacobians
   (:mod:`biped.robots.spatial10`). Joint accelerations are central differences of the
   rates (documented here because every other quantity is analytic).

Beyond the thesis, a robot whose legs have mass can be planned for: given the ZMP that its
full mass model produces on a motion (``zmp_of``), the COM pattern is corrected by a second
preview stage (:func:`biped.gait.multibody_zmp.correct_com`) and steps 4-5 run again, once
per pass, so that the robot's own ZMP follows the ZMP the first stage planned.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.gait.com_pattern import ComPattern, plan_com_preview
from biped.gait.footsteps import FootstepPlan, straight_walk
from biped.gait.joint_extremes import joint_entries, joint_extremes
from biped.gait.multibody_zmp import correct_com
from biped.gait.swing import SwingProfile, swing_trajectory
from biped.gait.trajectory import JointTrajectory
from biped.gait.zmp import ZmpReference, stability_margin, zmp_reference
from biped.params import ParameterSet, Section, in_file_terms
from biped.robots import spatial10
from biped.robots.plan_size import PlanSize
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.params import shipped_parameters

__all__ = [
    "CSV_VALUES",
    "FRAMES",
    "Spatial10GaitParams",
    "Spatial10Walk",
    "Spatial10WalkSummary",
    "ZmpOfMotion",
    "plan_walk",
]

Array = NDArray[np.float64]

FRAMES = 120
"""Frames of the walk's animation (:mod:`biped.robots.spatial10.animation`): the walk is
subsampled evenly to them, however long."""

CSV_VALUES = 1 + 2 * len(spatial10.JOINTS) + 14 + 10
"""Values per row of the CSV files of ``biped gait spatial10 --out``: joints.csv (t, q, dq),
com_zmp.csv (14 columns) and feet.csv (t and three points in 3D)."""

ZmpOfMotion = Callable[[float, Array, Array], Array]
"""``zmp_of(dt_s, q_rad, r_ankle_m)``: the ZMP (n, 2) in [m] that a robot's full mass model
produces on the motion of joint angles ``q_rad`` (n, 10) with the right ankle at
``r_ankle_m`` (n, 3), sampled every ``dt_s``."""

_GAIT_KEYS: dict[str, str] = {
    "step_length": "step_length_m",
    "step_period": "step_period_s",
    "double_support": "double_support_s",
    "swing_height": "swing_height_m",
    "dt": "dt_s",
    "n_preview": "n_preview",
    "q_e": "q_e",
    "r": "r",
    "g": "g",
    "hold": "hold_s",
}

# The checks name a field by its attribute; the file key of each.
_FILE_KEY_OF: dict[str, str] = {attr: key for key, attr in _GAIT_KEYS.items()}


@dataclass(frozen=True)
class Spatial10GaitParams:
    """Parameters of a spatial10 walk (defaults: seed 001, section 4.3).

    Attributes:
        steps: Number of swings (>= 2): a half step out, full steps, a closing half step.
        step_length_m: Distance between successive footprints along x in [m].
        step_period_s: Step period T_w (double + single support) in [s].
        double_support_s: Double-support time in [s], < step_period_s.
        swing_height_m: Apex height of the swing ankle in [m].
        swing_profile: :class:`SwingProfile` name: ``arc`` (the thesis), ``arc_quintic`` or
            ``quintic`` (zero velocity and acceleration at lift-off and touchdown).
        dt_s: Sample period T of the pattern and of the preview servo in [s].
        n_preview: Number N of future reference samples the preview servo uses.
        q_e: Weight Q_e of the tracking error.
        r: Weight R of the input increment.
        g: Gravitational acceleration in [m/s²].
        hold_s: Standing time before the first and after the last step in [s].
        sources: Where each value came from.
    """

    steps: int = 10
    step_length_m: float = 0.2
    step_period_s: float = 10.0
    double_support_s: float = 5.0
    swing_height_m: float = 0.1
    swing_profile: str = "arc"
    dt_s: float = 1e-3
    n_preview: int = 1200
    q_e: float = 0.1
    r: float = 1.0
    g: float = 9.81
    hold_s: float = 2.0
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 2:
            raise ValidationError("steps", self.steps, "an integer >= 2")
        for name, unit in (("step_period_s", "s"), ("dt_s", "s"), ("g", "m/s²")):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValidationError(name, value, f"a finite number > 0 {unit}")
        if not (math.isfinite(self.step_length_m) and self.step_length_m >= 0.0):
            raise ValidationError("step_length_m", self.step_length_m, "a length >= 0 m")
        if not 0.0 <= self.double_support_s < self.step_period_s:
            raise ValidationError(
                "double_support_s",
                self.double_support_s,
                f"in [0, step_period = {self.step_period_s} s): the swing needs time",
            )
        if not (math.isfinite(self.swing_height_m) and self.swing_height_m >= 0.0):
            raise ValidationError("swing_height_m", self.swing_height_m, "a height >= 0 m")
        if self.swing_profile not in {p.value for p in SwingProfile}:
            raise ValidationError(
                "swing_profile", self.swing_profile, f"one of {[p.value for p in SwingProfile]}"
            )
        n = self.n_preview
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValidationError("n_preview", n, "an integer N >= 0")
        if self.dt_s > self.step_period_s - self.double_support_s:
            raise ValidationError("dt_s", self.dt_s, "at most the single-support time")
        if not (math.isfinite(self.hold_s) and self.hold_s >= 0.0):
            raise ValidationError("hold_s", self.hold_s, "a time >= 0 s")

    @property
    def single_support_s(self) -> float:
        """Single-support (swing) time in [s]."""
        return self.step_period_s - self.double_support_s

    @property
    def duration_s(self) -> float:
        """Length of the walk in [s]: the holds, the steps and the closing double support."""
        return 2.0 * self.hold_s + self.steps * self.step_period_s + self.double_support_s

    @property
    def samples(self) -> int:
        """Number of samples of the walk: t = 0, dt, … up to :attr:`duration_s`."""
        return math.floor(self.duration_s / self.dt_s + 1e-9) + 1

    @classmethod
    def from_section(cls, gait: Section, **options: Any) -> Spatial10GaitParams:
        """Build from a parsed ``[gait]`` section plus keyword options."""
        values: dict[str, Any] = {}
        for key, attr in _GAIT_KEYS.items():
            if key in gait:
                value = gait[key].value
                if attr == "n_preview":  # a count: whole, never rounded (1.5 is refused)
                    if not float(value).is_integer():
                        raise ValidationError("gait.n_preview", value, "a whole number N >= 0")
                    value = int(value)
                values[attr] = value
        sources = {f"gait.{key}": gait[key].source for key in _GAIT_KEYS if key in gait}
        values.update(options)
        return cls(**values, sources=sources)

    @classmethod
    def load(cls, overrides: dict[str, Any] | None = None, **options: Any) -> Spatial10GaitParams:
        """The walk of §4.3 from the shipped file, with override tables and options applied.

        Args:
            overrides: Raw TOML tables overriding entries of ``spatial10.toml``.
            options: Field values that take precedence (``steps=4``, ``dt_s=0.005``, …).

        Raises:
            ValidationError: A value out of range; one that came from ``overrides`` is
                named by its file key (``gait.dt``) and quoted as written.
        """
        params = shipped_parameters()
        if overrides:
            params = params.with_overrides(overrides, "override file")
        return cls.from_parameters(params, **options)

    @classmethod
    def from_parameters(cls, params: ParameterSet, **options: Any) -> Spatial10GaitParams:
        """The gait of spatial10's parameter set (its ``[gait]``), with options applied.

        Args:
            params: spatial10's parameters.
            options: Field values that take precedence (``steps=4``, ``dt_s=0.005``, …).

        Raises:
            ValidationError: A value out of range; one that an override set is named by its
                file key (``gait.dt``) and quoted as written.
        """
        try:
            return cls.from_section(params.section("gait"), **options)
        except ValidationError as error:
            key = _FILE_KEY_OF.get(error.field, "")
            if f"gait.{key}" not in params.overridden or error.field in options:
                raise
            raise in_file_terms(error, params.sections, {error.field: f"gait.{key}"}) from None

    def with_options(self, **options: Any) -> Spatial10GaitParams:
        """A copy with some fields replaced (validated again).

        Args:
            options: Field values to replace.
        """
        return replace(self, **options)

    def plan_size(self) -> PlanSize:
        """The size of this walk for the estimates (:mod:`biped.jobs.budget`).

        Its plan samples every :attr:`dt_s` (against the full mass model in ``biped walk``
        with second-stage passes); ``biped gait spatial10 --out`` writes :data:`CSV_VALUES` a
        row, plots and an animation of at most 120 frames. Its preview servo looks
        :attr:`n_preview` samples ahead (priced apart: its arrays grow with N, not with the
        walk).
        """
        n = self.samples
        return PlanSize(
            samples=n,
            plan_part="spatial10_plan",
            model_plan_part="spatial10_model_plan",
            csv_values=CSV_VALUES,
            plots_part="spatial10_plots",
            gif_part="spatial10_gif",
            gif_frames=min(n, FRAMES),
            preview_samples=self.n_preview,
            preview_entry="gait.n_preview",
        )


@dataclass(frozen=True)
class Spatial10WalkSummary:
    """Figures of merit of a planned spatial10 walk.

    Attributes:
        samples: Number of samples.
        duration_s: Length of the walk in [s].
        distance_m: Distance the COM travels along x in [m].
        max_zmp_error_m: Largest |ZMP reference - ZMP| over x and y in [m].
        min_stability_margin_m: Smallest distance of the ZMP inside its support polygon [m].
        max_joint_speed_deg_s: Largest |q̇| of each joint in [deg/s].
        min_deg: Smallest angle of each joint in [deg].
        max_deg: Largest angle of each joint in [deg].
        zmp_passes: Second-stage passes made against a full mass model (0: none).
        max_model_zmp_error_m: Largest distance in x or y between the full mass model's ZMP
            and the planned ZMP in [m]; None without a model.
    """

    samples: int
    duration_s: float
    distance_m: float
    max_zmp_error_m: float
    min_stability_margin_m: float
    max_joint_speed_deg_s: dict[str, float]
    min_deg: dict[str, float]
    max_deg: dict[str, float]
    zmp_passes: int = 0
    max_model_zmp_error_m: float | None = None

    def as_dict(self) -> dict[str, object]:
        """A JSON-ready mapping of the summary."""
        result: dict[str, object] = {
            "samples": self.samples,
            "duration_s": self.duration_s,
            "distance_m": self.distance_m,
            "max_zmp_error_m": self.max_zmp_error_m,
            "min_stability_margin_m": self.min_stability_margin_m,
            "max_joint_speed_deg_s": max(self.max_joint_speed_deg_s.values()),
        }
        if self.max_model_zmp_error_m is not None:
            result["zmp_passes"] = self.zmp_passes
            result["max_model_zmp_error_m"] = self.max_model_zmp_error_m
        result["joints"] = joint_entries(self.max_joint_speed_deg_s, self.min_deg, self.max_deg)
        return result


@dataclass(frozen=True)
class Spatial10Walk:
    """A planned spatial10 walk.

    Attributes:
        robot: Robot parameters.
        gait: Gait parameters.
        footsteps: The footprints.
        reference: The ZMP reference and its support phases.
        com: The COM pattern, its ZMP and the servo input.
        pelvis_m: Pelvis centre in [m], shape (n, 3).
        r_ankle_m: Right ankle in [m], shape (n, 3).
        l_ankle_m: Left ankle in [m], shape (n, 3).
        r_ankle_velocity_m_s: Right ankle velocity in [m/s], shape (n, 3).
        l_ankle_velocity_m_s: Left ankle velocity in [m/s], shape (n, 3).
        stability_margin_m: Signed distance of the ZMP to the support polygon in [m], (n,).
        joints: Joint angles θ1…θ10 (:data:`biped.robots.spatial10.JOINTS`) and their rates.
        summary: Figures of merit.
        model_zmp_m: The full mass model's ZMP on the final motion in [m], shape (n, 2); None
            when the walk was planned without one.
    """

    robot: Spatial10Params
    gait: Spatial10GaitParams
    footsteps: FootstepPlan
    reference: ZmpReference
    com: ComPattern
    pelvis_m: Array
    r_ankle_m: Array
    l_ankle_m: Array
    r_ankle_velocity_m_s: Array
    l_ankle_velocity_m_s: Array
    stability_margin_m: Array
    joints: JointTrajectory
    summary: Spatial10WalkSummary
    model_zmp_m: Array | None = None


def _ankles(
    plan: FootstepPlan, reference: ZmpReference, gait: Spatial10GaitParams
) -> dict[str, tuple[Array, Array]]:
    """Ankle positions and velocities of both feet, each (n, 3): rest, swing, rest, …."""
    t = reference.t
    n = t.shape[0]
    out: dict[str, tuple[Array, Array]] = {}
    for foot in ("right", "left"):
        indices = [i for i, f in enumerate(plan.foot) if f == foot]
        first = indices[0]
        position = np.tile([plan.x_m[first], plan.y_m[first], 0.0], (n, 1))
        velocity = np.zeros((n, 3))
        out[foot] = (position, velocity)
    swings: dict[str, list[tuple[int, int, Array, Array, float, float]]] = {"right": [], "left": []}
    for phase in reference.phases:
        if len(phase.feet) != 1:
            continue
        support = phase.feet[0]
        if support - 1 < 0 or support + 1 >= plan.count:
            continue
        lift, land = support - 1, support + 1  # the swinging footprint's before and after
        start = np.array([plan.x_m[lift], plan.y_m[lift], 0.0])
        end = np.array([plan.x_m[land], plan.y_m[land], 0.0])
        first = int(np.searchsorted(t, phase.start_s - 1e-9 * reference.dt_s))
        last = min(int(np.searchsorted(t, phase.end_s, side="right")) + 1, n)
        swings[plan.foot[lift]].append((first, last, start, end, phase.start_s, phase.end_s))
    for foot, foot_swings in swings.items():
        position, velocity = out[foot]
        # Each swing over its own window and one sample past touchdown; after it the ankle
        # rests where that sample puts it (the profile is clamped there) until the foot's
        # next swing. (Evaluating each swing to the end of the walk, as before, gave the
        # same numbers in a time quadratic in the number of steps.)
        for k, (first, last, start, end, lift_s, land_s) in enumerate(foot_swings):
            rest_end = foot_swings[k + 1][0] if k + 1 < len(foot_swings) else n
            swing = swing_trajectory(
                t[first:last], start, end, lift_s, land_s, gait.swing_profile, gait.swing_height_m
            )
            position[first:last] = swing.position_m
            velocity[first:last] = swing.velocity_m_s
            position[last:rest_end] = swing.position_m[-1]
            velocity[last:rest_end] = swing.velocity_m_s[-1]
    return out


def _summary(
    walk_t: Array, com: ComPattern, margin: Array, joints: JointTrajectory
) -> Spatial10WalkSummary:
    max_speed, min_deg, max_deg = joint_extremes(joints)
    return Spatial10WalkSummary(
        samples=int(walk_t.shape[0]),
        duration_s=float(walk_t[-1]),
        distance_m=float(com.com[-1, 0] - com.com[0, 0]),
        max_zmp_error_m=float(np.abs(com.zmp_error).max()),
        min_stability_margin_m=float(margin.min()),
        max_joint_speed_deg_s=max_speed,
        min_deg=min_deg,
        max_deg=max_deg,
    )


def plan_walk(
    robot: Spatial10Params,
    gait: Spatial10GaitParams,
    zmp_of: ZmpOfMotion | None = None,
    zmp_passes: int = 1,
) -> Spatial10Walk:
    """Plan a spatial10 walk end to end (see the module notes).

    Args:
        robot: Robot parameters (leg lengths, feet, pelvis height z_cd, limits).
        gait: Gait parameters.
        zmp_of: The ZMP of the robot's full mass model on a motion; the thesis' plan (the
            pelvis is the COM, the legs are massless) when None.
        zmp_passes: Second-stage passes against ``zmp_of`` (>= 1; unused without it).

    Returns:
        The walk: footprints, ZMP reference, COM pattern, ankles, joints and summary.

    Raises:
        ValidationError: Bad gait parameters, footprints or pass count.
        UnreachableError: A leg cannot reach the pose the pattern asks for.
        JointLimitError: A joint leaves its range.
    """
    if zmp_of is not None and (
        isinstance(zmp_passes, bool) or not isinstance(zmp_passes, int) or zmp_passes < 1
    ):
        raise ValidationError("zmp_passes", zmp_passes, "an integer >= 1")
    plan = straight_walk(
        gait.steps - 1,
        gait.step_length_m,
        robot.l3_m,
        robot.foot_length_m,
        robot.foot_width_m,
        first_swing="left",
    )
    reference = zmp_reference(
        plan,
        gait.step_period_s,
        gait.double_support_s / gait.step_period_s,
        gait.dt_s,
        "zigzag",
        gait.hold_s,
    )
    com = plan_com_preview(
        reference.zmp, gait.dt_s, robot.z_cd_m, gait.g, gait.q_e, gait.r, gait.n_preview
    )
    t = reference.t
    n = t.shape[0]
    ankles = _ankles(plan, reference, gait)
    (r_ankle, r_velocity), (l_ankle, l_velocity) = ankles["right"], ankles["left"]

    def pelvis_of(pattern: ComPattern) -> Array:
        return np.column_stack([pattern.com, np.full(n, robot.z_cd_m)])

    q = spatial10.inverse_kinematics(robot, t, pelvis_of(com), r_ankle, l_ankle)
    model_zmp = None
    if zmp_of is not None:
        for _ in range(zmp_passes):
            com = correct_com(com, zmp_of(gait.dt_s, q, r_ankle), n_preview=gait.n_preview)
            q = spatial10.inverse_kinematics(robot, t, pelvis_of(com), r_ankle, l_ankle)
        model_zmp = zmp_of(gait.dt_s, q, r_ankle)
    pelvis = pelvis_of(com)
    pelvis_velocity = np.column_stack([com.com_velocity, np.zeros(n)])
    dq = spatial10.joint_velocities(robot, t, q, pelvis_velocity, r_velocity, l_velocity)
    ddq = np.gradient(dq, gait.dt_s, axis=0)
    spatial10.check_joint_limits(robot, q, t)
    joints = JointTrajectory(t, q, dq, ddq, spatial10.JOINTS)
    margin = stability_margin(plan, reference, com.zmp)
    summary = _summary(t, com, margin, joints)
    if model_zmp is not None:
        summary = replace(
            summary,
            zmp_passes=zmp_passes,
            max_model_zmp_error_m=float(np.abs(model_zmp - com.zmp).max()),
        )
    return Spatial10Walk(
        robot=robot,
        gait=gait,
        footsteps=plan,
        reference=reference,
        com=com,
        pelvis_m=pelvis,
        r_ankle_m=r_ankle,
        l_ankle_m=l_ankle,
        r_ankle_velocity_m_s=r_velocity,
        l_ankle_velocity_m_s=l_velocity,
        stability_margin_m=margin,
        joints=joints,
        summary=summary,
        model_zmp_m=model_zmp,
    )
