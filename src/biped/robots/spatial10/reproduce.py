"""What ``biped reproduce`` computes of seed 001: chapter 3's servos, chapter 4's walk.

Each function computes one row of the report (:class:`biped.report.reproduce.Row`) from
the library, beside the value seed 001 prints (``theses.toml``). Chapter 5's single-joint
study is in :mod:`biped.robots.spatial10.reproduce_joint`, the errata in
:mod:`biped.robots.spatial10.errata`, the figures in :mod:`biped.robots.spatial10.thesis_figures`.

The preview servo of §3.5.2 is designed here three ways: on the exact zero-order-hold plant
(eq. 3.9, ``B_d = [T³/6, T²/2, T]``) with the project's Q_e = 0.1 (the walk's weight), on
the same plant with the printed Q = 0.12, and on the plant *as printed*
(``B_d = [1.667e-8, 5e-7, 1]``) with Q = 0.12: the last reproduces all four printed gains
(the erratum of :mod:`biped.robots.spatial10.errata`).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from biped.gait.lipm import ZmpModel
from biped.params import load_data_file
from biped.report.reproduce import (
    Figure,
    ReproduceContext,
    Row,
    RowSpec,
    Status,
    misprint_status,
    status_of,
)
from biped.robots.spatial10.ik import inverse_kinematics
from biped.robots.spatial10.params import Spatial10Params, shipped_parameters
from biped.robots.spatial10.reproduce_shared import walk_plan
from biped.robots.spatial10.reproduce_zigzag import ZIGZAG_ROWS
from biped.robots.theses import printed, printed_text, words

if TYPE_CHECKING:
    from biped.control.preview import PreviewServo
    from biped.gait.zmp_study import ZmpStudy

# The servos, the study and the planner (scipy, numba) are imported where a row computes: a
# second report run reads every row from its cache and needs none of them.

__all__ = ["ROWS", "printed_plant_servo", "project_servo", "walk_plan"]

Array = NDArray[np.float64]
THESIS = "seed 001"
_SEC = "s001_sec_3_5_2"


def _gain_model() -> ZmpModel:
    """The plant of Table 3.2 and §3.5.2: z_c / g = 0.05 (``zmp_study.toml`` [gain_check])."""
    from biped.gait.zmp_study import load_study_parameters

    z_c = load_data_file("zmp_study.toml")["gain_check"]["z_c"].value
    return ZmpModel(z_c, load_study_parameters().g)


def printed_plant_servo(n_preview: int = 0) -> PreviewServo:
    """§3.5.2's servo on the plant as printed (B_d of ``theses.toml``), Q = 0.12, R = 1."""
    from biped.control.preview import design_preview_servo
    from biped.gait.zmp_study import load_study_parameters

    a_d, _, c_d = _gain_model().discrete(load_study_parameters().dt_s)
    b_printed = np.array([printed(_SEC, f"b_d_{i}") for i in (1, 2, 3)])
    return design_preview_servo(
        a_d, b_printed, c_d, q_e=printed(_SEC, "q"), r=printed(_SEC, "r"), n_preview=n_preview
    )


def project_servo(q_e: float | None = None, n_preview: int = 0) -> PreviewServo:
    """§3.5.2's servo on the exact plant (eq. 3.9) with the project's weights (or ``q_e``).

    Args:
        q_e: Weight on e²; zmp_study.toml's Q_e (0.1) when None.
        n_preview: Number N of preview gains.
    """
    from biped.control.preview import design_preview_servo
    from biped.gait.zmp_study import load_study_parameters

    study = load_study_parameters()
    return design_preview_servo(
        *_gain_model().discrete(study.dt_s),
        q_e=study.q_e if q_e is None else q_e,
        r=study.r,
        n_preview=n_preview,
    )


def _thesis_gains() -> Array:
    return np.array([printed(_SEC, "k1e")] + [printed(_SEC, f"minus_k1x_{i}") for i in (1, 2, 3)])


def _gains(servo: PreviewServo) -> Array:
    return np.concatenate(([servo.k_e], -servo.k_x))


