"""What ``biped reproduce`` computes of seed 000: the walking pattern, Tables 6.1 and 6.2.

Tables 6.1-6.2 are the hung robot's largest steady-state errors under the thesis' four gain
sets (:func:`biped.robots.planar6.hung.run_hung`, ``biped walk --robot planar6 --hung``);
the thesis measured a real robot, ours is a model whose link masses, friction and contact are
assumed (``planar6.toml``: :func:`assumed_parameters` counts them), so a row within the
tolerance is agreement by a model, not reproduction (status *agrees, by a model with assumed
parameters*), and a row outside it is *differs, unexplained*: no cause of the difference has
been measured, and a model with that many free parameters explains none by itself. The
errata are in :mod:`biped.robots.planar6.errata`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status, model_status
from biped.robots.planar6.params import JOINTS, shipped_parameters
from biped.robots.planar6.reproduce_ch4 import CH4_ROWS
from biped.robots.theses import printed, printed_text

if TYPE_CHECKING:
    from biped.robots.planar6.gait import Planar6Walk
    from biped.robots.planar6.hung import HungResult

# The rows import the planner, MuJoCo and matplotlib when they compute (a second report
# run reads every row from its cache and needs none of them).

__all__ = [
    "HUNG_SECTIONS",
    "ROWS",
    "THESIS",
    "assumed_parameters",
    "hung_errors_deg",
    "hung_run",
    "printed_deg",
    "tolerance_deg",
]

THESIS = "seed 000"
_SIDES = ("right", "left")
# Our joint order (JOINTS) against the thesis' table rows: (joint, side) per column.
_COLUMNS = (
    ("ankle", "right"),
    ("knee", "right"),
    ("hip", "right"),
    ("hip", "left"),
    ("knee", "left"),
    ("ankle", "left"),
)
_TABLE = {"pd_I": "6_1", "pd_II": "6_1", "pid_I": "6_2", "pid_II": "6_2"}

HUNG_SECTIONS = (
    "geometry",
    "gait",
    "simulation",
    "contact",
    "body",
    "links",
    "track",
    "hip_motor",
    "knee_ankle_motor",
    "h_bridge",
    "encoder",
    "experiment",
)
"""The sections of ``planar6.toml`` a hung run under the thesis' gains reads (the model,
the motors, the bridges, the encoders and the experiment's timing; the gains are the
thesis')."""


def assumed_parameters() -> int:
    """How many values a hung run reads that seed 000 does not print (their source in
    ``planar6.toml`` starts with ``assumed``): link masses, contact, motor constants ..."""
    params = shipped_parameters()
    return sum(
        q.source.startswith("assumed")
        for name in HUNG_SECTIONS
        for q in params.section(name).values()
    )


def printed_deg(controller: str, joint: str, side: str) -> tuple[float, str]:
    """One value of Tables 6.1-6.2 in [deg], and its digits as printed (``"5.825"``).

    Args:
        controller: ``"pd_I"`` … ``"pid_II"``.
        joint: ``"ankle"``, ``"knee"`` or ``"hip"``.
        side: ``"right"`` or ``"left"``.
    """
    section, key = f"s000_table_{_TABLE[controller]}", f"{controller}_{joint}_{side}"
    return printed(section, key), printed_text(section, key)


def hung_run(context: ReproduceContext, controller: str) -> HungResult:
    """One hung run of Table 4.1's 10-step walk, shared by every row of the report run.

    Args:
        context: The report run (its shared runs).
        controller: One of the hung experiment's controllers.
    """
    from biped.robots.planar6.hung import HungResult, run_hung

    result = context.shared(f"s000.hung.{controller}", lambda: run_hung(controller, steps=10))
    if not isinstance(result, HungResult):
        raise TypeError("the shared hung run is not a HungResult")
    return result


def tolerance_deg() -> float:
    """The tolerance on a hung row in [deg]: the thesis' own spread between its two legs.

    Both legs are alike and ran the same gains at once, so the largest |right - left| of
    Tables 6.1-6.2 (2.025° at the hips, PD set II) is what the thesis' own measurement
    repeats to; a model's value within it of the printed one cannot be told from the robot.
    """
    from biped.robots.planar6.hung_result import thesis_tables_deg

    spread = [
        abs(right - left)
        for joints in thesis_tables_deg().values()
        for right, left in joints.values()
    ]
    return max(spread)


def hung_errors_deg(context: ReproduceContext, controller: str) -> dict[str, float]:
    """Largest steady-state error per joint in [deg] of one hung run (shared in the report).

    Args:
        context: The report run (its shared runs).
        controller: One of the hung experiment's controllers.
    """
    return hung_run(context, controller).steady_errors_deg()


def _thesis_deg(controller: str) -> np.ndarray:
    section = f"s000_table_{_TABLE[controller]}"
    return np.array([printed(section, f"{controller}_{j}_{s}") for j, s in _COLUMNS])


