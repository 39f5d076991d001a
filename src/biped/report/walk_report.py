"""What every walk report is made of: plots of joints and errors, tables, files.

Each robot's package writes its own report folder from these parts
(:mod:`biped.robots.spatial10.report`, :mod:`biped.robots.planar6.hung_report`,
:mod:`biped.robots.planar6.free_report`, :mod:`biped.robots.model_file.walk3d_report`); the
video is :mod:`biped.report.video`'s.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from biped.report.figures import figure_axes
from biped.report.files import atomic_write
from biped.sim.walk_verdict import WalkVerdict

__all__ = [
    "error_grid",
    "joint_grid",
    "markdown_table",
    "save_figure",
    "verdict_rows",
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


def joint_grid(t: Array, ref: Array, actual: Array, names: tuple[str, ...], title: str) -> Figure:
    """Each joint's measured angle over the desired one, two columns.

    Args:
        t: Times in [s], shape (n,).
        ref: Desired angles in [rad], shape (n, k).
        actual: Measured angles in [rad], shape (n, k).
        names: The k joint names.
        title: Figure title.
    """
    cols = 2
    rows = (len(names) + 1) // cols
    figure, axes = figure_axes(rows, cols, figsize=(10.0, 1.9 * rows), sharex=True)
    for j, (name, ax) in enumerate(zip(names, np.ravel(axes), strict=False)):
        if actual is not None:
            ax.plot(t, np.degrees(actual[:, j]), color="tab:blue", label="measured")
        if ref is not None:
            ax.plot(t, np.degrees(ref[:, j]), color="k", linestyle="--", label="desired")
        ax.set_ylabel(f"{name} [deg]")
        ax.grid(alpha=0.3)
    np.ravel(axes)[0].legend(loc="best", fontsize=7)
    for ax in np.ravel(axes)[-cols:]:
        ax.set_xlabel("t [s]")
    figure.suptitle(title)
    return figure


def error_grid(t: Array, error: Array, names: tuple[str, ...], title: str) -> Figure:
    """Each joint's tracking error, two columns.

    Args:
        t: Times in [s], shape (n,).
        error: Desired minus measured angles in [rad], shape (n, k).
        names: The k joint names.
        title: Figure title.
    """
    cols = 2
    rows = (len(names) + 1) // cols
    figure, axes = figure_axes(rows, cols, figsize=(10.0, 1.9 * rows), sharex=True)
    for j, (name, ax) in enumerate(zip(names, np.ravel(axes), strict=False)):
        ax.plot(t, np.degrees(error[:, j]), color="tab:red")
        ax.set_ylabel(f"{name} [deg]")
        ax.grid(alpha=0.3)
    for ax in np.ravel(axes)[-cols:]:
        ax.set_xlabel("t [s]")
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


def markdown_table(rows: list[tuple[str, str]]) -> str:
    """A two-column Markdown table of (quantity, value) rows."""
    return "| quantity | value |\n|---|---|\n" + "".join(f"| {k} | {v} |\n" for k, v in rows)


def verdict_rows(verdict: WalkVerdict) -> list[tuple[str, str]]:
    """Rows of a summary table: the verdict, then each figure against its limit.

    Args:
        verdict: The walk's verdict.
    """
    rows = [("verdict", verdict.status)]
    rows += [
        (
            f"{c.question}: {c.name}",
            f"{c.value:.4g} (limit {'>=' if c.at_least else '<='} "
            f"{c.limit:.4g}: {'pass' if c.passed else 'FAIL'})",
        )
        for c in verdict.checks
    ]
    return rows