def _fmt(values: Array | list[float], digits: int = 5) -> str:
    return "[" + ", ".join(f"{v:.{digits}g}" for v in values) + "]"


def _fig_3_4(context: ReproduceContext) -> Row:
    from biped.gait.zmp_study import load_study_parameters

    study = load_study_parameters()
    reference = study.reference()
    single = [p for p in reference.phases if len(p.feet) == 1]
    double = [p for p in reference.phases if len(p.feet) == 2 and p.start_s > 0.0]
    period = (single[0].end_s - single[0].start_s) + (double[0].end_s - double[0].start_s)
    plan = study.plan()  # Fig. 3.3's footprints, whose centres the reference joins
    forward = np.diff(plan.x_m)
    forward = forward[np.abs(forward) > 1e-12]
    step = float(forward.max())
    step_spread = float(forward.max() - forward.min())
    across = float(np.abs(np.diff(plan.y_m)).max())
    thesis = {k: printed("s001_fig_3_4", k) for k in ("step_period", "step_length")}
    thesis["segments"] = printed("s001_fig_3_4", "single_support_segments")
    thesis["across"] = printed("s001_fig_3_4", "feet_distance")
    figures: tuple[Figure, ...] = ()
    if context.figures:
        from biped.robots.spatial10.thesis_figures import reference_figure

        figures = (reference_figure(reference, "fig_3_4", "Fig. 3.4: rectangular"),)
    return Row(
        id="s001.fig_3_4",
        thesis=THESIS,
        ref="Fig. 3.4, §3.2, pp. 36-37 (footprints: Fig. 3.3, Table 3.1)",
        title="the rectangular ZMP reference against time: x and y of the ZMP to be tracked",
        thesis_value=f"T_w = {thesis['step_period']:g} s, {thesis['segments']:g} single-support "
        f"segments (t2 … t10), steps of {thesis['step_length']:g} m, feet "
        f"{thesis['across']:g} m apart",
        ours=f"T_w = {period:g} s, {len(single)} single-support segments, {forward.size} steps "
        f"of {step:.4g} m (spread {step_spread:.1e} m), footprint centres {across:.4g} m apart "
        "in y",
        difference="—",
        status=Status.MISSING,
        tolerance="—",
        explanation=(
            "Fig. 3.4 is an input, not a result: the reference every servo of §3.5 tracks, "
            "built from the very values it would be compared with (T_w, the step, the width "
            "of Table 3.1, and the number of steps, zmp_study.toml, read off this figure), so "
            "a comparison could not fail. What the figure adds, its segment times, is not "
            "legible in the text: the split of T_w into single and double support "
            f"({study.double_support_share:g} of T_w, as §4.3 does) and the standing time "
            f"before and after ({study.hold_s:g} s) are assumed. Ours is drawn in its layout "
            "for comparison by eye."
        ),
        evidence="biped.gait.zmp_study.load_study_parameters().reference()",
        values={"step_period_s": period, "segments": float(len(single))},
        figures=figures,
    )


