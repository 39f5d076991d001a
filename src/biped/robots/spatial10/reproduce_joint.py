"""What ``biped reproduce`` computes of seed 001's §5.1.5 and of the walk in physics.

§5.1.5: one joint of Table 5.1's motor under the LQ servo with observer and under the PID
(:func:`biped.actuation.study.run_study`, ``biped motor compare``). The thesis' sampling
times and LQ weights are lost from the text: the observer's row is judged at the T its
printed L1 fixes, the PID rows at the T its printed voltage range fixes
(:mod:`biped.robots.spatial10.reproduce_pid`), the LQ servo's cannot be reproduced.

The walk in MuJoCo (:func:`biped.robots.spatial10.free_walk.run_free_walk`) is not in the
thesis, which simulates the pattern kinematically in Matlab; its row is the project's own
(status *ours only*), kept in the report so that the regression test holds its figures (the
cache keeps each walk's figures).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from biped.params import ParameterSet
from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status
from biped.robots.spatial10.params import shipped_parameters
from biped.robots.spatial10.reproduce_pid import PID_ROWS
from biped.robots.spatial10.reproduce_shared import motor_study
from biped.robots.theses import printed

if TYPE_CHECKING:
    pass

# The study and MuJoCo are imported where a row computes (a second report run reads every
# row from its cache and needs neither).

__all__ = ["ROWS", "free_walk_figures", "motor_study"]

THESIS = "seed 001"
_SEC = "s001_sec_5_1_5"


def _sample_time_for_l1(l1: float) -> tuple[float, NDArray[np.float64]] | None:
    """The sampling time T [s] at which the observer of §5.1.5's poles has L1 = ``l1``
    (Table 5.1's motor, phase-variable state of (5.6)), and L there; None if no T in
    [5 ms, 20 ms] gives it (L1 falls with T: 0.72 at 1 ms, -0.17 at 10 ms)."""
    from scipy.optimize import brentq

    from biped.actuation.motor import discretize, gear_motor_from_section
    from biped.actuation.observer import design_observer
    from biped.actuation.study import STUDY_FILE, StudyConfig

    params = ParameterSet.shipped(STUDY_FILE)
    a_m, b_m, c_m = gear_motor_from_section(params.section("motor"), "m").thesis_state_space()
    poles = np.array(StudyConfig.load(params).observer_poles)

    def gain(t_s: float) -> NDArray[np.float64]:
        return design_observer(*discretize(a_m, b_m, t_s), c_m, poles).gain

    low, high = 5e-3, 2e-2
    if (gain(low)[0] - l1) * (gain(high)[0] - l1) > 0.0:
        return None
    t_s = float(brentq(lambda t: float(gain(t)[0]) - l1, low, high, xtol=1e-9))
    return t_s, gain(t_s)


def _observer(context: ReproduceContext) -> Row:
    from biped.actuation.study import STUDY_FILE, StudyConfig, run_study

    study = motor_study(context)
    gain = study.design.observer.gain
    thesis = [printed(_SEC, f"observer_l_{i}") for i in (1, 2, 3)]
    converges = study.observer_convergence_s
    thesis_t = printed(_SEC, "observer_converges")
    found = _sample_time_for_l1(thesis[0])
    at_l1: float | None = None
    if found is not None:
        params = ParameterSet.shipped(STUDY_FILE)
        at_l1 = run_study(
            StudyConfig.load(params, sample_time_s=found[0]), params=params
        ).observer_convergence_s
    # The thesis fixes the observer by its poles and its printed L; T is lost. A T that
    # gives the printed L1 is the only one that can be the thesis'; the row is judged there.
    ok = at_l1 is not None and abs(at_l1 - thesis_t) <= 0.5 * thesis_t
    l_there = "" if found is None else ", ".join(f"{v:.4g}" for v in found[1])
    l_rest = "" if found is None else ", ".join(f"{v:.4g}" for v in found[1][1:])
    at_text = "—" if at_l1 is None else f"{at_l1:.3f} s"
    converges_text = "never" if converges is None else f"{converges:.3f} s"
    figures: tuple[Figure, ...] = ()
    if context.figures:
        from biped.robots.spatial10.thesis_figures import observer_figure

        figures = (observer_figure(study),)
    return Row(
        id="s001.sec_5_1_5.observer",
        thesis=THESIS,
        ref="§5.1.5, Figs. 5.4-5.7, pp. 135-137",
        title="full-order observer, poles 0.5, 0.375 ± j0.32: gain L and convergence time",
        thesis_value=f"L = {thesis}; converges after about {thesis_t:g} s",
        ours=(
            "no T gives the printed L1"
            if found is None
            else f"L1 = {thesis[0]:g} at T = {found[0] * 1e3:.2f} ms, where L = [{l_there}] and "
            f"it converges in {at_text}"
        )
        + f"; at the assumed T = {study.config.sample_time_s * 1e3:g} ms L = "
        f"[{', '.join(f'{v:.4g}' for v in gain)}], converges in {converges_text}",
        difference="—" if at_l1 is None else f"{at_l1 - thesis_t:+.3f} s at the T of L1",
        status=Status.REPRODUCED if ok else Status.UNEXPLAINED,
        tolerance="±50 % ('about') on the convergence time, at the sampling time T that "
        "gives the printed L1 (the text lost T)",
        explanation=(
            "The poles and Table 5.1's motor fix L once T is known, and the printed L is "
            "the thesis' only trace of T. No T gives the printed L on (5.6)'s phase-variable "
            "state: L1 = -0.153 needs T = "
            + ("—" if found is None else f"{found[0] * 1e3:.2f} ms")
            + f", where L2, L3 = {l_rest or '—'} against the printed {thesis[1]:g}, "
            f"{thesis[2]:g}, and the observer converges in {at_text}, not about "
            f"{thesis_t:g} s. Under the T = {study.config.sample_time_s * 1e3:g} ms the "
            f"project assumes (spatial10.toml [study]) it converges in {converges_text}; that "
            "agreement rests on the assumption alone. Which state or T the thesis used is "
            "not found."
        ),
        evidence="biped motor compare --json (observer_convergence_s, observer_gain)",
        values={
            "convergence_s": float(converges or np.nan),
            **({} if found is None else {"sample_time_for_l1_s": found[0]}),
            **({} if at_l1 is None else {"convergence_at_l1_s": at_l1}),
        },
        figures=figures,
    )


def _controller_row(name: str) -> RowSpec:
    # The PID rows, judged at the T the printed voltage range fixes, are reproduce_pid's.
    label = {
        "lq_observer": ("LQ servo with observer", "Figs. 5.8-5.10", "lq_overshoot", "lq_settles"),
    }[name]

    def compute(context: ReproduceContext) -> Row:
        study = motor_study(context)
        m = study.metrics[name]
        over_t, settle_t = printed(_SEC, label[2]), printed(_SEC, label[3])
        thesis = f"overshoot {over_t:g} %, settles in {settle_t:g} s"
        ours = f"overshoot {m.overshoot_pct:.1f} %, settles in {m.settling_s:.3g} s"
        missing = "the LQ weights and the sampling time (the sentence that gave them is cut)"
        figures: tuple[Figure, ...] = ()
        if context.figures:
            from biped.robots.spatial10.thesis_figures import step_figure

            figures = (step_figure(study, name, label[1]),)
        return Row(
            id=f"s001.sec_5_1_5.{name}",
            thesis=THESIS,
            ref=f"§5.1.5, {label[1]}, pp. 137-142",
            title=f"{label[0]}: step response of Table 5.1's motor",
            thesis_value=thesis,
            ours=ours,
            difference=f"overshoot {float(m.overshoot_pct or 0) - over_t:+.1f} points",
            status=Status.MISSING,
            tolerance="±30 % of each figure",
            explanation=(
                f"The thesis does not print {missing}; ours assume T = "
                f"{m.sample_time_s * 1e3:g} ms and a 1 rad step (spatial10.toml [study]). "
                "What holds: the LQ servo stays within the rated 24 V "
                f"({study.metrics['lq_observer'].peak_voltage_v:.1f} V peak) while the "
                f"unbounded PID needs {study.metrics['pid_unbounded'].peak_voltage_v:.0f} V."
            ),
            evidence="biped motor compare --json",
            values={"overshoot_pct": float(m.overshoot_pct or np.nan)},
            figures=figures,
        )

    return RowSpec(f"s001.sec_5_1_5.{name}", label[1], compute, 2.0)


_WALKS = {
    "table_4_1": ("table_4_1", 0),
    "table_4_1_corrected": ("table_4_1", 1),
    "brisk": ("brisk", 0),
    "brisk_corrected": ("brisk", 1),
}


def _walk_figures(context: ReproduceContext, name: str, params: ParameterSet) -> dict[str, float]:
    gait_name, passes = _WALKS[name]

    def run() -> dict[str, np.ndarray]:
        from biped.robots.spatial10.free_walk import brisk_gait, run_free_walk, table_4_1_gait

        gait_of = table_4_1_gait if gait_name == "table_4_1" else brisk_gait
        s = run_free_walk(gait_of(params=params), zmp_passes=passes, params=params).summary()
        keys = ("zmp_rms_error_m", "zmp_max_error_m", "max_tracking_error_deg", "foot_slip_m")
        figures = {k: np.array(float(s[k])) for k in keys}  # type: ignore[arg-type]
        figures["fell"] = np.array(float(bool(s["fell"])))
        return figures

    inputs = {"walk": name, "zmp_passes": passes, "params": params.as_dict()}
    return {k: float(v) for k, v in context.cache.arrays(inputs, run).items()}


def free_walk_figures(context: ReproduceContext) -> dict[str, dict[str, float]]:
    """The four free walks' figures (Table 4.1 and brisk, thesis plan and corrected)."""
    params = shipped_parameters()
    return {name: _walk_figures(context, name, params) for name in _WALKS}


def _physics(context: ReproduceContext) -> Row:
    walks = free_walk_figures(context)
    rms = {name: w["zmp_rms_error_m"] * 1e3 for name, w in walks.items()}
    fell = [name for name, w in walks.items() if w["fell"]]
    return Row(
        id="s001.sec_4_3.physics",
        thesis=THESIS,
        ref="§4.3 (the walk is simulated kinematically; no dynamics)",
        title="the Table 4.1 walk and a brisk walk in MuJoCo: centre of pressure against plan",
        thesis_value="none: the thesis simulates the pattern in Matlab without dynamics",
        ours=(
            f"CoP RMS vs plan: Table 4.1 {rms['table_4_1']:.1f} mm (thesis plan) / "
            f"{rms['table_4_1_corrected']:.1f} mm (leg masses corrected); brisk "
            f"{rms['brisk']:.1f} / {rms['brisk_corrected']:.1f} mm; fell: {fell or 'none'}"
        ),
        difference="—",
        status=Status.OURS,
        tolerance="—",
        explanation=(
            "The thesis has no such result: its ZMP is the cart-table model's, simulated "
            "kinematically, so there is nothing to reproduce and nothing missing from its "
            "text. These are the project's physics checks of the same plan (docs/physics.md), "
            "kept in the report so that the regression test holds them."
        ),
        evidence="biped walk --json; biped walk --zmp-passes 0; biped walk --gait brisk",
        values={f"{name}_cop_rms_mm": v for name, v in rms.items()},
    )


ROWS: tuple[RowSpec, ...] = (
    RowSpec("s001.sec_5_1_5.observer", "Figs. 5.4-5.7", _observer, 3.0),
    _controller_row("lq_observer"),
    *PID_ROWS,
    RowSpec("s001.sec_4_3.physics", "§4.3", _physics, 60.0, separate=True),
)
"""seed 001's rows of §5.1.5 and the physics walks."""