def _table_row(controller: str) -> RowSpec:
    table = _TABLE[controller].replace("_", ".")
    title = controller.replace("_", " ").replace("pid", "PID").replace("pd", "PD")

    def compute(context: ReproduceContext) -> Row:
        result = hung_run(context, controller)
        ours = result.max_steady_error_deg
        thesis = _thesis_deg(controller)
        diff = ours - thesis
        tolerance = tolerance_deg()
        within = [j for j, d in zip(_labels(), diff, strict=True) if abs(d) <= tolerance]
        worst = {c: float(hung_run(context, c).max_steady_error_deg.max()) for c in _TABLE}
        best = min(worst, key=worst.__getitem__)
        assumed = assumed_parameters()
        knee_ratio = float(np.mean(ours[[1, 4]]) / np.mean(thesis[[1, 4]]))
        ankle_ratio = float(np.mean(ours[[0, 5]]) / np.mean(thesis[[0, 5]]))
        status = model_status(len(within) == len(_COLUMNS))
        return Row(
            id=f"s000.table_{_TABLE[controller]}.{controller}",
            thesis=THESIS,
            ref=f"Table {table}, §6.3",
            title=f"hung walk, {title} (control parameters {controller.split('_')[1]}): largest "
            "steady-state error, ankle, knee, hip; right / left [deg]",
            thesis_value=_printed_pairs(controller),
            ours=_pairs(ours),
            difference=f"{diff.min():+.1f} … {diff.max():+.1f}°",
            status=status,
            tolerance=f"±{tolerance:.3g}° on every joint: the thesis' own spread between its "
            "two legs under the same gains (the largest |right - left| of Tables 6.1-6.2); "
            f"ours by a model with {assumed} assumed parameters",
            explanation=(
                f"Ours is the MuJoCo model of the hung robot with {assumed} values seed 000 "
                "does not print (link masses, contact, motor constants, the serial delay: "
                f"planar6.toml [{'], ['.join(HUNG_SECTIONS)}], 'assumed'), driven by the "
                "thesis' gains from standing; the thesis measured its robot. "
                + (
                    "Every joint is within the tolerance: agreement by a model, not a "
                    "reproduction. "
                    if status is Status.MODEL
                    else f"Within the tolerance: {', '.join(within) or 'no joint'}; the "
                    "others differ and no cause has been measured (the model's values are "
                    "not identified on the robot). "
                )
                + f"Measured: our knees err {knee_ratio:.2f} times the thesis' and our ankles "
                f"{ankle_ratio:.2f} times (means of both legs); the set with the smallest worst "
                f"error is {best} in ours ({worst[best]:.2f}°), pid_II in the thesis (§6.3)."
            ),
            evidence=f"biped walk --robot planar6 --hung --controller {controller} --json",
            values={
                **{f"{j}_deg": float(e) for j, e in zip(JOINTS, ours, strict=True)},
                "assumed_parameters": float(assumed),
            },
        )

    return RowSpec(f"s000.table_{_TABLE[controller]}.{controller}", f"Table {table}", compute, 2.0)


def _labels() -> list[str]:
    return [f"{side} {joint}" for joint, side in _COLUMNS]


def _printed_pairs(controller: str) -> str:
    text = {(j, side): printed_deg(controller, j, side)[1] for j, side in _COLUMNS}
    return ", ".join(
        f"{joint} {text[(joint, 'right')]} / {text[(joint, 'left')]}"
        for joint in ("ankle", "knee", "hip")
    )


def _pairs(values: np.ndarray) -> str:
    by = {c: float(v) for c, v in zip(_COLUMNS, values, strict=True)}
    return ", ".join(
        f"{joint} {by[(joint, 'right')]:.2f} / {by[(joint, 'left')]:.2f}"
        for joint in ("ankle", "knee", "hip")
    )


def _better_control(context: ReproduceContext) -> Row:
    best = hung_run(context, "computed_torque").max_steady_error_deg
    ff = hung_run(context, "pid_ff").max_steady_error_deg
    pid = hung_run(context, "pid_II").max_steady_error_deg
    holds = float(best.max()) < float(pid.max())
    return Row(
        id="s000.sec_6_3.computed_torque",
        thesis=THESIS,
        ref="§6.3 (last paragraph)",
        title="'smaller tracking errors might be achieved by ... PID control with gravity "
        "compensation, ... computed torque control'",
        thesis_value="a suggestion, not tried: no result",
        ours=f"computed torque {best.min():.2f}-{best.max():.2f}°; PID + gravity/friction "
        f"feed-forward {ff.min():.1f}-{ff.max():.1f}°; PID II {pid.min():.1f}-{pid.max():.1f}°",
        difference=f"computed torque's worst {best.max():.2f}° against PID II's {pid.max():.2f}°",
        status=Status.OURS,
        tolerance="the suggestion holds when computed torque's worst joint errs less than PID II's",
        explanation=(
            "The thesis suggests these controllers and tries none, so there is no result of "
            "its to reproduce; ours tests the suggestion on the model: "
            + ("it holds" if holds else "it does not hold")
            + f" (computed torque's worst joint {best.max():.2f}° against PID II's "
            f"{pid.max():.2f}°). Computed torque does not reach 0°: the hips sit at the "
            "bridges' 3 A limit part of the time and the stance leg closes a chain with the "
            "held trunk (docs/physics.md). One voltage gain set with gravity feed-forward is "
            "worse than the thesis' tuned set II. The thesis' 'design objectives' are not "
            "given in numbers."
        ),
        evidence="biped walk --robot planar6 --hung --controller computed_torque --json",
        values={f"{j}_deg": float(e) for j, e in zip(JOINTS, best, strict=True)},
    )


