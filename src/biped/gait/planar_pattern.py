"""A planar biped's walking pattern: feet and hip in task space (seed 000, sections 4.2-4.4).

Seed 000's method for any planar biped whose feet are flat soles with an ankle above them;
the feet enter only through their three lengths (:class:`FootGeometry`). Timeline of a walk
of K steps (K >= 2), step k starting at t_k = (k - 1)·T_c:

- Step k (odd: right foot, even: left foot) is a double-support phase [t_k, t_k + T_d] in
  which the rear foot rolls about its toe up to θ_b while the front foot lowers its toe from
  θ_f to flat, then a single-support phase [t_k + T_d, t_k + T_c] in which the rear foot
  swings to its heel strike at θ_f. The moving foot ends flat at t_k + T_c + T_d. Its
  x, z follow a 5-knot and its pitch a 4-knot spline with zero end slopes (eqs. 4.13-4.24).
- Start from standing: both feet flat side by side at x = 0, hip above them at rest. Step 1
  is a half step (the right foot moves D_s ahead); steps 2 … K-1 are full strides of 2·D_s;
  step K brings the rear foot D_s forward, beside the other. The walk covers (K - 1)·D_s.
- Hip: constant height and trunk pitch (upright in the thesis); in steps 2 … K-1 the 3-knot
  hip spline of (4.12) with x_sd, x_ed (4.25-4.26), which is periodic in velocity and
  acceleration. Step 1 is a quintic from rest to the periodic state at t_2, and step K a
  quintic from the periodic state at t_K to rest over the feet at t_K + T_c + T_d; so the hip
  is C² everywhere, velocity and acceleration are zero at both ends.

The thesis writes (4.14) with ``l_ab (1 - cos θ_b)`` at heel strike; the heel-strike geometry
(the foot turned by θ_f about its heel) gives ``l_ab (1 - cos θ_f)``, which we use. Both foot
angles are signed pitches here: +θ_b at toe-off (heel up) and -θ_f at heel strike (toe up).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PPoly

from biped.errors import UnreachableError, ValidationError
from biped.gait import spline
from biped.gait.planar_pose import PlanarPose

__all__ = [
    "FootGeometry",
    "FootKnots",
    "FootSpline",
    "PlanarGait",
    "PlanarPattern",
    "evaluate_pose",
    "longest_step_m",
    "plan_pattern",
    "sole_points",
    "step_too_long",
    "with_hip_ratios",
]

Array = NDArray[np.float64]
FootSpline = Literal["cubic", "quintic"]


class FootGeometry(Protocol):
    """A flat foot seen from the side (every length in [m]).

    Attributes:
        l_an: Ankle height above the sole.
        l_af: Ankle to toe, along the sole.
        l_ab: Ankle to heel, along the sole.
    """

    @property
    def l_an(self) -> float: ...

    @property
    def l_af(self) -> float: ...

    @property
    def l_ab(self) -> float: ...


@dataclass(frozen=True)
class PlanarGait:
    """Gait parameters of seed 000's pattern (its Table 4.1 by default), validated.

    Attributes:
        steps: Number of steps K (>= 2: a half step out, K - 2 strides, a closing step).
        step_length_m: Step size D_s in [m].
        period_s: Step period T_c in [s].
        double_support_ratio: T_d / T_c.
        apex_time_ratio: T_m / T_c, time of the swing apex.
        apex_forward_ratio: l_ao / D_s; the apex lies l_ao ahead of lift-off on a full stride
            of 2·D_s (scaled in proportion on the half steps).
        apex_height_m: Ankle height H_ao at the apex in [m].
        hip_height_m: Constant hip height H_z in [m].
        x_sd_ratio: x_sd / D_s, hip behind the stance ankle when single support starts.
        x_ed_ratio: x_ed / D_s, hip ahead of the stance ankle when single support ends.
        toe_off_angle_rad: θ_b in [rad].
        heel_strike_angle_rad: θ_f in [rad].
        rate_hz: Sampling rate of the pattern in [Hz].
        foot_spline: ``"cubic"`` (the thesis: zero end slopes, the acceleration jumps at
            lift-off and touchdown) or ``"quintic"`` (zero end slope and curvature).
        trunk_pitch_rad: Constant trunk pitch in [rad] (0, upright, in the thesis; > 0
            leans forward).
        hip_ratio_min: Lowest x_sd / D_s and x_ed / D_s allowed, in (-1, 0]: 0 in the thesis
            (the hip behind the stance ankle when single support starts, ahead of it when
            it ends); below 0 the hip may pass the ankle, for feet that reach far ahead of
            or behind it.
        closed_form_blends: The hip's start and stop blends from
            :func:`~biped.gait.spline.hermite_quintic_closed` (60 times faster, the same
            quintic to about 1e-13 relative); False (planar6): scipy's Bernstein form, as its
            recorded outputs were made.
        sources: Where each value came from.
    """

    steps: int = 10
    step_length_m: float = 0.4
    period_s: float = 1.0
    double_support_ratio: float = 0.2
    apex_time_ratio: float = 0.55
    apex_forward_ratio: float = 0.95
    apex_height_m: float = 0.14
    hip_height_m: float = 0.64
    x_sd_ratio: float = 0.45
    x_ed_ratio: float = 0.45
    toe_off_angle_rad: float = math.radians(15.0)
    heel_strike_angle_rad: float = math.radians(15.0)
    rate_hz: float = 100.0
    foot_spline: FootSpline = "cubic"
    trunk_pitch_rad: float = 0.0
    hip_ratio_min: float = 0.0
    closed_form_blends: bool = False
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.steps, int) or isinstance(self.steps, bool) or self.steps < 2:
            raise ValidationError("steps", self.steps, "an integer >= 2")
        _positive("step_length", self.step_length_m, "m")
        _positive("period", self.period_s, "s")
        _positive("rate", self.rate_hz, "Hz")
        _positive("apex_height", self.apex_height_m, "m")
        _positive("hip_height", self.hip_height_m, "m")
        if not 0.0 < self.double_support_ratio < self.apex_time_ratio:
            raise ValidationError(
                "double_support_ratio (T_d/T_c)",
                self.double_support_ratio,
                f"in (0, apex_time_ratio = {self.apex_time_ratio}): T_d must end before T_m",
            )
        if not self.double_support_ratio < self.apex_time_ratio < 1.0:
            raise ValidationError(
                "apex_time_ratio (T_m/T_c)",
                self.apex_time_ratio,
                f"in (double_support_ratio = {self.double_support_ratio}, 1): T_m before T_c",
            )
        if not 0.0 < self.apex_forward_ratio < 2.0:
            raise ValidationError(
                "apex_forward_ratio (l_ao/D_s)", self.apex_forward_ratio, "in (0, 2)"
            )
        if not -1.0 < self.hip_ratio_min <= 0.0:
            raise ValidationError("hip_ratio_min", self.hip_ratio_min, "in (-1, 0]")
        low = self.hip_ratio_min
        for name in ("x_sd_ratio", "x_ed_ratio"):
            if not low <= getattr(self, name) < 1.0:
                raise ValidationError(f"{name} (/D_s)", getattr(self, name), f"in [{low:g}, 1)")
        if self.x_sd_ratio + self.x_ed_ratio < 0.0:
            raise ValidationError(
                "x_sd_ratio + x_ed_ratio",
                self.x_sd_ratio + self.x_ed_ratio,
                ">= 0: the hip moves forward over the stance foot in single support",
            )
        for name, value in (
            ("toe_off_angle (θ_b)", self.toe_off_angle_rad),
            ("heel_strike_angle (θ_f)", self.heel_strike_angle_rad),
        ):
            if not 0.0 < value < math.pi / 2:
                raise ValidationError(name, f"{math.degrees(value):g} deg", "in (0, 90) deg")
        if self.foot_spline not in ("cubic", "quintic"):
            raise ValidationError("foot_spline", self.foot_spline, "'cubic' or 'quintic'")
        if not abs(self.trunk_pitch_rad) < math.pi / 2:
            raise ValidationError(
                "trunk_pitch", f"{math.degrees(self.trunk_pitch_rad):g} deg", "in (-90, 90) deg"
            )

    @property
    def double_support_s(self) -> float:
        """T_d in [s]."""
        return self.double_support_ratio * self.period_s

    @property
    def apex_time_s(self) -> float:
        """T_m in [s]."""
        return self.apex_time_ratio * self.period_s

    @property
    def duration_s(self) -> float:
        """Length of the whole walk in [s]: K·T_c + T_d."""
        return self.steps * self.period_s + self.double_support_s

    @property
    def samples(self) -> int:
        """Number of samples of the pattern: t = 0, 1/rate, … up to :attr:`duration_s`."""
        return math.floor(self.duration_s * self.rate_hz + 1e-9) + 1

    def with_options(self, **options: Any) -> Any:
        """A copy with some fields replaced (validated again), of the same class.

        Args:
            options: Field values to replace (``steps=4``, ``period_s=0.8``, …).
        """
        return replace(self, **options)


def _positive(name: str, value: float, unit: str) -> None:
    if not value > 0.0 or not math.isfinite(value):
        raise ValidationError(name, value, f"a finite number > 0 {unit}")


@dataclass(frozen=True)
class FootKnots:
    """The constraint points of one foot's motion in one step (eqs. 4.13-4.15).

    Attributes:
        step: Step number k (1-based).
        foot: ``"right"`` or ``"left"``.
        t_s: The five knot times of x and z in [s]: lift-off start, toe-off, apex, heel
            strike, flat. The pitch uses the same times less the apex.
        x_m: Ankle x at the knots in [m].
        z_m: Ankle z at the knots in [m].
        pitch_rad: Foot pitch at the four pitch knots in [rad].
    """

    step: int
    foot: str
    t_s: Array
    x_m: Array
    z_m: Array
    pitch_rad: Array

    @property
    def pitch_t_s(self) -> Array:
        """Times of the pitch knots (all but the apex) in [s]."""
        return self.t_s[[0, 1, 3, 4]]


@dataclass(frozen=True)
class PlanarPattern:
    """A planned walk in task space, sampled uniformly.

    Attributes:
        t: Sample times in [s], shape (n,).
        pose: Positions and pitches.
        velocity: Their time derivatives.
        acceleration: Their second time derivatives.
        foot_knots: Every step's foot constraint points.
        hip_knot_t_s: Times of the hip's constraint points in [s].
        hip_knot_x_m: Hip x at those times in [m].
        splines: The piecewise polynomials sampled, keyed ``hip_x``, ``right_x``, ``right_z``,
            ``right_pitch`` and the same for ``left``: evaluate or differentiate at any time.
        gait: The parameters it was planned with.
    """

    t: Array
    pose: PlanarPose
    velocity: PlanarPose
    acceleration: PlanarPose
    foot_knots: tuple[FootKnots, ...]
    hip_knot_t_s: Array
    hip_knot_x_m: Array
    splines: dict[str, PPoly]
    gait: PlanarGait

    def pose_at(self, t_s: Array, nu: int = 0) -> PlanarPose:
        """Pose (or its ``nu``-th derivative) at arbitrary times.

        Args:
            t_s: Times in [s], shape (n,).
            nu: Order of the time derivative (0 pose, 1 velocity, 2 acceleration).
        """
        return evaluate_pose(
            self.splines, self.gait.hip_height_m, t_s, nu, self.gait.trunk_pitch_rad
        )


def _foot_motion(
    feet: FootGeometry, gait: PlanarGait, step: int, start_m: float, end_m: float
) -> FootKnots:
    """Knots of a foot moving from ``start_m`` to ``end_m`` during step ``step``."""
    t_k = (step - 1) * gait.period_s
    td, tm, tc = gait.double_support_s, gait.apex_time_s, gait.period_s
    tb, tf = gait.toe_off_angle_rad, gait.heel_strike_angle_rad
    stride = end_m - start_m
    apex_forward = gait.apex_forward_ratio * stride / 2.0  # l_ao of a 2·D_s stride, scaled
    times = t_k + np.array([0.0, td, tm, tc, tc + td])
    # eq. (4.14), toe-off about the toe and heel strike about the heel (θ_f, see module doc).
    x = np.array(
        [
            start_m,
            start_m + feet.l_an * math.sin(tb) + feet.l_af * (1 - math.cos(tb)),
            start_m + apex_forward,
            end_m - feet.l_an * math.sin(tf) - feet.l_ab * (1 - math.cos(tf)),
            end_m,
        ]
    )
    # eq. (4.15)
    z = np.array(
        [
            feet.l_an,
            feet.l_af * math.sin(tb) + feet.l_an * math.cos(tb),
            gait.apex_height_m,
            feet.l_ab * math.sin(tf) + feet.l_an * math.cos(tf),
            feet.l_an,
        ]
    )
    pitch = np.array([0.0, tb, -tf, 0.0])  # eq. (4.13) as signed pitches
    return FootKnots(step, "right" if step % 2 else "left", times, x, z, pitch)


def _motion_splines(gait: PlanarGait, motions: list[FootKnots]) -> list[tuple[PPoly, PPoly, PPoly]]:
    """(x, z, pitch) splines of each motion; all share the knot times relative to lift-off."""
    fit = spline.clamped_spline if gait.foot_spline == "cubic" else spline.quintic_clamped_spline
    t_rel = motions[0].t_s - motions[0].t_s[0]
    positions = spline.split(
        fit(t_rel, np.column_stack([m.x_m for m in motions] + [m.z_m for m in motions]))
    )
    pitches = spline.split(
        fit(t_rel[[0, 1, 3, 4]], np.column_stack([m.pitch_rad for m in motions]))
    )
    count = len(motions)
    return [
        (
            spline.shifted(positions[i], float(m.t_s[0])),
            spline.shifted(positions[count + i], float(m.t_s[0])),
            spline.shifted(pitches[i], float(m.t_s[0])),
        )
        for i, m in enumerate(motions)
    ]


def _foot_splines(
    feet: FootGeometry,
    gait: PlanarGait,
    motions: list[FootKnots],
    fitted: list[tuple[PPoly, PPoly, PPoly]],
    start_m: float,
) -> tuple[PPoly, PPoly, PPoly]:
    """x, z and pitch of one foot over the whole walk: rest, motion, rest, motion, …."""
    pieces: tuple[list[PPoly], list[PPoly], list[PPoly]] = ([], [], [])
    now, x_rest = 0.0, start_m

    def rest(until: float) -> None:
        for piece, value in zip(pieces, (x_rest, feet.l_an, 0.0), strict=True):
            piece.append(spline.constant(now, until, value))

    for motion, polys in zip(motions, fitted, strict=True):
        if motion.t_s[0] > now:
            rest(float(motion.t_s[0]))
        for piece, poly in zip(pieces, polys, strict=True):
            piece.append(poly)
        now, x_rest = float(motion.t_s[-1]), float(motion.x_m[-1])
    if gait.duration_s > now:
        rest(gait.duration_s)
    x, z, pitch = (spline.concatenate(piece) for piece in pieces)
    return x, z, pitch


def _hip_spline(gait: PlanarGait) -> tuple[PPoly, Array, Array]:
    """Hip x over the whole walk, and its knots (eqs. 4.25-4.26 plus start and stop blends)."""
    ds, tc, td = gait.step_length_m, gait.period_s, gait.double_support_s
    x_sd, x_ed = gait.x_sd_ratio * ds, gait.x_ed_ratio * ds
    # One periodic cycle starting at t = 0 with the stance ankle of the previous step at 0.
    cycle = spline.drifting_periodic_spline([0.0, td, tc], [x_ed, ds - x_sd, ds + x_ed])
    state = [float(cycle(0.0, nu)) for nu in range(3)]
    k_steps = gait.steps
    blend = spline.hermite_quintic_closed if gait.closed_form_blends else spline.hermite_quintic
    pieces = [blend(0.0, tc, [0.0, 0.0, 0.0], state)]
    knot_t, knot_x = [0.0], [0.0]
    for k in range(2, k_steps):  # steps 2 … K-1: the thesis' periodic hip, shifted
        t_k, shift = (k - 1) * tc, (k - 2) * ds
        piece = PPoly.construct_fast(cycle.c.copy(), cycle.x + t_k)
        piece.c[-1] += shift
        pieces.append(piece)
        knot_t += [t_k, t_k + td]
        knot_x += [shift + x_ed, shift + ds - x_sd]
    t_last = (k_steps - 1) * tc
    end_state = [(k_steps - 2) * ds + state[0], state[1], state[2]]
    pieces.append(blend(t_last, gait.duration_s, end_state, [(k_steps - 1) * ds, 0.0, 0.0]))
    knot_t += [t_last, gait.duration_s]
    knot_x += [end_state[0], (k_steps - 1) * ds]
    return spline.concatenate(pieces), np.array(knot_t), np.array(knot_x)


def _landings(gait: PlanarGait) -> list[tuple[float, float]]:
    """(lift-off x, landing x) of the moving foot in each step, in [m]."""
    ds, k_steps = gait.step_length_m, gait.steps
    moves = [(0.0, ds)]
    moves += [((k - 2) * ds, k * ds) for k in range(2, k_steps)]
    moves.append(((k_steps - 2) * ds, (k_steps - 1) * ds))
    return moves


def evaluate_pose(
    splines: dict[str, PPoly],
    hip_height_m: float,
    t_s: Array,
    nu: int = 0,
    trunk_pitch_rad: float = 0.0,
) -> PlanarPose:
    """The pattern's pose (``nu = 0``) or its ``nu``-th time derivative at any times.

    Args:
        splines: :attr:`PlanarPattern.splines`.
        hip_height_m: Constant hip height in [m].
        t_s: Times in [s], shape (n,).
        nu: Order of the time derivative.
        trunk_pitch_rad: Constant trunk pitch in [rad].
    """
    t_s = np.asarray(t_s, dtype=float)
    values = {name: poly(t_s, nu) for name, poly in splines.items()}
    n = t_s.shape[0]
    trunk = np.zeros(n) if nu or trunk_pitch_rad == 0.0 else np.full(n, trunk_pitch_rad)
    return PlanarPose(
        hip_xz=np.column_stack([values["hip_x"], np.full(n, hip_height_m if nu == 0 else 0.0)]),
        trunk_pitch=trunk,
        right_ankle_xz=np.column_stack([values["right_x"], values["right_z"]]),
        right_foot_pitch=values["right_pitch"],
        left_ankle_xz=np.column_stack([values["left_x"], values["left_z"]]),
        left_foot_pitch=values["left_pitch"],
    )


def plan_pattern(feet: FootGeometry, gait: PlanarGait) -> PlanarPattern:
    """Plan both feet and the hip for a walk of ``gait.steps`` steps.

    Args:
        feet: The feet's geometry (any object with ``l_an``, ``l_af``, ``l_ab`` in [m]).
        gait: Gait parameters.

    Returns:
        The pattern sampled at ``gait.rate_hz`` from 0 to the end of the walk.
    """
    motions = [
        _foot_motion(feet, gait, step, start, end)
        for step, (start, end) in enumerate(_landings(gait), start=1)
    ]
    fitted = _motion_splines(gait, motions)

    def foot(name: str) -> tuple[PPoly, PPoly, PPoly]:
        chosen = [i for i, m in enumerate(motions) if m.foot == name]
        return _foot_splines(
            feet, gait, [motions[i] for i in chosen], [fitted[i] for i in chosen], 0.0
        )

    right, left = foot("right"), foot("left")
    hip_x, hip_t, hip_xs = _hip_spline(gait)
    n = gait.samples
    t = np.arange(n) / gait.rate_hz
    splines = {
        "hip_x": hip_x,
        "right_x": right[0],
        "right_z": right[1],
        "right_pitch": right[2],
        "left_x": left[0],
        "left_z": left[1],
        "left_pitch": left[2],
    }
    height, trunk = gait.hip_height_m, gait.trunk_pitch_rad
    return PlanarPattern(
        t=t,
        pose=evaluate_pose(splines, height, t, 0, trunk),
        velocity=evaluate_pose(splines, height, t, 1, trunk),
        acceleration=evaluate_pose(splines, height, t, 2, trunk),
        foot_knots=tuple(motions),
        hip_knot_t_s=hip_t,
        hip_knot_x_m=hip_xs,
        splines=splines,
        gait=gait,
    )


def with_hip_ratios(pattern: PlanarPattern, x_sd_ratio: float, x_ed_ratio: float) -> PlanarPattern:
    """The same pattern with the hip's x_sd, x_ed changed (and the gait's ``hip_ratio_min``
    lowered to them where needed): the feet's splines are kept.

    The same as :func:`plan_pattern` with the new ratios (the feet do not depend on them),
    for searches over the hip that plan many.

    Args:
        pattern: A planned pattern.
        x_sd_ratio: The new x_sd / D_s.
        x_ed_ratio: The new x_ed / D_s.
    """
    low = min(pattern.gait.hip_ratio_min, x_sd_ratio, x_ed_ratio)
    gait = pattern.gait.with_options(
        x_sd_ratio=x_sd_ratio, x_ed_ratio=x_ed_ratio, hip_ratio_min=low
    )
    hip_x, hip_t, hip_xs = _hip_spline(gait)
    splines = {**pattern.splines, "hip_x": hip_x}
    t, height = pattern.t, gait.hip_height_m
    hip = [hip_x(t, nu) for nu in range(3)]
    poses = [
        replace(
            pose,
            hip_xz=np.column_stack([hip[nu], np.full(t.shape[0], height if nu == 0 else 0.0)]),
        )
        for nu, pose in enumerate((pattern.pose, pattern.velocity, pattern.acceleration))
    ]
    return replace(
        pattern,
        pose=poses[0],
        velocity=poses[1],
        acceleration=poses[2],
        hip_knot_t_s=hip_t,
        hip_knot_x_m=hip_xs,
        splines=splines,
        gait=gait,
    )


def sole_points(feet: FootGeometry, ankle_xz: Array, pitch: Array) -> tuple[Array, Array]:
    """World (x, z) of the toe and the heel of a foot, each (n, 2) in [m].

    Args:
        feet: The feet's geometry.
        ankle_xz: Ankle positions in [m], shape (n, 2).
        pitch: Foot pitches in [rad], shape (n,).
    """
    cos, sin = np.cos(pitch)[:, None], np.sin(pitch)[:, None]

    def point(forward_m: float) -> Array:
        # A point (forward, -l_an) of the foot, turned by the pitch about +y.
        local = np.array([forward_m, -feet.l_an])
        turned: Array = np.hstack(
            [local[0] * cos + local[1] * sin, -local[0] * sin + local[1] * cos]
        )
        return ankle_xz + turned

    return point(feet.l_af), point(-feet.l_ab)


def longest_step_m(
    feet: FootGeometry, gait: PlanarGait, reach: Callable[[PlanarPattern], object]
) -> float:
    """Longest step the legs reach for otherwise equal parameters, by bisection, in [m].

    Args:
        feet: The feet's geometry.
        gait: The gait whose step is too long.
        reach: The legs' inverse kinematics of a pattern; raises :class:`UnreachableError`
            where a leg cannot reach.
    """
    coarse = gait.with_options(rate_hz=min(gait.rate_hz, 200.0))
    low, high = 0.0, gait.step_length_m
    for _ in range(30):
        middle = 0.5 * (low + high)
        try:
            reach(plan_pattern(feet, coarse.with_options(step_length_m=middle)))
        except UnreachableError:
            high = middle
        else:
            low = middle
    return low


def step_too_long(
    feet: FootGeometry,
    gait: PlanarGait,
    reach: Callable[[PlanarPattern], object],
    error: UnreachableError,
) -> Exception:
    """The error of a step the legs cannot reach: the longest step that fits, named.

    Args:
        feet: The robot's feet.
        gait: The gait whose step is too long.
        reach: The legs' IK of a pattern; raises :class:`UnreachableError` out of reach.
        error: The IK's error on ``gait``.

    Returns:
        A :class:`ValidationError` on ``step_length``, or ``error`` itself where even the
        shortest step is out of reach (the hip is too high).
    """
    longest = longest_step_m(feet, gait, reach)
    if longest <= 1e-6:
        return error
    return ValidationError(
        "step_length",
        gait.step_length_m,
        f"at most {math.floor(longest * 1e4) / 1e4:.4f} m for these legs at hip height "
        f"{gait.hip_height_m:g} m ({error})",
    )
