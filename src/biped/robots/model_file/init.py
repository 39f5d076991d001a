"""A robot file written from a URDF or MJCF alone (``biped robot init``).

:func:`draft_robot_file` reads the model (:func:`biped.robots.model_file.survey.survey_model`:
trunk, base, legs and their joints' roles, feet), then chooses every value a walk needs, each
with its reason, which the file carries as the entry's ``source``:

- the sole of each foot: the footprint of its collision geometry seen from above, clipped to
  :data:`biped.robots.model_file.check.TORQUE_SHARE` of what the ankle pitch motor can hold
  (the centre of pressure of the whole robot on one foot lies at most ``τ / (m g)`` from the
  ankle), its underside where the geometry's is;
- the drives: the model's effort limits (URDF) or its motors' gear times control range
  (MJCF); gains from each joint's inertia at the control rate (below);
- the walk: step length, foot lift from the leg's length, step period from the pendulum of
  the COM (or hip) height, double support a fifth of it; then the standing height (and, for a
  planar robot, the trunk's lean; for a 3D one the ZMP's inset) chosen among a few candidates,
  each planned by ``biped gait file``'s planners and checked against the torque limits and
  joint ranges (:func:`biped.robots.model_file.check.check_robot`): the candidate with the
  most ZMP margin and range clearance, up to :data:`GOOD_MARGIN_M` and
  :data:`GOOD_CLEARANCE_RAD`, whose feed-forward stays within the torque share;
- the balance stabilizer on for a 3D robot, its ankle the leg's ankle joints.

Gains: a joint PD at the control period ``dt`` on the inertia ``I`` it moves (the joint-space
inertia of the standing pose, the swinging leg's, the least it sees) is the recursion
``z² - (2 - a - b) z + (1 - a) = 0`` with ``a = kd dt / I`` and ``b = kp dt² / I``, stable for
``a < 2`` and ``b < 4 - 2a``. ``kp`` is the strongest leg motor's limit over
:data:`SATURATION_ERROR_RAD` (the error that saturates it, so that the load a motor can carry
moves its joint at most that far), at most :data:`B_MAX` ``I / dt²``; ``kd`` gives the damping
ratio :data:`DAMPING_RATIO`, at most :data:`A_MAX` ``I / dt``. Both bounds sit well inside the
stable region, and the PD is stable at any inertia above ``I`` (the stance leg's).
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import math
import re
import sys
import tempfile
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from biped.errors import BipedError, ValidationError
from biped.robots.model_file.check import TORQUE_SHARE, CheckResult, JointNeed, check_robot
from biped.robots.model_file.description import load_description
from biped.robots.model_file.file_robot import FileRobot
from biped.robots.model_file.survey import LegSurvey, ModelSurvey, SurveyError, survey_model

__all__ = [
    "A_MAX",
    "B_MAX",
    "DERIVATIVE_TIME_S",
    "GOOD_CLEARANCE_RAD",
    "GOOD_MARGIN_M",
    "SATURATION_ERROR_RAD",
    "Draft",
    "NoWalkFitsError",
    "draft_robot_file",
    "pd_spectral_radius",
    "robot_name",
]

SATURATION_ERROR_RAD = math.radians(5.0)
"""Joint error at which the strongest leg motor's PD reaches its limit [rad]."""
B_MAX = 0.35
"""Largest ``kp dt² / I`` (the stable region ends at 4 - 2a)."""
A_MAX = 0.5
"""Largest ``kd dt / I`` (the stable region ends at 2)."""
LOAD_ERROR_RAD = math.radians(2.5)
"""Joint error at which the PD alone gives the plan's largest feed-forward torque [rad]: the
stance leg then gives at most a few degrees where the feed-forward misses its load."""
DERIVATIVE_TIME_S = 0.013
"""The PD's derivative time ``kd / kp`` [s]: short against a step, long against the period; a
damping ratio set on the swinging leg's inertia instead gives the hip tens of N·m·s/rad, and
the landing's velocity spikes then saturate its motor."""
GOOD_MARGIN_M = 0.02
"""A plan's ZMP margin counted in a candidate's favour up to this [m]."""
GOOD_CLEARANCE_RAD = math.radians(3.0)
"""A plan's clearance from the joint limits counted in a candidate's favour up to this [rad]."""
SIDE_MARGIN_M = 0.02
"""Least width of sole beyond a 3D walk's inset ZMP, towards the other foot [m]."""
SOLE_THICKNESS_M = 0.02
"""Thickness of the sole box the loader adds [m] (its underside is the geometry's)."""
PLAN_STEPS = 4
"""Steps of each candidate's plan (two swings, a half step out and a closing half step)."""