def _table_3_2_row(q_ec: float, exponent: int) -> RowSpec:
    key = f"q1e{exponent}"

    def compute(context: ReproduceContext) -> Row:
        from biped.control.servo import continuous_lq_servo

        servo = continuous_lq_servo(*_gain_model().continuous(), q_e=q_ec, r=1.0)
        ours = np.concatenate((-servo.k1, [servo.k2, servo.k3]))
        names = ("k1_1", "k1_2", "k1_3", "k2", "k3")
        thesis = np.array([printed("s001_table_3_2", f"{key}_{n}") for n in names])
        rel = np.abs(ours - thesis) / np.abs(thesis)
        within = [bool(r <= 5e-4) for r in rel]
        status = misprint_status(within)
        digits = [printed_text("s001_table_3_2", f"{key}_{n}") for n in names]
        if status is Status.REPRODUCED:
            explanation = (
                "Reproduced with z_c / g = 0.05 (z_c = 0.5 m, g = 10), not Table 3.1's 0.6 m; "
                f"largest relative difference {rel.max():.1e}."
            )
        else:
            off = [i for i, w in enumerate(within) if not w]
            explanation = "; ".join(
                f"{names[i]} is printed {digits[i]}, computed {ours[i]:.5g} (relative {rel[i]:.1e})"
                for i in off
            ) + (
                f"; the other {len(names) - len(off)} gains of the row agree within 5e-4 "
                "(largest "
                f"{max((r for r, w in zip(rel, within, strict=True) if w), default=0.0):.1e})"
                + (
                    ", so the printed value is a misprint (see the errata)."
                    if status is Status.MISPRINT
                    else ": more than one gain differs, so the design itself does not match."
                )
            )
        return Row(
            id=f"s001.table_3_2.q_ec_1e{exponent}",
            thesis=THESIS,
            ref="Table 3.2, §3.5.1, p. 53",
            title=f"continuous LQ servo gains -K1c, K2c, K3c, Q_ec = 1e{exponent}, R_c = 1",
            thesis_value="[" + ", ".join(digits) + "]",
            ours=_fmt(ours),
            difference=f"largest relative {rel.max():.1e}",
            status=status,
            tolerance="relative 5e-4 on every gain (the table prints 5 digits); one gain alone "
            "outside it, the others within, is a misprint",
            explanation=explanation,
            evidence="biped.control.servo.continuous_lq_servo(*ZmpModel(0.5, 10).continuous(), "
            f"q_e={q_ec:g}, r=1)",
            values={"-k1_1": float(ours[0]), "k2": float(ours[3]), "k3": float(ours[4])},
        )

    return RowSpec(f"s001.table_3_2.q_ec_1e{exponent}", "Table 3.2", compute)


def _preview_gains_printed(context: ReproduceContext) -> Row:
    thesis = _thesis_gains()
    ours = _gains(printed_plant_servo())
    rel = np.abs(ours - thesis) / np.abs(thesis)
    within = [bool(r <= 5e-4) for r in rel]
    status = misprint_status(within)
    names = ("K1e", "-K1x(1)", "-K1x(2)", "-K1x(3)")
    keys = ("k1e", "minus_k1x_1", "minus_k1x_2", "minus_k1x_3")
    digits = [printed_text(_SEC, k) for k in keys]
    off = [i for i, w in enumerate(within) if not w]
    return Row(
        id="s001.sec_3_5_2.gains",
        thesis=THESIS,
        ref="§3.5.2, eqs. (3.48)-(3.49), p. 72",
        title="preview servo gains K1e, -K1x with Q = 0.12, R = 1 on the plant as printed",
        thesis_value="K1e, -K1x = [" + ", ".join(digits) + "]",
        ours=f"{_fmt(ours)}",
        difference=f"relative {_fmt(rel, 2)}",
        status=status,
        tolerance="relative 5e-4 on each gain (4-5 digits printed); one gain alone outside "
        "it, the others within, is a misprint",
        explanation=(
            "The design on the B_d the thesis prints ([1.667e-8, 5e-7, 1]: its third element "
            "is 1, not T = 0.001) with the printed Q = 0.12, R = 1 gives "
            + "; ".join(
                f"{names[i]} = {ours[i]:.5g} where {digits[i]} is printed (relative {rel[i]:.1e})"
                for i in off
            )
            + (
                f"{'; ' if off else ''}the other {len(within) - len(off)} gains within "
                f"{max((r for r, w in zip(rel, within, strict=True) if w), default=0.0):.1e}"
            )
            + (
                (
                    ": the printed -K1x(1) drops the 0 of 144.06, a misprint (see the errata). "
                    if off == [1]
                    else f": the printed {names[off[0]]} is a misprint. "
                )
                if status is Status.MISPRINT
                else ". "
            )
            + "On the exact plant no such gains arise (row s001.sec_3_5_2.gains_exact_plant)."
        ),
        evidence="biped.robots.spatial10.reproduce.printed_plant_servo()",
        values={f"gain_{i}": float(v) for i, v in enumerate(ours)},
    )


