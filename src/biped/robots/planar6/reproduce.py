"""What ``biped reproduce`` computes of seed 000: the walking pattern, Tables 6.1 and 6.2.

Tables 6.1-6.2 are the hung robot's largest steady-state errors under the thesis' four gain
sets (:func:`biped.robots.planar6.hung.run_hung`, ``biped walk --robot planar6 --hung``);
the thesis measured a real robot, ours is a model whose link masses, friction and contact are
assumed (``planar6.toml``), so the rows compare orders and rankings, not digits. The errata
are in :mod:`biped.robots.planar6.errata`.
"""

from __future__ import annotations

import numpy as np

from biped.report.figures import figure_axes, png_bytes
from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status
from biped.robots.planar6.gait import Planar6Walk, plan_walk
from biped.robots.planar6.hung import HungResult, run_hung
from biped.robots.planar6.params import JOINTS, Planar6Params, shipped_parameters
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.theses import printed

__all__ = ["ROWS", "hung_errors_deg"]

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
_TOLERANCE_DEG = 2.0


def _hung(context: ReproduceContext, controller: str) -> HungResult:
    result = context.shared(f"s000.hung.{controller}", lambda: run_hung(controller, steps=10))
    if not isinstance(result, HungResult):
        raise TypeError("the shared hung run is not a HungResult")
    return result


def hung_errors_deg(context: ReproduceContext, controller: str) -> dict[str, float]:
    """Largest steady-state error per joint in [deg] of one hung run (shared in the report).

    Args:
        context: The report run (its shared runs).
        controller: One of the hung experiment's controllers.
    """
    return _hung(context, controller).steady_errors_deg()


def _thesis_deg(controller: str) -> np.ndarray:
    section = f"s000_table_{_TABLE[controller]}"
    return np.array([printed(section, f"{controller}_{j}_{s}") for j, s in _COLUMNS])


def _table_row(controller: str) -> RowSpec:
    table = _TABLE[controller].replace("_", ".")
    title = controller.replace("_", " ").replace("pid", "PID").replace("pd", "PD")

    def compute(context: ReproduceContext) -> Row:
        result = _hung(context, controller)
        ours = result.max_steady_error_deg
        thesis = _thesis_deg(controller)
        diff = ours - thesis
        ok = bool(np.all(np.abs(diff) <= _TOLERANCE_DEG))
        worst = {c: float(_hung(context, c).max_steady_error_deg.max()) for c in _TABLE}
        best = min(worst, key=worst.__getitem__)
        figures: tuple[Figure, ...] = (
            (_error_figure(result),) if context.figures and controller == "pid_II" else ()
        )
        return Row(
            id=f"s000.table_{_TABLE[controller]}.{controller}",
            thesis=THESIS,
            ref=f"Table {table}, §6.3",
            title=f"hung walk, {title} (control parameters {controller.split('_')[1]}): largest "
            "steady-state error, ankle, knee, hip; right / left [deg]",
            thesis_value=_pairs(thesis),
            ours=_pairs(ours),
            difference=f"{diff.min():+.1f} … {diff.max():+.1f}°",
            status=Status.REPRODUCED if ok else Status.EXPLAINED,
            tolerance=f"±{_TOLERANCE_DEG:g}° on every joint",
            explanation=(
                "The thesis measured its robot; ours is the MuJoCo model with assumed link "
                "masses, friction, backlash-free gears and contact (planar6.toml), driven by "
                "the thesis' gains through the 100 Hz serial delay, from standing (the thesis' "
                "first-step gains are not printed). Our knees err "
                f"{float(np.mean(ours[[1, 4]]) / np.mean(thesis[[1, 4]])):.2f} times the "
                "thesis' (mean of both legs). What holds: the set with the smallest worst "
                "error is "
                f"{best} in ours, pid_II in the thesis (§6.3)."
            ),
            evidence=f"biped walk --robot planar6 --hung --controller {controller} --json",
            values={f"{j}_deg": float(e) for j, e in zip(JOINTS, ours, strict=True)},
            figures=figures,
        )

    return RowSpec(f"s000.table_{_TABLE[controller]}.{controller}", f"Table {table}", compute)


def _pairs(values: np.ndarray) -> str:
    by = {c: float(v) for c, v in zip(_COLUMNS, values, strict=True)}
    return ", ".join(
        f"{joint} {by[(joint, 'right')]:.2f} / {by[(joint, 'left')]:.2f}"
        for joint in ("ankle", "knee", "hip")
    )


def _better_control(context: ReproduceContext) -> Row:
    best = _hung(context, "computed_torque").max_steady_error_deg
    ff = _hung(context, "pid_ff").max_steady_error_deg
    pid = _hung(context, "pid_II").max_steady_error_deg
    holds = float(best.max()) < float(pid.max())
    return Row(
        id="s000.sec_6_3.computed_torque",
        thesis=THESIS,
        ref="§6.3 (last paragraph)",
        title="'smaller tracking errors might be achieved by ... PID control with gravity "
        "compensation, ... computed torque control'",
        thesis_value="a suggestion, not tried; the design objective is 1°",
        ours=f"computed torque {best.min():.2f}-{best.max():.2f}°; PID + gravity/friction "
        f"feed-forward {ff.min():.1f}-{ff.max():.1f}°; PID II {pid.min():.1f}-{pid.max():.1f}°",
        difference=f"computed torque's worst {best.max():.2f}° against PID II's {pid.max():.2f}°",
        status=Status.REPRODUCED if holds else Status.EXPLAINED,
        tolerance="the claim: smaller errors than the best PID (set II)",
        explanation=(
            "Computed torque beats PID II, but not the 1° objective: the hips sit at the "
            "bridges' 3 A limit part of the time and the stance leg closes a chain with the "
            "held trunk (docs/physics.md). One voltage gain set with gravity feed-forward is "
            "worse than the thesis' tuned set II."
        ),
        evidence="biped walk --robot planar6 --hung --controller computed_torque --json",
        values={f"{j}_deg": float(e) for j, e in zip(JOINTS, best, strict=True)},
    )


def _pattern(context: ReproduceContext) -> Row:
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


def _error_figure(result: HungResult) -> Figure:
    fig, axes = figure_axes(1, 3, figsize=(12.0, 3.4))
    t_ms = result.t * 1e3
    error = np.degrees(result.q_ref - result.q)
    for ax, (name, (right, left)) in zip(
        axes, (("ankle", (0, 5)), ("knee", (1, 4)), ("hip", (2, 3))), strict=True
    ):
        ax.plot(t_ms, error[:, right], label="right")
        ax.plot(t_ms, error[:, left], "--", label="left")
        ax.set_xlabel("Time (ms)")
        ax.set_ylabel(f"{name} tracking error (degree)")
        ax.axvspan(*(1e3 * np.array(result.steady_window_s)), alpha=0.1)
        ax.legend()
        ax.grid(True)
    return Figure(
        "figs_6_38_6_49",
        "Figs. 6.38-6.49 (PID, control parameters II): tracking errors; shaded: the steady "
        "window of the table",
        png_bytes(fig),
    )


ROWS: tuple[RowSpec, ...] = (
    RowSpec("s000.figs_4_3_4_18", "Figs. 4.3-4.18", _pattern, 2.0),
    *(_table_row(c) for c in _TABLE),
    RowSpec("s000.sec_6_3.computed_torque", "§6.3", _better_control, 3.0),
)
"""seed 000's rows, in the thesis' order."""