_NAME = re.compile(r"[^a-z0-9_]+")

_Drives = dict[str, tuple[float, float, str, str]]
"""Leg joint (or ``"*"``, the legs' common) -> kp, kd and their reasons."""


@dataclass(frozen=True)
class Draft:
    """A robot file written from a model.

    Attributes:
        text: The robot file (TOML).
        name: The robot's name.
        check: The chosen walk checked against the robot.
        tried: Each candidate walk tried: its settings and what its plan gave, one line each.
    """

    text: str
    name: str
    check: CheckResult
    tried: tuple[str, ...]


def pd_spectral_radius(a: float, b: float) -> float:
    """Largest root magnitude of the joint PD's recursion (module notes); < 1 is stable.

    Args:
        a: ``kd dt / I``.
        b: ``kp dt² / I``.
    """
    roots = np.roots([1.0, -(2.0 - a - b), 1.0 - a])
    return float(np.abs(roots).max())


def _q(value: float, unit: str, reason: str, digits: int = 4) -> str:
    number = f"{round(value, digits):g}"
    return f"{{ value = {number}, unit = {json.dumps(unit)}, source = {json.dumps(reason)} }}"


def robot_name(path: Path) -> str:
    name = _NAME.sub("_", path.stem.lower()).strip("_")
    if not name or not name[0].isalpha():
        name = f"robot_{name}"
    return name[:40]


def model_entry(model: Path, robot_file: Path) -> str:
    """The robot file's ``model``: ``{ package, path }`` inside an installed package, else
    the path relative to the robot file."""
    model = model.resolve()
    for entry in sys.path:
        if not entry:
            continue
        root = Path(entry).resolve()
        if root not in model.parents:
            continue
        inside = model.relative_to(root)
        package = inside.parts[0]
        spec = (
            importlib.util.find_spec(package) if re.fullmatch(r"[a-z][a-z0-9_]*", package) else None
        )
        if (
            spec is not None
            and spec.origin is not None
            and Path(spec.origin).parent == root / package
        ):
            rest = Path(*inside.parts[1:]).as_posix()
            return f"{{ package = {json.dumps(package)}, path = {json.dumps(rest)} }}"
    relative = Path(_relpath(model, robot_file.resolve().parent))
    return json.dumps(relative.as_posix())


def _relpath(path: Path, start: Path) -> str:
    import os

    return os.path.relpath(path, start)


@dataclass(frozen=True)
class _Walk:
    """One candidate walk."""

    com_height_m: float
    step_length_m: float
    step_period_s: float
    double_support_s: float
    foot_lift_m: float
    trunk_pitch_rad: float = 0.0
    zmp_inset_m: float = 0.0
    foot_angle_rad: float = 0.0


