"""Our figures of seed 001's results, drawn in the layout of the thesis' own.

Same quantities on the same axes and in the thesis' units (time in [sec], ZMP and COM in
[m], joint angles in [deg], the motor's angle in [rad] and voltage in [V]), so a reader can
hold each beside the printed figure it names.
"""

from __future__ import annotations

import numpy as np

from biped.actuation.study import StudyResult
from biped.control.preview import PreviewServo, run_preview
from biped.gait.zmp import ZmpReference
from biped.gait.zmp_study import ZmpStudy
from biped.report.figures import figure_axes, png_bytes
from biped.report.reproduce import Figure
from biped.robots.spatial10.gait import Spatial10Walk

__all__ = [
    "k2_figure",
    "observer_figure",
    "preview_study_figures",
    "reference_figure",
    "step_figure",
    "walk_figures",
]

_THETA = ("θ1", "θ2", "θ3", "θ4", "θ5", "θ6", "θ7", "θ8", "θ9", "θ10")


def reference_figure(reference: ZmpReference, name: str, what: str) -> Figure:
    """Fig. 3.4 (or 4.9): the ZMP reference's x and y against time.

    Args:
        reference: The reference.
        name: The figure's file stem.
        what: Its caption's start (``"Fig. 3.4: rectangular"``).
    """
    fig, axes = figure_axes(2, 1, figsize=(7.0, 4.5), sharex=True)
    for ax, axis, col in zip(axes, "xy", (0, 1), strict=True):
        ax.plot(reference.t, reference.zmp[:, col])
        ax.set_ylabel(f"{axis} ZMP reference [m]")
        ax.grid(True)
    axes[-1].set_xlabel("time [sec]")
    return Figure(name, f"{what} ZMP reference input trajectory versus time", png_bytes(fig))


def k2_figure(exact: PreviewServo, printed_plant: PreviewServo) -> Figure:
    """Fig. 3.32: the preview gain K2(i) against i.

    Args:
        exact: The servo on the exact plant.
        printed_plant: The servo on the plant as printed.
    """
    fig, ax = figure_axes(figsize=(6.0, 3.2))
    i = np.arange(1, exact.n_preview + 1)
    ax.plot(i, exact.k_preview, label="exact plant, Q_e = 0.1 (the walk's)")
    ax.plot(i, printed_plant.k_preview, "--", label="printed plant, Q = 0.12 (the thesis')")
    ax.set_xlabel("N")
    ax.set_ylabel("K2")
    ax.grid(True)
    ax.legend()
    return Figure("fig_3_32", "Fig. 3.32: feed-forward gain K2 against N", png_bytes(fig))


def preview_study_figures(study: ZmpStudy, printed_servo: PreviewServo) -> tuple[Figure, ...]:
    """Figs. 3.57-3.62 (N = 2000): x and y ZMP reference, ZMP, COM and the ZMP error.

    Args:
        study: The §3.5 study.
        printed_servo: The thesis' servo on the plant as printed.
    """
    pattern = study.patterns[-1]
    t = pattern.t
    reference = study.reference.zmp
    x0 = np.zeros((2, 3))
    x0[:, 0] = reference[0]
    on_printed = run_preview(printed_servo, reference, x0=x0).y
    fig, axes = figure_axes(2, 2, figsize=(10.0, 5.5))
    for col, axis in enumerate("xy"):
        ax = axes[0, col]
        ax.plot(t, reference[:, col], label="reference")
        ax.plot(t, pattern.zmp[:, col], "--", label="ZMP")
        ax.plot(t, pattern.com[:, col], ":", label="COM")
        ax.set_ylabel(f"{axis} [m]")
        ax.legend()
        ax.grid(True)
        ax = axes[1, col]
        ax.plot(t, pattern.zmp_error[:, col] * 1e3, label="exact plant, Q_e = 0.1")
        ax.plot(t, (reference[:, col] - on_printed[:, col]) * 1e3, label="printed plant")
        ax.set_ylabel(f"{axis} ZMP error [mm]")
        ax.set_xlabel("time [sec]")
        ax.legend()
        ax.grid(True)
    return (
        Figure(
            "figs_3_57_3_62",
            f"Figs. 3.57-3.62 ({study.rows[-1].setting}): ZMP reference, ZMP and COM (top), "
            "ZMP error (bottom), x left, y right",
            png_bytes(fig),
        ),
    )