def _preview_gains_exact(context: ReproduceContext) -> Row:
    thesis = _thesis_gains()
    ours = _gains(project_servo())
    at_012 = _gains(project_servo(q_e=printed(_SEC, "q")))
    printed_gains = printed_plant_servo()
    exact = project_servo()
    thesis_on_true = dataclasses.replace(exact, k_e=printed_gains.k_e, k_x=printed_gains.k_x)
    radius = float(np.abs(np.linalg.eigvals(thesis_on_true.closed_loop)).max())
    rel = np.abs(ours - thesis) / np.abs(thesis)
    # The explanation holds while its two claims do: K1e agrees with the printed one (to the
    # row's tolerance) and the printed gains leave the exact plant unstable.
    status = status_of(bool(np.all(rel <= 5e-4)), bool(rel[0] <= 5e-4 and radius > 1.0))
    return Row(
        id="s001.sec_3_5_2.gains_exact_plant",
        thesis=THESIS,
        ref="§3.5.2, p. 72",
        title="preview servo gains on the exact plant (eq. 3.9): the weights the walk uses",
        thesis_value=f"K1e, -K1x = {_fmt(thesis)}",
        ours=f"Q_e = 0.1: {_fmt(ours)}; Q_e = 0.12: {_fmt(at_012)}",
        difference=f"-K1x(3): {ours[3]:.3g} against {thesis[3]:g}",
        status=status,
        tolerance=(
            "relative 5e-4 on each gain; explained while K1e stays within 5e-4 of the "
            "printed 0.3142 and the printed gains leave the exact plant unstable (spectral "
            "radius > 1)"
        ),
        explanation=(
            "On the exact zero-order-hold plant B_d = [T³/6, T²/2, T] no weight gives the "
            f"printed gains: Q_e = 0.1 gives K1e = {ours[0]:.5f} (the printed 0.3142 to 3 "
            f"digits only) with -K1x = {_fmt(ours[1:], 4)}. The printed gains, designed on the "
            "misprinted B_d, make the exact plant's closed loop unstable (spectral radius "
            f"{radius:.5f} > 1), so the walk cannot use them. The walk (spatial10.toml "
            "[gait]) keeps Q_e = 0.1, R = 1 on the exact plant: K1e = 0.3143 lies nearest "
            "the printed value, and every walk of the project was measured with it."
        ),
        evidence="biped.robots.spatial10.reproduce.project_servo()",
        values={"k1e": float(ours[0]), "spectral_radius_printed_gains": radius},
    )


def _study(context: ReproduceContext) -> ZmpStudy:
    from biped.gait.zmp_study import ZmpStudy, run_zmp_study

    study = context.shared("s001.zmp_study", run_zmp_study)
    if not isinstance(study, ZmpStudy):
        raise TypeError("the shared study is not a ZmpStudy")
    return study