def _sole(leg: LegSurvey, budget_m: float, inset_m: float) -> tuple[list[float], list[float], str]:
    """Size and centre of a foot's sole box (in its body's frame) and the reason.

    Args:
        leg: The leg.
        budget_m: How far from the ankle its motor can hold the centre of pressure [m].
        inset_m: The 3D walk's ZMP inset [m]: the sole reaches at least
            :data:`SIDE_MARGIN_M` beyond it on both sides of the ankle.
    """
    foot = leg.foot
    ankle = foot.ankle_m
    x0, x1 = foot.lower_m[0], foot.upper_m[0]
    y0, y1 = foot.lower_m[1], foot.upper_m[1]
    clipped = []
    if x1 - ankle[0] > budget_m:
        x1 = ankle[0] + budget_m
        clipped.append("toe")
    if ankle[0] - x0 > budget_m:
        x0 = ankle[0] - budget_m
        clipped.append("heel")
    need = min(inset_m + SIDE_MARGIN_M, budget_m) if inset_m > 0.0 else 0.0
    widened = need > min(ankle[1] - y0, y1 - ankle[1]) + 1e-9
    if widened:
        y0, y1 = min(y0, ankle[1] - need), max(y1, ankle[1] + need)
    bottom = foot.lower_m[2]
    size = [x1 - x0, y1 - y0, SOLE_THICKNESS_M]
    pos = [(x0 + x1) / 2, (y0 + y1) / 2, bottom + SOLE_THICKNESS_M / 2]
    reason = (
        f"the footprint of {', '.join(foot.geoms)} seen from above "
        f"({foot.upper_m[0] - foot.lower_m[0]:.3f} x {foot.upper_m[1] - foot.lower_m[1]:.3f} m, "
        f"{ankle[0] - foot.lower_m[0]:.3f} m behind to {foot.upper_m[0] - ankle[0]:.3f} m ahead "
        f"of the ankle), its underside {ankle[2] - bottom:.3f} m below the ankle"
    )
    if clipped:
        reason += (
            f"; {' and '.join(clipped)} clipped to {budget_m:.3f} m from the ankle: "
            f"{100 * TORQUE_SHARE:.0f} % of the ankle pitch motor's torque holds the whole robot's "
            "weight there, no further"
        )
    if widened:
        reason += (
            f"; widened to {y1 - y0:.3f} m, {need:.3f} m each side of the ankle, so that the "
            f"ZMP {inset_m:.3f} m inside the ankle ([walk] zmp_inset) stays "
            f"{SIDE_MARGIN_M:.3f} m inside the sole (the verdict asks 5 mm; the stabilizer "
            "shifts the centre of pressure)"
        )
    return [round(v, 4) for v in size], [round(v, 4) for v in pos], reason


def _leg_length_m(leg: LegSurvey) -> float:
    """Hip pitch to ankle, plus the ankle's height over the sole [m]."""
    hip = np.array(next(j for j in leg.joints if j.role == "hip_pitch").anchor_m)
    ankle = np.array(leg.ankle_m)
    return float(np.linalg.norm(hip - ankle) + (ankle[2] - leg.sole_z_m))


def _limits(survey: ModelSurvey) -> tuple[dict[str, float], str | None]:
    """Each leg joint's torque limit and, for an MJCF's motors, the [drive] torque_limit line."""
    joints = [j for leg in survey.legs for j in leg.joints]
    if all(j.effort_nm is not None for j in joints):
        return {j.name: float(j.effort_nm or 0.0) for j in joints}, None
    if all(j.gear_nm is not None for j in joints):
        gears = {j.name: float(j.gear_nm or 0.0) for j in joints}
        values = set(round(v, 6) for v in gears.values())
        if len(values) == 1:
            value = next(iter(values))
            return gears, _q(
                value, "N*m", f"init: the model's motors, gear times control range, {value:g} N*m"
            )
        return gears, "per-joint"
    missing = next(j.name for j in joints if j.effort_nm is None and j.gear_nm is None)
    raise SurveyError(
        f"the torque limit of {missing}",
        "the model gives it no effort limit and no motor",
        f'[drive.{missing}] torque_limit = {{ value = ..., unit = "N*m" }}',
    )


