"""What ``biped reproduce`` computes of seed 000's chapter 4 from its text alone.

Figs. 4.9-4.10 (the hip's x and speed) are images, but the text fixes them: (4.25) puts
the hip at K D_s + x_ed when step K starts, at (K + 1) D_s - x_sd when its double support
ends and at (K + 1) D_s + x_ed when it ends, and (4.26) makes speed and acceleration
periodic; with Table 4.1 (D_s = 0.4 m, x_sd = x_ed = 0.45 D_s, T_c = 1 s, T_d = 0.2 T_c) the
cubic through those knots is unique (:func:`hip_closed_form`, scipy's periodic spline of x
less its mean drift). The row sets the planner's hip beside it.

Figs. 4.19-4.22 draw β, β', β₂, β₄ of (3.29)-(3.35) along the walk, and §3.3 prints where
the closed-form rates (3.31), (3.35) are singular: θ3 = θ6 = -37.8861°. Ours evaluates the
printed β's on the planned walk, on the thesis' knee branch, and finds where they change
sign; with the foot flat that is where the shank stands vertical, at the knee angle
``acos((H_h - l_an - l1) / l2)`` of Table 4.1's lengths.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status
from biped.robots.planar6.params import Planar6Params, shipped_parameters

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline

    from biped.robots.planar6.gait import Planar6Walk

__all__ = ["CH4_ROWS", "hip_closed_form", "singular_knee_deg"]

Array = NDArray[np.float64]
THESIS = "seed 000"
_PRINTED_SINGULAR_DEG = -37.8861
"""§3.3 (after eq. 3.35), seed 000: 'β₂ = 0 as θ3 = -37.8861° and β₄ = 0 as θ6 = -37.8861°'."""
_TOLERANCE_DEG = 5e-5
"""Half a unit of the printed angle's last digit [deg]."""


def _walk(context: ReproduceContext) -> Planar6Walk:
    from biped.robots.planar6.gait import Planar6Walk, plan_walk
    from biped.robots.planar6.pattern import Planar6GaitParams

    def plan() -> Planar6Walk:
        params = shipped_parameters()
        gait = Planar6GaitParams.from_parameters(params)
        return plan_walk(Planar6Params.from_parameters(params), gait)

    # The key of row s000.figs_4_3_4_18's plan: one plan for both rows of a report run.
    walk = context.shared("s000.pattern", plan)
    if not isinstance(walk, Planar6Walk):
        raise TypeError("the shared plan is not a Planar6Walk")
    return walk


def hip_closed_form() -> tuple[CubicSpline, float, float]:
    """The hip's x over one step of (4.25)-(4.26) with Table 4.1, from ``planar6.toml`` [gait].

    Returns:
        The periodic spline of x - v t over [0, T_c] with x in [m], the drift v = D_s / T_c
        in [m/s] and T_c in [s]: x(t) = spline(t) + v t, the hip of step K shifted by K D_s.
    """
    from scipy.interpolate import CubicSpline

    gait = shipped_parameters().section("gait")
    d_s, t_c = gait["step_length"].value, gait["period"].value
    t_d = gait["double_support_ratio"].value * t_c
    x_sd, x_ed = gait["x_sd_ratio"].value * d_s, gait["x_ed_ratio"].value * d_s
    v = d_s / t_c
    t = np.array([0.0, t_d, t_c])
    x = np.array([x_ed, d_s - x_sd, d_s + x_ed]) - v * t  # (4.25) less the drift
    # (4.26): speed and acceleration equal at both ends; x - v t then repeats, so the cubic
    # is the periodic spline through the three knots.
    return CubicSpline(t, x, bc_type="periodic"), v, t_c


