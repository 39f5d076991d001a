"""What ``biped reproduce`` computes of seed 001's PID step responses (§5.1.5, Figs. 5.11-5.16).

The thesis prints the PID's gains (5.14), Table 5.1's motor and, of the unbounded run, the
voltage's range (-2000 … 4100 V, Fig. 5.13); the sampling time T of (5.14) and the step's
amplitude are lost. The loop is linear while unbounded, so the ratio of the smallest to the
largest voltage depends on T alone and the voltage scales with the step: T is the one at
which our ratio is the printed -2000 / 4100, and the step is the one whose peak is 4100 V
there (:func:`pid_sweep`). Both rows are judged at that T and step, the thesis' own system as
far as its text fixes it; the project's assumed T = 0.1 ms and 1 rad step are beside them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from biped.params import ParameterSet
from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status
from biped.robots.theses import printed

__all__ = ["PID_ROWS", "PidSweep", "pid_sweep"]

THESIS = "seed 001"
_SEC = "s001_sec_5_1_5"
_GRID_S = tuple(float(t) for t in np.geomspace(2e-5, 2.6e-4, 10))
"""The sampling times swept [s]: from 20 µs to the edge of stability (about 0.27 ms)."""


@dataclass(frozen=True)
class PidSweep:
    """The unbounded PID over T, and the T and step the printed voltage range fixes.

    Attributes:
        swept_s: The sampling times run [s].
        overshoot_pct: The unbounded step's overshoot at each [%] (None where unstable).
        ratio: Smallest over largest voltage at each (None where unstable).
        sample_time_s: The T at which the ratio is the printed one [s]; None if none is.
        step_rad: The step whose largest voltage is the printed 4100 V at that T [rad].
        unbounded: Overshoot [%], settling time [s], smallest and largest voltage [V] there.
        bounded: Overshoot [%] and settling time [s] of the ±24 V PID at that T and step.
    """

    swept_s: tuple[float, ...]
    overshoot_pct: tuple[float | None, ...]
    ratio: tuple[float | None, ...]
    sample_time_s: float | None
    step_rad: float | None
    unbounded: tuple[float | None, float | None, float, float] | None
    bounded: tuple[float | None, float | None] | None


def pid_sweep() -> PidSweep:
    """Sweep T, find the T and step of the printed voltage range, and run both PIDs there."""
    from scipy.optimize import brentq

    from biped.actuation.study import STUDY_FILE, StudyConfig, run_study

    params = ParameterSet.shipped(STUDY_FILE)
    target = printed(_SEC, "pid_v_min") / printed(_SEC, "pid_v_max")

    def unbounded(t_s: float, step: float = 1.0) -> tuple[float | None, float | None, float]:
        config = StudyConfig.load(params, pid_sample_time_s=t_s, step_rad=step)
        m = run_study(config, params=params).metrics["pid_unbounded"]
        if not m.stable or m.min_voltage_v is None or m.max_voltage_v is None:
            return None, None, 0.0
        return m.overshoot_pct, m.min_voltage_v / m.max_voltage_v, m.max_voltage_v

    runs = [unbounded(t) for t in _GRID_S]
    ratios = tuple(r for _, r, _ in runs)
    found: float | None = None
    for i in range(len(_GRID_S) - 1):
        low, high = ratios[i], ratios[i + 1]
        if low is not None and high is not None and (low - target) * (high - target) <= 0.0:
            found = float(
                brentq(
                    lambda t: float(unbounded(t)[1] or 0.0) - target,
                    _GRID_S[i],
                    _GRID_S[i + 1],
                    xtol=1e-8,
                )
            )
            break
    if found is None:
        return PidSweep(_GRID_S, tuple(o for o, _, _ in runs), ratios, None, None, None, None)
    _, _, v_max_per_rad = unbounded(found)
    step = printed(_SEC, "pid_v_max") / v_max_per_rad
    at = run_study(
        StudyConfig.load(params, pid_sample_time_s=found, step_rad=step), params=params
    ).metrics
    u, b = at["pid_unbounded"], at["pid_bounded"]
    return PidSweep(
        swept_s=_GRID_S,
        overshoot_pct=tuple(o for o, _, _ in runs),
        ratio=ratios,
        sample_time_s=found,
        step_rad=step,
        unbounded=(
            u.overshoot_pct,
            u.settling_s,
            float(u.min_voltage_v or 0.0),
            float(u.max_voltage_v or 0.0),
        ),
        bounded=(b.overshoot_pct, b.settling_s),
    )


def _shared(context: ReproduceContext) -> PidSweep:
    found = context.shared("s001.pid_sweep", pid_sweep)
    if not isinstance(found, PidSweep):
        raise TypeError("the shared PID sweep is not a PidSweep")
    return found


def _within(ours: float | None, thesis: float) -> bool:
    return ours is not None and abs(ours - thesis) <= 0.3 * abs(thesis)


def _text(value: float | None, unit: str, digits: str = ".3g") -> str:
    return "—" if value is None else f"{value:{digits}} {unit}"


def _pid_row(name: str) -> RowSpec:
    bounded = name == "pid_bounded"
    figures_ref = "Figs. 5.14-5.16" if bounded else "Figs. 5.11-5.13"
    keys = ("bounded_overshoot", "bounded_settles") if bounded else ("pid_overshoot", "pid_settles")

    def compute(context: ReproduceContext) -> Row:
        from biped.robots.spatial10.reproduce_shared import motor_study

        sweep = _shared(context)
        study = motor_study(context)
        assumed = study.metrics[name]
        over_t, settle_t = printed(_SEC, keys[0]), printed(_SEC, keys[1])
        v_min, v_max = printed(_SEC, "pid_v_min"), printed(_SEC, "pid_v_max")
        thesis = f"overshoot {over_t:g} %, settles in {settle_t:g} s"
        if not bounded:
            thesis += f", V from {v_min:g} to {v_max:g} V"
        stable = [o for o in sweep.overshoot_pct if o is not None]
        least = min(stable) if stable else None
        at: tuple[float | None, float | None] | None = (
            None if sweep.unbounded is None else (sweep.bounded if bounded else sweep.unbounded[:2])
        )
        ok = at is not None and _within(at[0], over_t) and _within(at[1], settle_t)
        figures: tuple[Figure, ...] = ()
        if context.figures:
            from biped.robots.spatial10.thesis_figures import step_figure

            figures = (step_figure(study, name, figures_ref),)
        if sweep.sample_time_s is None or at is None or sweep.step_rad is None:
            ours = "no T gives the printed voltage range's ratio"
        else:
            ours = (
                f"at T = {sweep.sample_time_s * 1e3:.4f} ms and a {sweep.step_rad:.3f} rad step "
                f"(the printed V range): overshoot {_text(at[0], '%', '.1f')}, settles in "
                f"{_text(at[1], 's')}"
            )
            if not bounded and sweep.unbounded is not None:
                ours += f", V from {sweep.unbounded[2]:.0f} to {sweep.unbounded[3]:.0f} V"
        ours += (
            f"; at the assumed T = {assumed.sample_time_s * 1e3:g} ms, 1 rad: overshoot "
            f"{_text(assumed.overshoot_pct, '%', '.1f')}, settles in "
            f"{_text(assumed.settling_s, 's')}"
        )
        return Row(
            id=f"s001.sec_5_1_5.{name}",
            thesis=THESIS,
            ref=f"§5.1.5, {figures_ref}, pp. 139-142",
            title=("PID bounded to ±24 V" if bounded else "PID, unbounded")
            + ": step response of Table 5.1's motor, at the T and step the printed voltage "
            "range fixes",
            thesis_value=thesis,
            ours=ours,
            difference="—"
            if at is None or at[0] is None
            else f"overshoot {at[0] - over_t:+.1f} points",
            status=Status.REPRODUCED if ok else Status.UNEXPLAINED,
            tolerance="±30 % of the overshoot and of the settling time, at the T whose "
            f"smallest / largest voltage is the printed {v_min:g} / {v_max:g} and the step "
            f"whose largest is {v_max:g} V",
            explanation=(
                "The thesis' gains and motor are printed; T and the step are not, but the "
                f"printed voltage range fixes both: {v_min:g} / {v_max:g} = "
                f"{v_min / v_max:.3f} is our smallest / largest voltage at T = "
                + _text(
                    None if sweep.sample_time_s is None else sweep.sample_time_s * 1e3, "ms", ".4f"
                )
                + ", and "
                + _text(sweep.step_rad, "rad", ".3f")
                + f" gives {v_max:g} V there. "
                + (
                    "At that T and step the response is the printed one within the tolerance"
                    + (
                        f" (overshoot {at[0]:.1f} % against {over_t:g} %, settling "
                        f"{at[1]:.4f} s against {settle_t:g} s, the band "
                        f"{0.7 * settle_t:.3f}-{1.3 * settle_t:.3f} s)"
                        if at is not None and at[0] is not None and at[1] is not None
                        else ""
                    )
                    + (
                        "; the unbounded PID at the same T does not match (row "
                        "s001.sec_5_1_5.pid_unbounded), so this agreement does not confirm T."
                        if bounded
                        else "."
                    )
                    if ok
                    else "There the response is not the printed one, and no T gives it: over "
                    f"T from {sweep.swept_s[0] * 1e3:g} to {sweep.swept_s[-1] * 1e3:.2f} ms the "
                    "unbounded overshoot is never below "
                    + _text(least, "%", ".1f")
                    + f" against the printed {printed(_SEC, 'pid_overshoot'):g} %. The cause "
                    "(another PID form than (5.14), another motor model) is not found."
                )
            ),
            evidence="biped.robots.spatial10.reproduce_pid.pid_sweep()",
            values={
                "overshoot_pct": float(np.nan if at is None or at[0] is None else at[0]),
                **({} if sweep.sample_time_s is None else {"sample_time_s": sweep.sample_time_s}),
                **({} if least is None or bounded else {"least_unbounded_overshoot_pct": least}),
            },
            figures=figures,
        )

    return RowSpec(f"s001.sec_5_1_5.{name}", figures_ref, compute, 3.0 if not bounded else 1.0)


PID_ROWS: tuple[RowSpec, ...] = (_pid_row("pid_unbounded"), _pid_row("pid_bounded"))
"""seed 001's PID rows of §5.1.5, in the thesis' order."""