def _text(
    survey: ModelSurvey,
    name: str,
    model: str,
    walk: _Walk,
    walk_reasons: dict[str, str],
    drives: _Drives,
    limits: tuple[dict[str, float], str | None],
    soles: tuple[tuple[list[float], list[float], str], ...],
    posture: dict[str, tuple[float, str]],
) -> str:
    right, left = survey.legs
    kind = "planar" if survey.planar else "3D"
    lines = [
        f"# Written by biped robot init from {survey.path.name} alone: a {kind} biped of "
        f"{survey.mass_kg:.1f} kg.",
        "# Every value below says why it was chosen (its source); biped robot check FILE prints",
        "# what the walk needs of each joint and where it is short.",
        "",
        "[robot]",
        f"name = {json.dumps(name)}",
        f"title = {json.dumps(f'{survey.path.stem}: {kind}, {len(right.joints)} joints a leg')}",
        f"source = {json.dumps(f'{survey.path.name}, read by biped robot init')}",
        f"model = {model}",
        f"planar = {'true' if survey.planar else 'false'}",
        "",
        "[trunk]",
        f"body = {json.dumps(survey.trunk)}"
        + (
            f"  # its {', '.join(survey.base_joints)} joints are the base"
            if survey.base_joints
            else "  # the world's child with the most bodies below it; the loader adds the base"
        ),
        "",
        "[legs]",
        "# Each leg's hinges from the trunk down to its foot (the body of its lowest collision",
        "# geometry); the roles from each axis (x roll, y pitch, z yaw) and place (above or below",
        "# the knee, the middle pitch):",
    ]
    for leg in survey.legs:
        roles = ", ".join(f"{j.name} {j.role.replace('_', ' ')}" for j in leg.joints)
        lines += _comment(f"{leg.side}: {roles}", "#   ")
    for leg in survey.legs:
        names = ", ".join(json.dumps(n) for n in leg.names)
        lines.append(f"{leg.side} = [{names}]")
    for leg, (size, pos, reason) in zip(survey.legs, soles, strict=True):
        lines += [
            "",
            f"[feet.{leg.side}]",
            *_comment(f"{reason[0].upper()}{reason[1:]}."),
            f"box = {{ body = {json.dumps(leg.foot.body)}, size = {size}, pos = {pos} }}",
        ]
    lines += ["", "[drive]"]
    torque, line = limits
    if line is None:
        span = f"{min(torque.values()):g}-{max(torque.values()):g}"
        lines.append(f"# No torque_limit: each joint's effort limit in the model ({span} N*m).")
    elif line == "per-joint":
        lines.append("# The model's motors differ: each joint's torque_limit is below.")
    else:
        lines.append(f"torque_limit = {line}")
    base_kp, base_kd, kp_reason, kd_reason = drives["*"]
    lines.append(f"kp = {_q(base_kp, 'N*m/rad', kp_reason, 1)}")
    lines.append(f"kd = {_q(base_kd, 'N*m*s/rad', kd_reason, 2)}")
    for joint in (*right.names, *left.names):
        kp, kd, kp_why, kd_why = drives[joint]
        per_joint_limit = line == "per-joint"
        if (kp, kd) == (base_kp, base_kd) and not per_joint_limit:
            continue
        lines += ["", f"[drive.{joint}]"]
        if per_joint_limit:
            lines.append(
                "torque_limit = "
                + _q(torque[joint], "N*m", "init: its motor, gear times control range")
            )
        if (kp, kd) != (base_kp, base_kd):
            lines.append(f"kp = {_q(kp, 'N*m/rad', kp_why, 1)}")
            lines.append(f"kd = {_q(kd, 'N*m*s/rad', kd_why, 2)}")
    if posture:
        lines += ["", "[posture]", "# Joints that are not a leg's whose 0 is outside their range."]
        for joint, (value, why) in posture.items():
            lines.append(f"{joint} = {_q(value, 'rad', why)}")
    lines += ["", "[walk]"]
    entries = [
        ("com_height", walk.com_height_m, "m"),
        ("step_length", walk.step_length_m, "m"),
        ("step_period", walk.step_period_s, "s"),
        ("double_support", walk.double_support_s, "s"),
        ("foot_lift", walk.foot_lift_m, "m"),
    ]
    if survey.planar:
        entries.append(("trunk_pitch", math.degrees(walk.trunk_pitch_rad), "deg"))
        entries.append(("toe_off_angle", math.degrees(walk.foot_angle_rad), "deg"))
        entries.append(("heel_strike_angle", math.degrees(walk.foot_angle_rad), "deg"))
    else:
        entries.append(("zmp_inset", walk.zmp_inset_m, "m"))
    for key, value, unit in entries:
        lines.append(f"{key} = {_q(value, unit, walk_reasons[key])}")
    if not survey.planar:
        ankles = sum(1 for j in right.joints if j.role.startswith("ankle"))
        lines += [
            "",
            "[stabilizer]",
            "# A 3D robot's whole body sways on its ankles' PD; the balance stabilizer",
            "# (biped.control.stabilizer) feeds the DCM error back through the stance ankles. Its",
            "# gains left out take model_file.toml's.",
            "enabled = true",
            "ankle_joints = "
            + _q(ankles, "count", f"init: each leg ends in {ankles} ankle joints"),
        ]
    return "\n".join(lines) + "\n"