def _hip_row(context: ReproduceContext) -> Row:
    walk = _walk(context)
    spline, v, t_c = hip_closed_form()
    gait = walk.pattern.gait
    d_s = gait.step_length_m
    hip = walk.pattern.splines["hip_x"]
    tau = np.linspace(0.0, t_c, 1001)
    closed_x = spline(tau) + v * tau
    closed_v = spline(tau, 1) + v
    worst_x, worst_v = 0.0, 0.0
    steady = range(2, gait.steps)  # steps 2 … K-1: the start and the stop are blends
    for k in steady:
        t = (k - 1) * t_c + tau
        worst_x = max(worst_x, float(np.abs(hip(t) - ((k - 2) * d_s + closed_x)).max()))
        worst_v = max(worst_v, float(np.abs(hip(t, 1) - closed_v).max()))
    ok = worst_x <= 1e-9 and worst_v <= 1e-8
    figures: tuple[Figure, ...] = (_hip_figure(walk, spline, v, t_c),) if context.figures else ()
    knots = spline(np.array([0.0, gait.double_support_s])) + v * np.array(
        [0.0, gait.double_support_s]
    )
    return Row(
        id="s000.figs_4_9_4_10",
        thesis=THESIS,
        ref="Figs. 4.9-4.10, §4.4, eqs. (4.25)-(4.26), Table 4.1",
        title="hip trajectory and speed in x: the cubic that (4.25)-(4.26) and Table 4.1 fix",
        thesis_value=(
            "figures only; fixed by the text: x_h = K D_s + x_ed at K T_c, (K+1) D_s - x_sd at "
            f"K T_c + T_d, speed and acceleration periodic: x_h = {knots[0]:.3f}, "
            f"{knots[1]:.3f}, {knots[0] + d_s:.3f} m (+ K·{d_s:g} m) at 0, "
            f"{gait.double_support_s:g}, {t_c:g} s; speed {closed_v.min():.4f} … "
            f"{closed_v.max():.4f} m/s, mean {v:g} m/s"
        ),
        ours=f"the planner's hip over steps 2 … {gait.steps - 1}: largest difference "
        f"{worst_x:.1e} m in x, {worst_v:.1e} m/s in speed",
        difference=f"{worst_x:.1e} m, {worst_v:.1e} m/s",
        status=Status.REPRODUCED if ok else Status.UNEXPLAINED,
        tolerance="1e-9 m in x, 1e-8 m/s in speed, over every steady step (steps 1 and K are "
        "the start and stop blends the thesis does not describe)",
        explanation=(
            "The printed figures are images; what the text fixes of them is computed here "
            "from (4.25)-(4.26) and Table 4.1 alone (scipy's periodic cubic spline of x - v t) "
            "and set beside the planner's hip. "
            + (
                "They agree to rounding."
                if ok
                else "They differ: the planner no longer follows (4.25)-(4.26)."
            )
        ),
        evidence="biped.robots.planar6.reproduce_ch4.hip_closed_form(); biped gait planar6",
        values={
            "max_x_error_m": worst_x,
            "max_speed_error_m_s": worst_v,
            "speed_min_m_s": float(closed_v.min()),
            "speed_max_m_s": float(closed_v.max()),
        },
        figures=figures,
    )


def _hip_figure(walk: Planar6Walk, spline: CubicSpline, v: float, t_c: float) -> Figure:
    from biped.report.figures import figure_axes, png_bytes

    t = walk.pattern.t
    hip = walk.pattern.splines["hip_x"]
    d_s = walk.pattern.gait.step_length_m
    fig, axes = figure_axes(1, 2, figsize=(10.0, 3.5))
    axes[0].plot(t, hip(t), label="planner")
    axes[1].plot(t, hip(t, 1), label="planner")
    for k in range(2, walk.pattern.gait.steps):
        tau = np.linspace(0.0, t_c, 101)
        label = "(4.25)-(4.26)" if k == 2 else None
        t_k = (k - 1) * t_c + tau
        axes[0].plot(t_k, (k - 2) * d_s + spline(tau) + v * tau, ":", color="C1", label=label)
        axes[1].plot(t_k, spline(tau, 1) + v, ":", color="C1", label=label)
    for ax, label in zip(
        axes, ("hip x [m] (Fig. 4.9)", "hip speed [m/s] (Fig. 4.10)"), strict=True
    ):
        ax.set_xlabel("time [s]")
        ax.set_ylabel(label)
        ax.grid(True)
        ax.legend()
    return Figure(
        "figs_4_9_4_10",
        "Figs. 4.9-4.10: hip x and speed, the planner's and the cubic of (4.25)-(4.26)",
        png_bytes(fig),
    )


def singular_knee_deg() -> float:
    """|θ3| at which the shank stands vertical with the foot flat [deg]: Table 4.1's hip
    height H_h, ankle height l_an and shank, thigh l1, l2 (``planar6.toml``)."""
    params = shipped_parameters()
    robot = Planar6Params.from_parameters(params)
    hip_height = params.section("gait")["hip_height"].value
    return float(np.degrees(np.arccos((hip_height - robot.l_an - robot.l1) / robot.l2)))


def _crossings(beta: Array, angle: Array) -> Array:
    """The angle, interpolated, where ``beta`` changes sign [same unit as angle]."""
    i = np.flatnonzero(np.sign(beta[:-1]) * np.sign(beta[1:]) < 0.0)
    share = beta[i] / (beta[i] - beta[i + 1])
    return angle[i] + share * (angle[i + 1] - angle[i])