def _pattern(context: ReproduceContext) -> Row:
    from biped.robots.planar6.gait import Planar6Walk, plan_walk
    from biped.robots.planar6.params import Planar6Params, shipped_parameters
    from biped.robots.planar6.pattern import Planar6GaitParams

    def plan() -> Planar6Walk:
        params = shipped_parameters()
        gait = Planar6GaitParams.from_parameters(params)
        return plan_walk(Planar6Params.from_parameters(params), gait)

    walk = context.shared("s000.pattern", plan)
    if not isinstance(walk, Planar6Walk):
        raise TypeError("the shared plan is not a Planar6Walk")
    s = walk.summary
    knee = (
        min(s.min_deg["r_knee"], s.min_deg["l_knee"]),
        max(s.max_deg["r_knee"], s.max_deg["l_knee"]),
    )
    figures: tuple[Figure, ...] = (_pattern_figure(walk),) if context.figures else ()
    return Row(
        id="s000.figs_4_3_4_18",
        thesis=THESIS,
        ref="Figs. 4.3-4.18, §4.6 (Table 4.1's walk)",
        title="walking pattern: feet, hip and joint trajectories by cubic splines and IK",
        thesis_value="figures only; no value printed",
        ours=f"{s.samples} samples over {s.duration_s:.1f} s, {s.distance_m:.2f} m; knees "
        f"{knee[0]:.0f}-{knee[1]:.0f}°, largest joint speed "
        f"{max(s.max_joint_speed_deg_s.values()):.0f} deg/s",
        difference="—",
        status=Status.MISSING,
        tolerance="—",
        explanation=(
            "The figures are not in the text, and Table 4.1 lacks θ_b, θ_f (assumed 15°) and "
            "l6, and misprints l5 (see the errata); ours are drawn in the layout of Figs. "
            "4.3-4.18 for comparison by eye with the printed ones."
        ),
        evidence="biped gait planar6 --out DIR (plots/)",
        values={"knee_max_deg": knee[1]},
        figures=figures,
    )


def _pattern_figure(walk: Planar6Walk) -> Figure:
    from biped.report.figures import figure_axes, png_bytes

    t = walk.pattern.t
    pose = walk.pattern.pose
    fig, axes = figure_axes(2, 3, figsize=(12.0, 6.0), sharex=True)
    panels = (
        ("ankle x [m] (Fig. 4.3)", pose.right_ankle_xz[:, 0], pose.left_ankle_xz[:, 0]),
        ("ankle z [m] (Fig. 4.5)", pose.right_ankle_xz[:, 1], pose.left_ankle_xz[:, 1]),
        (
            "foot angle [deg] (Fig. 4.7)",
            np.degrees(pose.right_foot_pitch),
            np.degrees(pose.left_foot_pitch),
        ),
    )
    for ax, (label, right_values, left_values) in zip(axes[0], panels, strict=True):
        ax.plot(t, right_values, label="right")
        ax.plot(t, left_values, "--", label="left")
        ax.set_ylabel(label)
        ax.legend()
        ax.grid(True)
    q = np.degrees(walk.joints.q)
    for ax, (name, (right, left)) in zip(
        axes[1], (("ankle", (0, 5)), ("knee", (1, 4)), ("hip", (2, 3))), strict=True
    ):
        ax.plot(t, q[:, right], label="right")
        ax.plot(t, q[:, left], "--", label="left")
        ax.set_ylabel(f"{name} joint [deg]")
        ax.set_xlabel("time [s]")
        ax.legend()
        ax.grid(True)
    return Figure(
        "figs_4_3_4_18",
        "Figs. 4.3-4.18: ankle x and z, foot angles (top); ankle, knee, hip joints (bottom)",
        png_bytes(fig),
    )


ROWS: tuple[RowSpec, ...] = (
    RowSpec("s000.figs_4_3_4_18", "Figs. 4.3-4.18", _pattern, 2.0),
    *CH4_ROWS,
    *(_table_row(c) for c in _TABLE),
    RowSpec("s000.sec_6_3.computed_torque", "§6.3", _better_control, 3.0),
)
"""seed 000's rows of chapter 4 (those computed from the text alone are
:mod:`biped.robots.planar6.reproduce_ch4`'s) and Tables 6.1-6.2 (Figs. 6.2-6.49 are
:mod:`biped.robots.planar6.reproduce_ch6`'s)."""