def _comment(text: str, prefix: str = "# ") -> list[str]:
    """A comment wrapped at 95 columns."""
    return textwrap.wrap(text, 95, initial_indent=prefix, subsequent_indent=prefix)


def _posture(survey: ModelSurvey) -> dict[str, tuple[float, str]]:
    out = {}
    for joint, low, high in survey.held:
        if low < high and not low <= 0.0 <= high:
            out[joint] = ((low + high) / 2, "init: the middle of its range, which excludes 0")
    return out


def _candidates(survey: ModelSurvey, leg_m: float) -> list[tuple[_Walk, dict[str, str]]]:
    """The walks to plan, in the order preferred when they score alike.

    The step is 15 % of the leg, the lift 6 %; the period ``pi sqrt(h / g)`` (half the swing of
    a pendulum as long as the height ``h``), for a 3D robot also 0.1 s and 0.2 s shorter (its
    COM sways less sideways); double support a fifth of it. The height: the hip (planar) or
    the COM (3D) 4-8 % (planar) or 8-12 % (3D) of the leg below the straight legs'; a planar
    trunk upright or leaning, a 3D walk's ZMP 0-30 mm inside the ankles.
    """
    g = 9.81
    right = survey.legs[0]
    step = round(0.15 * leg_m, 2)
    lift = max(0.02, round(0.06 * leg_m, 2))
    out = []
    if survey.planar:
        hip_z = next(j for j in right.joints if j.role == "hip_pitch").anchor_m[2]
        straight = hip_z - right.sole_z_m
        toe = right.foot.upper_m[0] - right.foot.ankle_m[0]
        angle = min(math.radians(15.0), math.asin(min(1.0, 0.02 / max(toe, 0.02))))
        angle = math.radians(round(math.degrees(angle)))
        pitches = (0.0, -10.0, -20.0, -30.0, -35.0, -40.0, 10.0)
        for pitch_deg, drop in itertools.product(pitches, (0.04, 0.06, 0.08)):
            height = round(straight - drop * leg_m, 3)
            period = round(math.pi * math.sqrt(height / g), 1)
            double = round(0.2 * period / 0.05) * 0.05
            walk = _Walk(height, step, period, double, lift, math.radians(pitch_deg), 0.0, angle)
            reasons = {
                "com_height": f"init: the hip {drop * leg_m:.3f} m ({100 * drop:.0f} % of the "
                f"{leg_m:.3f} m leg) below its straight-leg height {straight:.3f} m, knees bent",
                "step_period": "init: pi sqrt(h / g) for the hip height h",
                "trunk_pitch": "init: the lean that planned with the most margin and joint "
                f"clearance ({pitch_deg:g} deg; > 0 leans forward)",
                "toe_off_angle": f"init: the ankle rises at most 2 cm on the {toe:.3f} m toe",
                "heel_strike_angle": "init: as toe_off_angle",
            }
            out.append((walk, reasons))
        return out
    straight = survey.com_m[2] - right.sole_z_m
    grid = itertools.product((0.08, 0.1, 0.12), (0.0, 0.1, 0.2), (0.0, 0.01, 0.02, 0.03))
    for drop, shorter, inset in grid:
        height = round(straight - drop * leg_m, 3)
        pendulum = round(math.pi * math.sqrt(height / g), 1)
        period = round(pendulum - shorter, 1)
        double = round(0.2 * period / 0.05) * 0.05
        walk = _Walk(height, step, period, double, lift, 0.0, inset)
        reasons = {
            "com_height": f"init: the whole-body COM {drop * leg_m:.3f} m ({100 * drop:.0f} % "
            f"of the {leg_m:.3f} m leg) below its straight-leg height {straight:.3f} m, knees bent",
            "step_period": f"init: pi sqrt(h / g) for the COM height h ({pendulum:g} s)"
            + (f", {shorter:g} s shorter: the COM sways less sideways" if shorter else ""),
            "zmp_inset": "init: the inset (towards the other foot) that planned with the most "
            "margin and hip clearance",
        }
        out.append((walk, reasons))
    return out


