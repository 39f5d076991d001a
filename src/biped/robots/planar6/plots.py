"""Plots of a planar6 walk in the manner of seed 000, Figs 4.3-4.18."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from biped.report.figures import figure_axes
from biped.report.files import atomic_write
from biped.robots.planar6.gait import Planar6Walk

__all__ = ["save_walk_plots"]

Array = NDArray[np.float64]


def _save(figure: Figure, path: Path) -> Path:
    atomic_write(path, lambda stream: figure.savefig(stream, format="png", dpi=110))
    return path


def _pair(t: Array, right: Array, left: Array, ylabel: str, title: str) -> Figure:
    figure, axes = figure_axes(figsize=(7.0, 3.2), layout="constrained")
    axes.plot(t, right, label="right", color="tab:red")
    axes.plot(t, left, label="left", color="tab:blue", linestyle="--")
    axes.set_xlabel("t [s]")
    axes.set_ylabel(ylabel)
    axes.set_title(title)
    axes.grid(alpha=0.3)
    axes.legend(loc="best")
    return figure


def save_walk_plots(walk: Planar6Walk, folder: Path) -> list[Path]:
    """Write the task-space and joint plots of a walk as PNG files; returns their paths.

    Args:
        walk: The planned walk.
        folder: Destination folder (created if missing).
    """
    t = walk.pattern.t
    pose, vel = walk.pattern.pose, walk.pattern.velocity
    deg = np.degrees
    q, dq = walk.joints.q, walk.joints.dq
    plots = [
        (
            "foot_x.png",
            pose.right_ankle_xz[:, 0],
            pose.left_ankle_xz[:, 0],
            "x [m]",
            "Ankle x (Fig 4.3)",
        ),
        (
            "foot_vx.png",
            vel.right_ankle_xz[:, 0],
            vel.left_ankle_xz[:, 0],
            "ẋ [m/s]",
            "Ankle x velocity (Fig 4.4)",
        ),
        (
            "foot_z.png",
            pose.right_ankle_xz[:, 1],
            pose.left_ankle_xz[:, 1],
            "z [m]",
            "Ankle z (Fig 4.5)",
        ),
        (
            "foot_vz.png",
            vel.right_ankle_xz[:, 1],
            vel.left_ankle_xz[:, 1],
            "ż [m/s]",
            "Ankle z velocity (Fig 4.6)",
        ),
        (
            "foot_pitch.png",
            deg(pose.right_foot_pitch),
            deg(pose.left_foot_pitch),
            "pitch [deg]",
            "Foot pitch (Fig 4.7)",
        ),
        (
            "foot_pitch_rate.png",
            deg(vel.right_foot_pitch),
            deg(vel.left_foot_pitch),
            "rate [deg/s]",
            "Foot pitch rate (Fig 4.8)",
        ),
        ("ankle_angle.png", deg(q[:, 0]), deg(q[:, 5]), "angle [deg]", "Ankle joints (Fig 4.17)"),
        (
            "ankle_speed.png",
            deg(dq[:, 0]),
            deg(dq[:, 5]),
            "speed [deg/s]",
            "Ankle joint speeds (Fig 4.18)",
        ),
        ("knee_angle.png", deg(q[:, 1]), deg(q[:, 4]), "angle [deg]", "Knee joints (Fig 4.13)"),
        (
            "knee_speed.png",
            deg(dq[:, 1]),
            deg(dq[:, 4]),
            "speed [deg/s]",
            "Knee joint speeds (Fig 4.14)",
        ),
        ("hip_angle.png", deg(q[:, 2]), deg(q[:, 3]), "angle [deg]", "Hip joints (Fig 4.15)"),
        (
            "hip_speed.png",
            deg(dq[:, 2]),
            deg(dq[:, 3]),
            "speed [deg/s]",
            "Hip joint speeds (Fig 4.16)",
        ),
    ]
    paths = [
        _save(_pair(t, right, left, label, title), folder / name)
        for name, right, left, label, title in plots
    ]
    figure, axes = figure_axes(2, 1, figsize=(7.0, 5.0), sharex=True, layout="constrained")
    axes[0].plot(t, pose.hip_xz[:, 0], color="k")
    axes[0].set_ylabel("hip x [m]")
    axes[0].set_title("Hip trajectory (Figs 4.9-4.10)")
    axes[1].plot(t, vel.hip_xz[:, 0], color="k")
    axes[1].set_ylabel("hip ẋ [m/s]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    paths.append(_save(figure, folder / "hip_x.png"))
    return paths
