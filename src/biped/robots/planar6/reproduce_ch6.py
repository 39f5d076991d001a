"""What ``biped reproduce`` computes of seed 000's Figs. 6.2-6.49: one row per figure.

Chapter 6 draws each joint of the hung robot under each gain set twice: the desired and the
real angle (*tracking performance*) and their difference (*tracking error*), against time in
ms, the angles in degrees. Figs. 6.2-6.25 are the PD sets I and II, Figs. 6.26-6.49 the PID
sets; in each block of 24, twelve performance figures come first, then twelve error figures,
joint by joint (right ankle, knee, hip, then left), set I before set II (the List of
Figures, p. viii).

The figures' traces are images the text does not carry, so the one number each error figure
gives is the one Tables 6.1-6.2 print: its largest steady-state error. Each error row sets
ours beside it: within the tolerance of :func:`tolerance_deg` it agrees by a model with
assumed parameters (:func:`assumed_parameters`), outside it it differs, unexplained; each
performance row draws ours and says what is missing. The runs are the table rows'
(:func:`hung_run`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from biped.report.reproduce import Figure, ReproduceContext, Row, RowSpec, Status, model_status
from biped.robots.planar6.params import JOINTS
from biped.robots.planar6.reproduce import (
    THESIS,
    assumed_parameters,
    hung_run,
    printed_deg,
    tolerance_deg,
)

if TYPE_CHECKING:
    from biped.robots.planar6.hung import HungResult

__all__ = ["ROWS", "figure_number"]

_SETS = ("I", "II")
# The thesis' joint order in each block of twelve figures: (joint, side).
_ORDER = (
    ("ankle", "right"),
    ("knee", "right"),
    ("hip", "right"),
    ("ankle", "left"),
    ("knee", "left"),
    ("hip", "left"),
)
_FIRST = {"pd": 2, "pid": 26}
_TABLE = {"pd": "6_1", "pid": "6_2"}
_KINDS = ("performance", "error")


def figure_number(family: str, kind: str, joint: int, gain_set: int) -> int:
    """The number n of the thesis' Fig. 6.n.

    Args:
        family: ``"pd"`` or ``"pid"``.
        kind: ``"performance"`` (desired and real angle) or ``"error"``.
        joint: Index in the thesis' order (right ankle, knee, hip, left ankle, knee, hip).
        gain_set: 0 for control parameters I, 1 for II.
    """
    return _FIRST[family] + 12 * _KINDS.index(kind) + 2 * joint + gain_set


def _column(joint: str, side: str) -> int:
    return JOINTS.index(f"{side[0]}_{joint}")


def _spec(family: str, kind: str, joint: int, gain_set: int) -> RowSpec:
    number = figure_number(family, kind, joint, gain_set)
    name, side = _ORDER[joint]
    controller = f"{family}_{_SETS[gain_set]}"
    row_id = f"s000.fig_6_{number}"
    label = f"{side} {name}, {family.upper()}, control parameters {_SETS[gain_set]}"

    def compute(context: ReproduceContext) -> Row:
        result = hung_run(context, controller)
        column = _column(name, side)
        figures: tuple[Figure, ...] = ()
        if context.figures:
            figures = (_figure(result, column, kind, number, label),)
        if kind == "error":
            return _error_row(row_id, number, label, result, (name, side), family, figures)
        return _performance_row(row_id, number, label, result, column, family, figures)

    return RowSpec(row_id, f"Fig. 6.{number}", compute, 0.3)


def _error_row(
    row_id: str,
    number: int,
    label: str,
    result: HungResult,
    joint: tuple[str, str],
    family: str,
    figures: tuple[Figure, ...],
) -> Row:
    name, side = joint
    column = _column(name, side)
    table = _TABLE[family]
    controller = result.controller
    thesis, digits = printed_deg(controller, name, side)
    ours = float(result.max_steady_error_deg[column])
    tolerance = tolerance_deg()
    status = model_status(abs(ours - thesis) <= tolerance)
    assumed = assumed_parameters()
    other = "left" if side == "right" else "right"
    other_thesis, other_digits = printed_deg(controller, name, other)
    other_ours = float(result.max_steady_error_deg[_column(name, other)])
    performance = number - 12
    measured = (
        f"Measured: ours {ours:.2f}° against the printed {digits}° (×{ours / thesis:.2f}, "
        f"{ours - thesis:+.2f}° against ±{tolerance:.3g}°); the same joint of the {other} leg "
        f"{other_ours:.2f}° against the printed {other_digits}° (×{other_ours / other_thesis:.2f})."
    )
    if status is Status.MODEL:
        explanation = (
            f"Within the tolerance by {tolerance - abs(ours - thesis):.2f}°, computed by the "
            f"MuJoCo model of the hung robot with {assumed} assumed parameters (planar6.toml): "
            f"agreement by a model, not a reproduction of the measurement. {measured}"
        )
    else:
        explanation = (
            f"Outside the tolerance, and no cause has been measured: ours is the MuJoCo model "
            f"of the hung robot with {assumed} assumed parameters (planar6.toml), which are "
            f"not identified on the robot. {measured}"
        )
    return Row(
        id=row_id,
        thesis=THESIS,
        ref=f"Fig. 6.{number}, §6.{1 if family == 'pd' else 2}; Table {table.replace('_', '.')}",
        title=f"tracking error, {label}: largest steady-state error [deg]",
        thesis_value=f"{digits}° (Table {table.replace('_', '.')}, read off this figure)",
        ours=f"{ours:.2f}° in the steady window; {result.max_error_deg[column]:.2f}° over the "
        "whole walk",
        difference=f"{ours - thesis:+.2f}°",
        status=status,
        tolerance=f"±{tolerance:.3g}°: the thesis' own spread between its two legs under the "
        "same gains (the largest |right - left| of Tables 6.1-6.2); ours by a model with "
        f"{assumed} assumed parameters",
        explanation=f"{explanation} The desired and real angles are row s000.fig_6_{performance}.",
        evidence=f"biped walk --robot planar6 --hung --controller {controller} --json",
        values={"steady_error_deg": ours, "assumed_parameters": float(assumed)},
        figures=figures,
    )


def _performance_row(
    row_id: str,
    number: int,
    label: str,
    result: HungResult,
    column: int,
    family: str,
    figures: tuple[Figure, ...],
) -> Row:
    desired = np.degrees(result.q_ref[:, column])
    real = np.degrees(result.q[:, column])
    rms = float(np.sqrt(np.mean((desired - real) ** 2)))
    return Row(
        id=row_id,
        thesis=THESIS,
        ref=f"Fig. 6.{number}, §6.{1 if family == 'pd' else 2}",
        title=f"tracking performance, {label}: desired and real angle [deg] against time [ms]",
        thesis_value="figure only; no value printed",
        ours=f"desired {desired.min():.1f} … {desired.max():.1f}°, real {real.min():.1f} … "
        f"{real.max():.1f}°, RMS error {rms:.2f}° over {1e3 * result.t[-1]:.0f} ms",
        difference="—",
        status=Status.MISSING,
        tolerance="—",
        explanation=(
            "The measured angles are only in the figure's image; the text keeps its axis "
            "title ('Time (ms)') and nothing of the traces, nor how long the robot walked. "
            "The desired angle is the pattern of chapter 4 (row s000.figs_4_3_4_18); the one "
            "number the real angle gives, its largest steady error, is compared in row "
            f"s000.fig_6_{number + 12}."
        ),
        evidence=f"biped walk --robot planar6 --hung --controller {result.controller} --out DIR",
        values={"rms_error_deg": rms},
        figures=figures,
    )


def _figure(result: HungResult, column: int, kind: str, number: int, label: str) -> Figure:
    from biped.report.figures import fixed_axes, png_bytes

    fig, ax = fixed_axes(figsize=(5.0, 3.0))
    t_ms = result.t * 1e3
    desired = np.degrees(result.q_ref[:, column])
    real = np.degrees(result.q[:, column])
    if kind == "error":
        ax.plot(t_ms, desired - real)
        ax.axvspan(*(1e3 * np.array(result.steady_window_s)), alpha=0.1, label="steady window")
        ax.set_ylabel("Tracking error (degree)")
        ax.legend(loc="upper right")
        what = "Tracking error"
    else:
        ax.plot(t_ms, desired, label="desired")
        ax.plot(t_ms, real, "--", label="real")
        ax.set_ylabel("Angle (degree)")
        ax.legend(loc="upper right")
        what = "Tracking performance"
    ax.set_xlabel("Time (ms)")
    ax.set_xlim(0.0, t_ms[-1])
    ax.grid(True)
    caption = f"Fig. 6.{number}: {what.lower()} for the {label} (ours)"
    ax.set_title(f"{what}, {label}", fontsize=9)
    return Figure(f"fig_6_{number}", caption, png_bytes(fig))


ROWS: tuple[RowSpec, ...] = tuple(
    _spec(family, kind, joint, gain_set)
    for family in ("pd", "pid")
    for kind in _KINDS
    for joint in range(6)
    for gain_set in (0, 1)
)
"""One row per figure of Figs. 6.2-6.49, in the thesis' order."""