def _beta_row(context: ReproduceContext) -> Row:
    from biped.robots.planar6.kinematics import thesis_angles

    walk = _walk(context)
    robot = walk.robot
    pose = walk.pattern.pose
    theta = thesis_angles(robot, walk.joints.q, pose.right_foot_pitch)
    # The thesis' knee branch, sin θ3 < 0 (eq. 3.16): our knee angles with their sign flipped.
    t3, t6 = -theta[:, 2], -theta[:, 5]
    dx_r, dz_r = (pose.right_ankle_xz - pose.hip_xz).T  # x01 - x03, z01 - z03
    dx_l, dz_l = (pose.left_ankle_xz - pose.hip_xz).T  # x08 - x06, z08 - z06
    l1, l2, l4, l5 = robot.l1, robot.l2, robot.l4, robot.l5
    # (3.29) and the lines after (3.35), as printed.
    beta1 = (l1 + l2 * np.cos(t3)) * dx_r + l2 * dz_r * np.sin(t3)
    beta2 = -dz_r * (l2 * np.cos(t3) + l1) + dx_r * l2 * np.sin(t3)
    beta4 = dz_l * l4 * np.sin(t6) + dx_l * (l4 * np.cos(t6) + l5)
    beta3 = -dz_l * (l4 * np.cos(t6) + l5) + dx_l * l4 * np.sin(t6)
    right = np.degrees(_crossings(beta1, t3))
    left = np.degrees(_crossings(beta4, t6))
    closed = -singular_knee_deg()
    hip_height = shipped_parameters().section("gait")["hip_height"].value
    first = np.concatenate([right, left])
    # The crossing at the flat foot: the one nearest the closed form, per leg.
    nearest = float(first[np.argmin(np.abs(first - closed))]) if first.size else float("nan")
    ok = abs(nearest - _PRINTED_SINGULAR_DEG) <= _TOLERANCE_DEG
    others = sorted({round(float(a), 2) for a in first if abs(a - closed) > 0.01})
    figures: tuple[Figure, ...] = ()
    if context.figures:
        figures = (_beta_figure(walk.pattern.t, (beta1, beta2, beta3, beta4)),)
    return Row(
        id="s000.figs_4_19_4_22",
        thesis=THESIS,
        ref="Figs. 4.19-4.22, §3.3 (eqs. 3.29-3.35)",
        title="where the closed-form joint rates (3.31), (3.35) are singular: the knee angle "
        "at which a β of (3.29)-(3.35) vanishes",
        thesis_value=f"β₂ = 0 as θ3 = {_PRINTED_SINGULAR_DEG}°, β₄ = 0 as θ6 = "
        f"{_PRINTED_SINGULAR_DEG}°",
        ours=f"on the walk (thesis' knee branch): β₁ changes sign at θ3 = {nearest:.4f}° and β₄ "
        f"at θ6 = {nearest:.4f}° (with the foot flat; closed form -acos((H_h - l_an - l1) / "
        f"l2) = {closed:.4f}°); β₂, β₃ keep their sign ({beta2.min():.3f} … {beta2.max():.3f} "
        f"m²); later crossings at {', '.join(f'{a:g}°' for a in others) or 'none'}",
        difference=f"{nearest - _PRINTED_SINGULAR_DEG:+.4f}°",
        status=Status.REPRODUCED if ok else Status.UNEXPLAINED,
        tolerance=f"±{_TOLERANCE_DEG:g}° (the angle is printed to 4 decimals)",
        explanation=(
            "Computed from the text: the β's as (3.29)-(3.35) print them, on the planned walk "
            "with the knees on the thesis' branch. The one that vanishes is β₁ (β₄ on the left "
            "leg), where the shank stands vertical; with the foot flat that is at "
            f"θ3 = -acos((H_h - l_an - l1) / l2) = {closed:.4f}° of Table 4.1's lengths "
            f"(H_h = {hip_height:g} m, l_an = {robot.l_an:g} m, l1 = {l1:g} m, l2 = {l2:g} m), "
            f"{nearest - _PRINTED_SINGULAR_DEG:+.4f}° from the printed angle; the printed "
            f"{_PRINTED_SINGULAR_DEG}° would need (H_h - l_an - l1) / l2 = "
            f"{np.cos(np.radians(_PRINTED_SINGULAR_DEG)):.4f}, not "
            f"{np.cos(np.radians(closed)):.4f}. The printed β₂ never "
            "vanishes on our walk (β₁ and β₂ seem swapped in the print). What gives "
            "-37.8861° is not found. The crossings after the flat foot depend on the assumed "
            "θ_b, θ_f (planar6.toml [gait]). The project computes the rates from J q̇ = ẋ, "
            "with no β and no singularity (errata: '(3.31): the singular configuration')."
        ),
        evidence="biped.robots.planar6.reproduce_ch4 (β's of eqs. 3.29-3.35 on biped gait planar6)",
        values={"singular_knee_deg": nearest, "closed_form_deg": closed},
        figures=figures,
    )


def _beta_figure(t: Array, betas: tuple[Array, Array, Array, Array]) -> Figure:
    from biped.report.figures import fixed_axes, png_bytes

    fig, ax = fixed_axes(figsize=(6.0, 3.2))
    for beta, label in zip(
        betas, ("β₁ (right)", "β₂ (right)", "β₃ (left)", "β₄ (left)"), strict=True
    ):
        ax.plot(t, beta, label=label)
    ax.axhline(0.0, color="k", linewidth=0.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("β [m²]")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(True)
    return Figure(
        "figs_4_19_4_22",
        "Figs. 4.19-4.22: the β's of (3.29)-(3.35) along the walk, thesis' knee branch (ours)",
        png_bytes(fig),
    )


CH4_ROWS: tuple[RowSpec, ...] = (
    RowSpec("s000.figs_4_9_4_10", "Figs. 4.9-4.10", _hip_row),
    RowSpec("s000.figs_4_19_4_22", "Figs. 4.19-4.22", _beta_row),
)
"""seed 000's rows of chapter 4 computed from the text, in the thesis' order."""