def walk_figures(walk: Spatial10Walk) -> tuple[Figure, ...]:
    """Figs. 4.10-4.15 (ZMP and COM), 4.16-4.25 (joint angles) and 4.26 (COM path)."""
    com = walk.com
    every = slice(None, None, 10)  # 10 ms of a 1 ms plan: the figures' resolution
    t = com.t[every]
    fig, axes = figure_axes(2, 2, figsize=(10.0, 5.5))
    for col, axis in enumerate("xy"):
        ax = axes[0, col]
        ax.plot(t, com.zmp_reference[every, col], label="reference")
        ax.plot(t, com.zmp[every, col], "--", label="ZMP")
        ax.plot(t, com.com[every, col], ":", label="COM")
        ax.set_ylabel(f"{axis} [m]")
        ax.legend()
        ax.grid(True)
        ax = axes[1, col]
        ax.plot(com.t, com.zmp_error[:, col] * 1e3)
        ax.set_ylabel(f"{axis} ZMP error [mm]")
        ax.set_xlabel("time [sec]")
        ax.grid(True)
    zmp = Figure(
        "figs_4_10_4_15",
        "Figs. 4.10-4.15: x (left) and y (right) ZMP reference, ZMP and COM, and the ZMP error "
        "(Q_e = 0.1, exact plant)",
        png_bytes(fig),
    )
    fig, axes = figure_axes(5, 2, figsize=(10.0, 11.0), sharex=True)
    q = np.degrees(walk.joints.q[every])
    for j in range(10):
        ax = axes[j % 5, j // 5]
        ax.plot(walk.joints.t[every], q[:, j])
        ax.set_ylabel(f"{_THETA[j]} [deg]")
        ax.grid(True)
    for ax in axes[-1]:
        ax.set_xlabel("time [sec]")
    joints = Figure(
        "figs_4_16_4_25",
        "Figs. 4.16-4.25: joint angles θ1…θ10 (right leg left column, left leg right column)",
        png_bytes(fig),
    )
    fig, ax = figure_axes(figsize=(7.0, 3.5))
    ax.plot(com.zmp_reference[:, 0], com.zmp_reference[:, 1], label="ZMP reference")
    ax.plot(walk.pelvis_m[:, 0], walk.pelvis_m[:, 1], "--", label="centre of pelvis link")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend()
    ax.grid(True)
    path = Figure(
        "fig_4_26", "Fig. 4.26: the pelvis centre on the horizontal plane", png_bytes(fig)
    )
    return zmp, joints, path


def observer_figure(study: StudyResult) -> Figure:
    """Figs. 5.4-5.7: the observer's states against the motor's, from a wrong start."""
    run = study.observer_run
    fig, axes = figure_axes(2, 2, figsize=(10.0, 5.5))
    names = ("θ [rad]", "θ̇ [rad/s]", "θ̈ [rad/s²]")
    estimate = run.estimate if run.estimate is not None else np.full_like(run.state, np.nan)
    for k in range(3):
        ax = axes[k // 2, k % 2]
        ax.plot(run.t, run.state[:, k], label="motor")
        ax.plot(run.t, estimate[:, k], "--", label="observer")
        ax.set_ylabel(names[k])
        ax.legend()
        ax.grid(True)
    ax = axes[1, 1]
    ax.plot(run.t, estimate[:, 0] - run.state[:, 0])
    ax.set_ylabel("output error [rad]")
    for ax in axes[1]:
        ax.set_xlabel("time [sec]")
    ax.grid(True)
    return Figure(
        "figs_5_4_5_7", "Figs. 5.4-5.7: observer and motor states, output error", png_bytes(fig)
    )


def step_figure(study: StudyResult, controller: str, figures: str) -> Figure:
    """Figs. 5.8-5.16: reference and output, tracking error, control signal V.

    Args:
        study: The §5.1.5 study.
        controller: Its controller name.
        figures: The thesis' figures it answers (``"Figs. 5.8-5.10"``).
    """
    run = study.steps[controller]
    fig, axes = figure_axes(1, 3, figsize=(12.0, 3.4))
    axes[0].plot(run.t, run.reference, label="reference")
    axes[0].plot(run.t, run.y, "--", label="output")
    axes[0].set_ylabel("angle [rad]")
    axes[0].legend()
    axes[1].plot(run.t, run.reference - run.y)
    axes[1].set_ylabel("tracking error [rad]")
    axes[2].plot(run.t, run.voltage)
    axes[2].set_ylabel("V [V]")
    for ax in axes:
        ax.set_xlabel("time [sec]")
        ax.set_xlim(0.0, 0.2)
        ax.grid(True)
    name = figures.replace("Figs. ", "figs_").replace(".", "_").replace("-", "_")
    return Figure(name, f"{figures}: step response of {controller}", png_bytes(fig))