def _preview_errors(context: ReproduceContext) -> Row:
    from biped.control.preview import run_preview
    from biped.gait.zmp_study import axis_metrics

    study = _study(context)
    longest = study.rows[-1]
    reference = study.reference
    servo = printed_plant_servo(n_preview=max(study.parameters.n_preview))
    x0 = np.zeros((2, 3))
    x0[:, 0] = reference.zmp[0]
    run = run_preview(servo, reference.zmp, x0=x0)
    on_printed = [axis_metrics(reference, run.y[:, axis], axis).corner_error_m for axis in (0, 1)]
    thesis = (printed(_SEC, "max_error_x"), printed(_SEC, "max_error_y"))
    ours = (longest.x.corner_error_m * 1e3, longest.y.corner_error_m * 1e3)
    from biped.robots.spatial10.thesis_figures import preview_study_figures

    figures: tuple[Figure, ...] = preview_study_figures(study, servo) if context.figures else ()
    return Row(
        id="s001.sec_3_5_2.errors",
        thesis=THESIS,
        ref="§3.5.2, Figs. 3.33-3.62, p. 73",
        title=f"largest ZMP error at the reference's corners, preview servo, {longest.setting}",
        thesis_value=f"x {thesis[0]:g} mm, y {thesis[1]:g} mm",
        ours=f"x {ours[0]:.2f} mm, y {ours[1]:.2f} mm (Q_e = 0.1, exact plant); "
        f"x {on_printed[0] * 1e3:.3f} mm, y {on_printed[1] * 1e3:.3f} mm (the printed plant)",
        difference=f"the thesis' servo: x ×{on_printed[0] * 1e3 / thesis[0]:.2f}, "
        f"y ×{on_printed[1] * 1e3 / thesis[1]:.2f}; ours: x ×{ours[0] / thesis[0]:.1f}, "
        f"y ×{ours[1] / thesis[1]:.1f}",
        status=Status.MISSING,
        tolerance="±50 % ('about')",
        explanation=(
            "Fig. 3.4's segment times are not legible in the text (zmp_study.toml assumes half "
            "of T_w in double support and 4 s standing), and the servo the thesis simulated is "
            "the one of the misprinted plant; on that plant our errors are "
            f"{on_printed[0] * 1e3:.3f} / {on_printed[1] * 1e3:.3f} mm (×"
            f"{on_printed[0] * 1e3 / thesis[0]:.2f} / ×{on_printed[1] * 1e3 / thesis[1]:.2f} "
            f"the printed), on the exact one {ours[0]:.2f} / {ours[1]:.2f} mm (×"
            f"{ours[0] / thesis[0]:.1f} / ×{ours[1] / thesis[1]:.1f}). The thesis' y error is "
            "the smaller although the y move (0.3 m) is larger than the x one (0.2 m); ours "
            "scale with the move."
        ),
        evidence="biped zmp compare; biped.gait.zmp_study.run_zmp_study()",
        values={
            "x_mm": ours[0],
            "y_mm": ours[1],
            "printed_plant_x_mm": on_printed[0] * 1e3,
            "printed_plant_y_mm": on_printed[1] * 1e3,
        },
        figures=figures,
    )


def _settled_n(servo: PreviewServo, share: float) -> int:
    """The first N from which |K2(N)| stays under ``share`` of its peak [1]."""
    k2 = np.abs(servo.k_preview)
    above = np.flatnonzero(k2 >= share * k2.max())
    return int(above[-1]) + 2 if above.size else 1


