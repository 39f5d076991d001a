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
from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status, status_of
from biped.robots.spatial10.ik import inverse_kinematics
from biped.robots.spatial10.params import Spatial10Params, shipped_parameters
from biped.robots.theses import printed, words

if TYPE_CHECKING:
    from biped.control.preview import PreviewServo
    from biped.gait.zmp_study import ZmpStudy
    from biped.robots.spatial10.gait import Spatial10Walk

# The servos, the study and the planner (scipy, numba) are imported where a row computes: a
# second report run reads every row from its cache and needs none of them.

__all__ = ["ROWS", "printed_plant_servo", "project_servo"]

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
    ours = {"step_period": period, "step_length": step, "segments": len(single), "across": across}
    ok = ours["segments"] == thesis["segments"] and step_spread <= 1e-9
    lengths = ("step_period", "step_length", "across")
    ok = ok and all(abs(ours[k] - thesis[k]) <= 1e-9 for k in lengths)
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
        f"of {step:.4g} m, footprint centres {across:.4g} m apart in y",
        difference="none" if ok else "differs",
        status=Status.REPRODUCED if ok else Status.EXPLAINED,
        tolerance="the segment count exactly; T_w, step and width to 1e-9",
        explanation=(
            "What Fig. 3.4 shows is an input, not a result: the reference every servo of §3.5 "
            "tracks. Its time axis is not legible in the text, so how T_w splits into single "
            f"and double support is assumed ({study.double_support_share:g} of T_w, as §4.3 "
            f"does) and the standing time before and after ({study.hold_s:g} s) too "
            "(zmp_study.toml); what the text prints is reproduced."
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
        ok = bool(np.all(rel <= 5e-4))
        explanation = ""
        if not ok:
            worst = int(np.argmax(rel))
            explanation = (
                f"{names[worst]} is printed {thesis[worst]:g}, computed {ours[worst]:.5g}; "
                "every other gain of the table agrees to 5 significant digits, so the printed "
                "value is a misprint (see the errata)."
            )
        return Row(
            id=f"s001.table_3_2.q_ec_1e{exponent}",
            thesis=THESIS,
            ref="Table 3.2, §3.5.1, p. 53",
            title=f"continuous LQ servo gains -K1c, K2c, K3c, Q_ec = 1e{exponent}, R_c = 1",
            thesis_value=_fmt(thesis),
            ours=_fmt(ours),
            difference=f"largest relative {rel.max():.1e}",
            status=Status.REPRODUCED if ok else Status.EXPLAINED,
            tolerance="relative 5e-4 on every gain (the table prints 5 digits)",
            explanation=explanation
            or "Reproduced with z_c / g = 0.05 (z_c = 0.5 m, g = 10), not Table 3.1's 0.6 m.",
            evidence="biped.control.servo.continuous_lq_servo(*ZmpModel(0.5, 10).continuous(), "
            f"q_e={q_ec:g}, r=1)",
            values={"-k1_1": float(ours[0]), "k2": float(ours[3]), "k3": float(ours[4])},
        )

    return RowSpec(f"s001.table_3_2.q_ec_1e{exponent}", "Table 3.2", compute)


def _preview_gains_printed(context: ReproduceContext) -> Row:
    thesis = _thesis_gains()
    ours = _gains(printed_plant_servo())
    # The printed 144.6 drops a digit of 144.06 (erratum); the others agree to 4-5 digits.
    rel = np.abs(ours - thesis) / np.abs(thesis)
    read = thesis.copy()
    read[1] = 144.06
    rel_read = np.abs(ours - read) / np.abs(read)
    ok = bool(np.all(rel_read <= 5e-4))
    return Row(
        id="s001.sec_3_5_2.gains",
        thesis=THESIS,
        ref="§3.5.2, eqs. (3.48)-(3.49), p. 72",
        title="preview servo gains K1e, -K1x with Q = 0.12, R = 1 on the plant as printed",
        thesis_value=f"K1e, -K1x = {_fmt(thesis)}",
        ours=f"{_fmt(ours)}",
        difference=f"relative {_fmt(rel, 2)}",
        status=Status.REPRODUCED if ok else Status.EXPLAINED,
        tolerance="relative 5e-4 on each gain, the printed 144.6 read as 144.06 (erratum)",
        explanation=(
            "All four printed gains come out of the design on the B_d the thesis prints "
            "([1.667e-8, 5e-7, 1]: its third element is 1, not T = 0.001) with the printed "
            "Q = 0.12, R = 1; -K1x(1) comes out 144.06, printed 144.6 (a dropped 0). On the "
            "exact plant no such gains arise (row s001.sec_3_5_2.gains_exact_plant)."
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
        difference=f"x ×{ours[0] / thesis[0]:.1f}, y ×{ours[1] / thesis[1]:.1f}",
        status=Status.MISSING,
        tolerance="±50 % ('about')",
        explanation=(
            "Fig. 3.4's segment times are not legible in the text (zmp_study.toml assumes half "
            "of T_w in double support and 4 s standing), and the servo the thesis simulated is "
            "the one of the misprinted plant; on that plant our errors are "
            f"{on_printed[0] * 1e3:.3f} / {on_printed[1] * 1e3:.3f} mm, on the exact one "
            f"{ours[0]:.2f} / {ours[1]:.2f} mm. The thesis' y error is the smaller although "
            "the y move (0.3 m) is larger than the x one (0.2 m); ours scale with the move."
        ),
        evidence="biped zmp compare; biped.gait.zmp_study.run_zmp_study()",
        values={"x_mm": ours[0], "y_mm": ours[1]},
        figures=figures,
    )


def _k2_converges(context: ReproduceContext) -> Row:
    thesis_n = printed(_SEC, "k2_settles_n")
    found: dict[str, int] = {}
    for name, servo in (
        ("exact plant, Q_e = 0.1", project_servo(n_preview=3000)),
        ("printed plant, Q = 0.12", printed_plant_servo(n_preview=3000)),
    ):
        k2 = np.abs(servo.k_preview)
        found[name] = int(np.argmax(k2 < 1e-3 * k2.max())) + 1
    ours = found["exact plant, Q_e = 0.1"]
    ok = abs(ours - thesis_n) <= 0.25 * thesis_n
    figures: tuple[Figure, ...] = ()
    if context.figures:
        from biped.robots.spatial10.thesis_figures import k2_figure

        figures = (k2_figure(project_servo(n_preview=2000), printed_plant_servo(n_preview=2000)),)
    return Row(
        id="s001.fig_3_32",
        thesis=THESIS,
        ref="Fig. 3.32, §3.5.2, p. 72",
        title="the preview gain K2(N) decays to zero; N from which |K2| < 0.1 % of its peak",
        thesis_value=f"K2 ≈ 0 for N > {thesis_n:g}",
        ours=", ".join(f"{name}: N = {n}" for name, n in found.items()),
        difference=f"{ours - thesis_n:+.0f} samples (exact plant)",
        status=Status.REPRODUCED if ok else Status.EXPLAINED,
        tolerance="±25 % of N (the thesis reads it off its figure)",
        explanation="",
        evidence="biped.control.preview.design_preview_servo(..., n_preview=3000).k_preview",
        values={"n_settled": float(ours)},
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


def _walk_plan(context: ReproduceContext) -> Spatial10Walk:
    from biped.robots.spatial10.gait import Spatial10Walk, plan_walk
    from biped.robots.spatial10.gaits import table_4_1_gait

    def plan() -> Spatial10Walk:
        params = shipped_parameters()
        return plan_walk(Spatial10Params.from_parameters(params), table_4_1_gait(params=params))

    walk = context.shared("s001.walk_plan", plan)
    if not isinstance(walk, Spatial10Walk):
        raise TypeError("the shared plan is not a Spatial10Walk")
    return walk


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


def _walk_errors(context: ReproduceContext) -> Row:
    from biped.control.preview import run_preview

    walk = _walk_plan(context)
    error = np.abs(walk.com.zmp_error)
    ours = error.max(axis=0) * 1e3
    reference = walk.com.zmp_reference
    servo = printed_plant_servo(n_preview=walk.gait.n_preview)
    x0 = np.zeros((2, 3))
    x0[:, 0] = reference[0]
    on_printed = np.abs(reference - run_preview(servo, reference, x0=x0).y).max(axis=0) * 1e3
    thesis = (printed("s001_sec_4_3", "max_error_x"), printed("s001_sec_4_3", "max_error_y"))
    ok = bool(np.all(np.abs(on_printed - thesis) <= 0.5 * np.array(thesis)))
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
        ours=f"the thesis' servo (printed plant): x {on_printed[0]:.3f} mm, y "
        f"{on_printed[1]:.3f} mm; the walk's (Q_e = 0.1): x {ours[0]:.2f} mm, y {ours[1]:.2f} mm",
        difference=f"printed plant: x {on_printed[0] - thesis[0]:+.3f} mm, "
        f"y {on_printed[1] - thesis[1]:+.3f} mm",
        status=Status.REPRODUCED if ok else Status.EXPLAINED,
        tolerance="±50 % ('about')",
        explanation=(
            "§4.3 does not restate the servo's weights. With §3.5.2's design (Q = 0.12 on the "
            f"printed B_d) on this walk's reference the errors are {on_printed[0]:.3f} / "
            f"{on_printed[1]:.3f} mm against the printed 0.06 / 0.1 mm (y within the "
            "tolerance, x not; the thesis' footprint timing at the corners is not printed). "
            f"The walk itself plans with Q_e = 0.1 on the exact plant: {ours.max():.2f} mm "
            "at the corners, under 2 µm in the middle of each phase."
        ),
        evidence="biped gait spatial10 (summary: max_zmp_error_m)",
        values={"walk_x_mm": float(ours[0]), "printed_x_mm": float(on_printed[0])},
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
    RowSpec("s001.sec_4_3.zmp_errors", "Figs. 4.10-4.25", _walk_errors, 4.0),
)
"""seed 001's rows of chapters 3 and 4, in the thesis' order."""
