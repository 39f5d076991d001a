"""What every walk report is made of: plots of joints and errors, tables, files.

Each robot's package writes its own report folder from these parts
(:mod:`biped.robots.spatial10.report`, :mod:`biped.robots.planar6.hung_report`,
:mod:`biped.robots.planar6.free_report`, :mod:`biped.robots.model_file.walk3d_report`); the
other plots are in :mod:`biped.report.walk_plots`, the page in :mod:`biped.report.walk_page`;
the video is :mod:`biped.report.video`'s.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from biped.report.figures import figure_axes
from biped.report.files import atomic_write

__all__ = [
    "error_grid",
    "joint_grid",
    "save_figure",
    "write_text",
]

Array = NDArray[np.float64]


def save_figure(figure: Figure, path: Path) -> Path:
    """Write ``figure`` as a PNG at ``path``, atomically.

    Args:
        figure: The figure.
        path: Destination file.
    """
    return atomic_write(path, lambda stream: figure.savefig(stream, format="png", dpi=100))


def joint_grid(
    t: Array, ref: Array, actual: Array | None, names: tuple[str, ...], title: str
) -> Figure:
    """Each joint's measured angle over the desired one, in [deg], two columns.

    At a small error the two lines lie on each other: :func:`error_grid` draws the difference.

    Args:
        t: Times in [s], shape (n,).
        ref: Desired angles in [rad], shape (n, k).
        actual: Measured angles in [rad], shape (n, k); None for a plan alone.
        names: The k joint names.
        title: Figure title.
    """
    cols = 2
    rows = (len(names) + 1) // cols
    figure, axes = figure_axes(rows, cols, figsize=(10.0, 1.2 + 1.7 * rows), sharex=True)
    for j, (name, ax) in enumerate(zip(names, np.ravel(axes), strict=False)):
        ax.plot(t, np.degrees(ref[:, j]), color="k", linestyle="--", label="desired (plan)")
        if actual is not None:
            ax.plot(t, np.degrees(actual[:, j]), color="tab:blue", linewidth=0.9, label="measured")
        ax.set_ylabel(f"{name} [deg]", fontsize=8)
        ax.grid(alpha=0.3)
    np.ravel(axes)[0].legend(loc="best", fontsize=7)
    for ax in np.ravel(axes)[-cols:]:
        ax.set_xlabel("time [s]")
    figure.suptitle(title)
    return figure


def error_grid(t: Array, error: Array, names: tuple[str, ...], title: str) -> Figure:
    """Each joint's tracking error (desired minus measured) in [deg], two columns.

    Each panel names its largest error; the lines are ``degrees(error)`` as given.

    Args:
        t: Times in [s], shape (n,).
        error: Desired minus measured angles in [rad], shape (n, k).
        names: The k joint names.
        title: Figure title.
    """
    cols = 2
    rows = (len(names) + 1) // cols
    figure, axes = figure_axes(rows, cols, figsize=(10.0, 1.2 + 1.7 * rows), sharex=True)
    degrees = np.degrees(error)
    for j, (name, ax) in enumerate(zip(names, np.ravel(axes), strict=False)):
        ax.axhline(0.0, color="0.5", linewidth=0.7)
        ax.plot(t, degrees[:, j], color="tab:red", linewidth=0.9)
        worst = float(np.nanmax(np.abs(degrees[:, j]))) if degrees.shape[0] else 0.0
        ax.text(
            0.99,
            0.95,
            f"largest {worst:.3g} deg",
            transform=ax.transAxes,
            ha="right",
            va="top",
            fontsize=7,
            color="0.25",
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.0},
        )
        ax.set_ylabel(f"{name} [deg]", fontsize=8)
        ax.grid(alpha=0.3)
    for ax in np.ravel(axes)[-cols:]:
        ax.set_xlabel("time [s]")
    figure.suptitle(title)
    return figure


def write_text(path: Path, text: str) -> Path:
    """Write UTF-8 ``text`` at ``path``, atomically.

    Args:
        path: Destination file.
        text: The text.
    """

    def write(stream: IO[bytes]) -> None:
        stream.write(text.encode("utf-8"))

    return atomic_write(path, write)