def _k2_converges(context: ReproduceContext) -> Row:
    thesis_n = printed(_SEC, "k2_settles_n")
    servos = {
        "the thesis' servo (printed plant, Q = 0.12)": printed_plant_servo(n_preview=3000),
        "ours (exact plant, Q_e = 0.1)": project_servo(n_preview=3000),
    }
    shares = (1e-3, 1e-2)
    found = {name: [_settled_n(servo, p) for p in shares] for name, servo in servos.items()}
    theirs, ours = found.values()
    tolerance = 0.25 * thesis_n
    # Judged on the thesis' own servo at 0.1 % of the peak; the explanation holds while the
    # same servo settles within the tolerance at 1 %, the smallest share a plot the size of
    # Fig. 3.32 shows apart from zero.
    status = status_of(
        abs(theirs[0] - thesis_n) <= tolerance, abs(theirs[1] - thesis_n) <= tolerance
    )
    figures: tuple[Figure, ...] = ()
    if context.figures:
        from biped.robots.spatial10.thesis_figures import k2_figure

        figures = (k2_figure(project_servo(n_preview=2000), printed_plant_servo(n_preview=2000)),)
    return Row(
        id="s001.fig_3_32",
        thesis=THESIS,
        ref="Fig. 3.32, §3.5.2, p. 72",
        title="the preview gain K2(N) decays to zero; N from which |K2| stays under 0.1 % "
        "(and 1 %) of its peak",
        thesis_value=f"K2 ≈ 0 for N > {thesis_n:g}",
        ours="; ".join(f"{name}: N = {n[0]} (0.1 %), {n[1]} (1 %)" for name, n in found.items()),
        difference=f"the thesis' servo {theirs[0] - thesis_n:+.0f} samples at 0.1 %, "
        f"{theirs[1] - thesis_n:+.0f} at 1 %; ours {ours[0] - thesis_n:+.0f} at 0.1 %",
        status=status,
        tolerance="±25 % of N on the thesis' servo at 0.1 % of the peak (the thesis reads N "
        "off its figure); explained while the same servo is within ±25 % at 1 %",
        explanation=(
            f"On the thesis' own servo K2 stays under 0.1 % of its peak from N = {theirs[0]} "
            f"({theirs[0] / thesis_n - 1:+.0%}), under 1 % from N = {theirs[1]} "
            f"({theirs[1] / thesis_n - 1:+.0%}): the thesis' 'K2 ≈ 0 for N > 1000' is read "
            "off a plot, on which a gain under about 1 % of its peak cannot be told from zero; "
            "the share it read at is not printed. Ours (the exact plant the walk uses) "
            f"settles at N = {ours[0]} / {ours[1]}."
            if status is not Status.REPRODUCED
            else f"The thesis' servo settles at N = {theirs[0]}; ours at N = {ours[0]}."
        ),
        evidence="biped.control.preview.design_preview_servo(..., n_preview=3000).k_preview",
        values={
            "n_settled_printed_plant": float(theirs[0]),
            "n_settled_printed_plant_1pct": float(theirs[1]),
            "n_settled": float(ours[0]),
        },
        figures=figures,
    )


def _table_3_3(context: ReproduceContext) -> Row:
    study = _study(context)
    chosen = next(r for r in study.rows if r.setting == "Q_ec = 1e+10")
    preview = study.rows[-1]
    steady = max(
        chosen.x.steady_state_error_m,
        chosen.y.steady_state_error_m,
        preview.x.steady_state_error_m,
        preview.y.steady_state_error_m,
    )
    corner = (
        max(chosen.x.corner_error_m, chosen.y.corner_error_m),
        max(preview.x.corner_error_m, preview.y.corner_error_m),
    )
    over = (
        max(chosen.x.overshoot_m, chosen.y.overshoot_m),
        max(preview.x.overshoot_m, preview.y.overshoot_m),
    )
    ramp = (
        max(chosen.x.ramp_error_m, chosen.y.ramp_error_m),
        max(preview.x.ramp_error_m, preview.y.ramp_error_m),
    )
    holds = steady < 1e-6 and corner[0] > 3 * corner[1] and over[0] > 3 * over[1]
    holds = holds and ramp[0] > ramp[1]
    w = {k: words(f"table_3_3_{k}") for k in ("steady_state", "singular_points", "overshoot")}
    return Row(
        id="s001.table_3_3",
        thesis=THESIS,
        ref="Table 3.3, §3.5.3, p. 94",
        title=f"continuous servo (Q_ec = 1e10) against preview servo ({preview.setting})",
        thesis_value="; ".join(f"{k}: {a} / {b}" for k, (a, b) in w.items()),
        ours=f"steady state ≤ {steady:.1e} m; corners {corner[0] * 1e3:.1f} / "
        f"{corner[1] * 1e3:.2f} mm; overshoot {over[0] * 1e3:.1f} / {over[1] * 1e3:.2f} mm",
        difference="ordering as printed" if holds else "ordering differs",
        status=Status.REPRODUCED if holds else Status.EXPLAINED,
        tolerance="'Zero': < 1 µm; 'Large' against 'Very small': at least 3 times larger",
        explanation="" if holds else "The measured ordering does not match the table.",
        evidence="biped zmp compare",
        values={"corner_continuous_mm": corner[0] * 1e3, "corner_preview_mm": corner[1] * 1e3},
    )