def _score(check: CheckResult) -> float:
    """How well a candidate's plan fits the robot (< 0: it does not)."""
    if check.error or not check.joints:
        return -1.0
    worst = max(need.torque_ratio for need in check.joints)
    clearance = min(need.range_clearance_rad for need in check.joints)
    if worst > TORQUE_SHARE or clearance < 0.0 or check.min_margin_m < 0.005:
        return -0.5
    return min(check.min_margin_m / GOOD_MARGIN_M, clearance / GOOD_CLEARANCE_RAD, 1.0)


def _describe(walk: _Walk, planar: bool, check: CheckResult) -> str:
    what = f"height {walk.com_height_m:.3f} m"
    what += (
        f", lean {math.degrees(walk.trunk_pitch_rad):g} deg"
        if planar
        else f", inset {1e3 * walk.zmp_inset_m:.0f} mm"
    )
    if check.error:
        return f"{what}: {check.error}"
    worst = check.worst
    assert worst is not None
    clearance = min(need.range_clearance_rad for need in check.joints)
    return (
        f"{what}: margin {1e3 * check.min_margin_m:.1f} mm, {worst.joint} at "
        f"{100 * worst.torque_ratio:.0f} % of its limit, {math.degrees(clearance):.1f} deg from a "
        "joint limit"
    )


def _gains(
    inertia: tuple[np.ndarray, float], joints: Sequence[str], worst: JointNeed, common: str
) -> _Drives:
    """Each leg joint's kp, kd and their reasons, and the legs' common ones under ``"*"``.

    Args:
        inertia: Each joint's joint-space inertia [kg·m²] and the control period [s].
        joints: The leg joints.
        worst: The planned walk's joint nearest its torque limit.
        common: The joint whose gains are the legs' common ones (the right knee).
    """
    moments, dt = inertia
    kp0 = worst.peak_torque_nm / LOAD_ERROR_RAD
    kp_why = (
        f"init: the plan's largest feed-forward torque, {worst.peak_torque_nm:.1f} N*m of "
        f"{worst.joint}, at {math.degrees(LOAD_ERROR_RAD):g} deg of error"
    )
    out: _Drives = {}
    for joint, i in zip(joints, moments, strict=True):
        kp = round(min(kp0, B_MAX * i / dt**2), 1)
        kd = round(min(kp * DERIVATIVE_TIME_S, A_MAX * i / dt), 2)
        a, b = kd * dt / i, kp * dt**2 / i
        zeta = kd / (2 * math.sqrt(kp * i))
        rho = pd_spectral_radius(a, b)
        on = f"on the swinging {i:.4g} kg*m^2 at dt = {1e3 * dt:g} ms"
        kp_reason = kp_why if kp == round(kp0, 1) else f"init: kp dt^2 / I = {B_MAX:g} {on}"
        why = (
            f"derivative time kd / kp = {1e3 * DERIVATIVE_TIME_S:g} ms"
            if kd == round(kp * DERIVATIVE_TIME_S, 2)
            else f"kd dt / I = {A_MAX:g}"
        )
        kd_reason = (
            f"init: {why}; {on} kd dt / I = {a:.2f}, kp dt^2 / I = {b:.3f}: the PD's roots at "
            f"{rho:.3f} (< 1), damping ratio {zeta:.2f}"
        )
        out[joint] = (kp, kd, kp_reason, kd_reason)
    # The legs' common gains: the knee's (a joint whose gains differ gets its own table).
    out["*"] = out[common]
    return out