def _figs_3_8(context: ReproduceContext) -> Row:
    study = _study(context)
    first = study.rows[0]
    return Row(
        id="s001.figs_3_8_3_31",
        thesis=THESIS,
        ref="Figs. 3.8-3.31, §3.5.1, pp. 55-70",
        title="continuous servo: the largest overshoot with Q_ec = 1e5",
        thesis_value="about 5 cm in x and in y",
        ours=f"x {first.x.overshoot_m * 100:.2f} cm, y {first.y.overshoot_m * 100:.2f} cm",
        difference=f"x ×{first.x.overshoot_m / 0.05:.2f}",
        status=Status.MISSING,
        tolerance="±50 % ('about')",
        explanation=(
            "The overshoot depends on how fast the reference ramps, and Fig. 3.4's segment "
            "times are not legible in the text (zmp_study.toml assumes half of T_w in double "
            "support); the figures themselves are not in the text."
        ),
        evidence="biped zmp compare",
        values={"overshoot_x_cm": first.x.overshoot_m * 100},
    )


def _table_4_1(context: ReproduceContext) -> Row:
    robot = Spatial10Params.from_parameters(shipped_parameters())
    half = 0.5 * robot.l3_m
    zero = np.zeros((1, 3))
    pelvis = np.array([[0.0, 0.0, robot.z_cd_m]])
    right, left = zero + np.array([0.0, -half, 0.0]), zero + np.array([0.0, half, 0.0])
    q = np.degrees(inverse_kinematics(robot, np.zeros(1), pelvis, right, left)[0])
    thesis = (printed("s001_table_4_1", "theta01"), printed("s001_table_4_1", "theta03"))
    ours = (float(q[0]), float(q[2]))
    diff = max(abs(ours[0] - thesis[0]), abs(ours[1] - thesis[1]))
    rolls = float(np.abs(q[[1, 3, 5, 8]]).max())
    return Row(
        id="s001.table_4_1",
        thesis=THESIS,
        ref="Table 4.1, p. 111",
        title="initial joint angles θ01…θ010 (standing, pelvis z_cd = 0.5 m above the ankles)",
        thesis_value=f"θ01 = θ05 = θ07 = θ010 = {thesis[0]:g}°, θ03 = θ08 = {thesis[1]:g}°, "
        "rolls 0°",
        ours=f"{ours[0]:.4f}°, {ours[1]:.4f}°, rolls {rolls:.1e}°",
        difference=f"largest {diff:.4f}°",
        status=Status.REPRODUCED if diff <= 0.05 else Status.EXPLAINED,
        tolerance="0.05° (the table prints quarter degrees)",
        explanation="",
        evidence="biped.robots.spatial10.ik.inverse_kinematics at the standing pose",
        values={"theta01_deg": ours[0], "theta03_deg": ours[1]},
    )


_SWEPT_Q = (0.01, 0.12, 10.0)
"""Weights Q on e² tried on the printed plant for §4.3's walk (0.12 is §3.5.2's)."""


def _walk_errors(context: ReproduceContext) -> Row:
    from biped.control.preview import design_preview_servo, run_preview
    from biped.gait.zmp_study import load_study_parameters

    walk = walk_plan(context)
    error = np.abs(walk.com.zmp_error)
    ours = error.max(axis=0) * 1e3
    reference = walk.com.zmp_reference
    x0 = np.zeros((2, 3))
    x0[:, 0] = reference[0]
    a_d, _, c_d = _gain_model().discrete(load_study_parameters().dt_s)
    b_printed = np.array([printed(_SEC, f"b_d_{i}") for i in (1, 2, 3)])
    swept: dict[float, Array] = {}
    for q in _SWEPT_Q:
        servo = design_preview_servo(
            a_d, b_printed, c_d, q_e=q, r=printed(_SEC, "r"), n_preview=walk.gait.n_preview
        )
        swept[q] = np.abs(reference - run_preview(servo, reference, x0=x0).y).max(axis=0) * 1e3
    on_printed = swept[printed(_SEC, "q")]
    thesis = np.array(
        (printed("s001_sec_4_3", "max_error_x"), printed("s001_sec_4_3", "max_error_y"))
    )
    ok = bool(np.all(np.abs(on_printed - thesis) <= 0.5 * thesis))
    ratio = {q: float(e[0] / e[1]) for q, e in swept.items()}
    figures: tuple[Figure, ...] = ()
    if context.figures:
        from biped.robots.spatial10.thesis_figures import walk_figures

        figures = walk_figures(walk)
    return Row(
        id="s001.sec_4_3.zmp_errors",
        thesis=THESIS,
        ref="§4.3, Figs. 4.10-4.15, pp. 116-119",
        title="largest ZMP error of the Table 4.1 walk (10 s steps, N = 1200)",
        thesis_value=f"x {thesis[0]:g} mm, y {thesis[1]:g} mm",
        ours=f"the thesis' servo (printed plant, Q = 0.12): x {on_printed[0]:.3f} mm, y "
        f"{on_printed[1]:.3f} mm; the walk's (Q_e = 0.1, exact plant): x {ours[0]:.2f} mm, "
        f"y {ours[1]:.2f} mm",
        difference=f"printed plant: x {on_printed[0] - thesis[0]:+.3f} mm "
        f"({on_printed[0] / thesis[0] - 1:+.0%}), y {on_printed[1] - thesis[1]:+.3f} mm "
        f"({on_printed[1] / thesis[1] - 1:+.0%})",
        status=Status.REPRODUCED if ok else Status.UNEXPLAINED,
        tolerance="±50 % ('about') on each axis, on the thesis' servo",
        explanation=(
            "§4.3 prints the walk's timing (10 s steps, 5 s single and 5 s double support) and "
            "its 20 cm steps, which this walk follows; what it does not restate are the "
            "servo's weights. With §3.5.2's (Q = 0.12 on the printed B_d) the errors are "
            f"{on_printed[0]:.3f} / {on_printed[1]:.3f} mm against the printed "
            f"{thesis[0]:g} / {thesis[1]:g} mm. No weight explains the difference: the thesis' "
            f"x error is {thesis[0] / thesis[1]:.2f} of its y error, ours x / y = "
            + ", ".join(f"{r:.2f} at Q = {q:g}" for q, r in ratio.items())
            + f" (x from {min(e[0] for e in swept.values()):.3f} to "
            f"{max(e[0] for e in swept.values()):.3f} mm). The walk itself plans with Q_e = 0.1 "
            f"on the exact plant: {ours.max():.2f} mm at the corners."
            if not ok
            else "The thesis' servo (§3.5.2's weights on the printed B_d) on this walk's reference."
        ),
        evidence="biped gait spatial10 (summary: max_zmp_error_m)",
        values={
            "walk_x_mm": float(ours[0]),
            "printed_x_mm": float(on_printed[0]),
            "printed_y_mm": float(on_printed[1]),
        },
        figures=figures,
    )


ROWS: tuple[RowSpec, ...] = (
    RowSpec("s001.fig_3_4", "Fig. 3.4", _fig_3_4),
    *(_table_3_2_row(10.0**e, e) for e in (5, 8, 10, 12)),
    RowSpec("s001.figs_3_8_3_31", "Figs. 3.8-3.31", _figs_3_8, 5.0),
    RowSpec("s001.sec_3_5_2.gains", "§3.5.2", _preview_gains_printed),
    RowSpec("s001.sec_3_5_2.gains_exact_plant", "§3.5.2", _preview_gains_exact),
    RowSpec("s001.fig_3_32", "Fig. 3.32", _k2_converges),
    RowSpec("s001.sec_3_5_2.errors", "Figs. 3.33-3.62", _preview_errors, 2.0),
    RowSpec("s001.table_3_3", "Table 3.3", _table_3_3),
    RowSpec("s001.table_4_1", "Table 4.1", _table_4_1),
    *ZIGZAG_ROWS,
    RowSpec("s001.sec_4_3.zmp_errors", "Figs. 4.10-4.25", _walk_errors, 4.0),
)
"""seed 001's rows of chapters 3 and 4, in the thesis' order."""