def draft_robot_file(
    model_path: str | Path,
    out: Path,
    name: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> Draft:
    """Write a robot file's text from a model file alone (module notes).

    Args:
        model_path: The URDF or MJCF.
        out: Where the robot file will be written (its model entry is relative to it).
        name: The robot's name; None: from the model file's name.
        progress: Called with a line for each candidate walk planned.

    Raises:
        SurveyError: Something the model does not decide (the entry to write by hand).
        BipedError: No candidate walk plans within the robot's limits (each one's reason).
    """
    path = Path(model_path)
    if not path.is_file():
        raise ValidationError("MODEL", str(path), "an existing URDF or MJCF file")
    if path.suffix.lower() not in (".urdf", ".xml"):
        raise ValidationError("MODEL", str(path), "a .urdf or .xml (MJCF) file")
    survey = survey_model(path)
    called = name or robot_name(path)
    for leg in survey.legs:
        if not leg.foot.level:
            raise SurveyError(
                f"the {leg.side} sole",
                f"the foot body {leg.foot.body} is not level at the model's reference pose",
                f"[feet.{leg.side}] box = {{ body = ..., size = [...], pos = [...] }}",
            )
    limits = _limits(survey)
    torque = limits[0]
    ankle = survey.legs[0].role("ankle_pitch") or survey.legs[0].joints[-1]
    budget = TORQUE_SHARE * torque[ankle.name] / (survey.mass_kg * 9.81)
    posture = _posture(survey)
    leg_m = min(_leg_length_m(leg) for leg in survey.legs)
    placeholder = {j: (100.0, 1.0, "", "") for leg in survey.legs for j in leg.names} | {
        "*": (100.0, 1.0, "", "")
    }
    tried: list[str] = []
    tried_checks: list[tuple[_Walk, CheckResult]] = []
    best: tuple[float, _Walk, dict[str, str], CheckResult] | None = None
    with tempfile.TemporaryDirectory(prefix="biped-init-") as folder:
        trial = Path(folder) / "trial.toml"
        model_abs = json.dumps(str(path.resolve()))

        def write(walk: _Walk, reasons: dict[str, str], drives: _Drives, model: str) -> str:
            soles = tuple(_sole(leg, budget, walk.zmp_inset_m) for leg in survey.legs)
            return _text(survey, called, model, walk, reasons, drives, limits, soles, posture)

        for walk, reasons in _candidates(survey, leg_m):
            trial.write_text(
                write(walk, _walk_reasons(reasons, survey.planar), placeholder, model_abs)
            )
            try:
                robot = FileRobot(load_description(trial))
                result = check_robot(robot, robot.parameters(), {"steps": PLAN_STEPS})
            except BipedError as error:
                result = CheckResult(
                    called,
                    survey.planar,
                    survey.mass_kg,
                    (),
                    math.nan,
                    (math.nan, math.nan),
                    str(error),
                )
            line = _describe(walk, survey.planar, result)
            tried.append(line)
            tried_checks.append((walk, result))
            if progress is not None:
                progress(line)
            score = _score(result)
            if score > 0 and (best is None or score > best[0] + 1e-9):
                best = (score, walk, reasons, result)
            if best is not None and best[0] >= 1.0:
                break
        if best is None:
            raise _no_walk(called, survey.planar, tried_checks)
        _, walk, reasons, result = best
        reasons = _walk_reasons(reasons, survey.planar)
        reasons["com_height"] += (
            f"; planned with {_describe(walk, survey.planar, result).split(': ', 1)[1]}"
        )
        trial.write_text(write(walk, reasons, placeholder, model_abs))
        robot = FileRobot(load_description(trial))
        worst = result.worst
        assert worst is not None  # a plan that scored has its joints
        knee = survey.legs[0].role("knee")
        common = knee.name if knee is not None else robot.joints[0]
        drives = _gains(_inertia(robot), robot.joints, worst, common)
    text = write(walk, reasons, drives, model_entry(path, out))
    return Draft(text, called, result, tuple(tried))


class NoWalkFitsError(BipedError):
    """No candidate walk of ``biped robot init`` fits the robot.

    Attributes:
        robot: The robot's name.
        joint: The joint that decided it in the least demanding plan (None: nothing planned).
        peak_nm: Its planned feed-forward torque [N·m] (NaN: nothing planned).
        limit_nm: Its torque limit [N·m] (NaN: nothing planned).
    """

    def __init__(
        self,
        robot: str,
        message: str,
        joint: str | None = None,
        peak_nm: float = math.nan,
        limit_nm: float = math.nan,
    ) -> None:
        self.robot = robot
        self.joint = joint
        self.peak_nm = peak_nm
        self.limit_nm = limit_nm
        super().__init__(message)


def _no_walk(robot: str, planar: bool, tried: list[tuple[_Walk, CheckResult]]) -> NoWalkFitsError:
    """The error that names why no candidate fits: the least demanding plan's worst joint."""
    planned = [(walk, check) for walk, check in tried if not check.error and check.joints]
    if not planned:
        walk, check = tried[0]
        return NoWalkFitsError(
            robot,
            f"no walk of {robot} could be planned ({len(tried)} tried); the first "
            f"({_describe(walk, planar, check).split(': ', 1)[0]}): {check.error}",
        )
    walk, check = min(planned, key=lambda p: max(n.torque_ratio for n in p[1].joints))
    worst = check.worst
    assert worst is not None
    if worst.torque_ratio > TORQUE_SHARE:
        return NoWalkFitsError(
            robot,
            f"no walk of {robot} fits its motors: of {len(planned)} walks planned, the least "
            f"demanding ({_describe(walk, planar, check).split(': ', 1)[0]}, step "
            f"{walk.step_length_m:g} m in {walk.step_period_s:g} s) needs "
            f"{worst.peak_torque_nm:.1f} N*m of {worst.joint}, "
            f"{100 * worst.torque_ratio:.0f} % of its {worst.limit_nm:.1f} N*m limit (a plan "
            f"may take {100 * TORQUE_SHARE:.0f} %); raise [drive.{worst.joint}] torque_limit "
            "in a robot file written by hand, or a shorter [walk] step_length",
            worst.joint,
            worst.peak_torque_nm,
            worst.limit_nm,
        )
    short = "; ".join(check.shortfalls)
    return NoWalkFitsError(
        robot,
        f"no walk of {robot} fits: the best of {len(planned)} planned "
        f"({_describe(walk, planar, check).split(': ', 1)[0]}) is short: {short}",
    )


def _walk_reasons(reasons: dict[str, str], planar: bool) -> dict[str, str]:
    out = dict(reasons)
    out["step_length"] = (
        "init: 15 % of the leg's length (hip pitch to ankle, plus the ankle's height)"
    )
    out["double_support"] = "init: a fifth of the step period, to 50 ms"
    out["foot_lift"] = "init: 6 % of the leg's length, to 1 cm"
    return out


def _inertia(robot: FileRobot) -> tuple[np.ndarray, float]:
    """Each leg joint's joint-space inertia at the model's reference pose [kg·m²] (the mass
    matrix's diagonal: what the joint moves with every other joint still), and the control
    period [s]."""
    from biped.robots.model_file.planar_experiment import PlanarFileWalk
    from biped.robots.model_file.walk3d_experiment import FileWalk

    params = robot.parameters()
    experiment = robot.walk_experiments()["free"]
    if isinstance(experiment, PlanarFileWalk):
        model = experiment.walk_model(params)[0].model
    else:
        assert isinstance(experiment, FileWalk)
        model = experiment.walk_model(params).model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    dofs = [int(model.jnt_dofadr[model.joint(j).id]) for j in robot.joints]
    return np.array([full[d, d] for d in dofs]), float(model.opt.timestep)
