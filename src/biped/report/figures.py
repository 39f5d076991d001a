"""Figures without pyplot: no global state, no GUI backend, safe on a headless machine."""

from __future__ import annotations

from typing import Any, Literal

from matplotlib.figure import Figure

__all__ = ["figure_axes"]


def figure_axes(
    rows: int = 1,
    cols: int = 1,
    *,
    figsize: tuple[float, float],
    dpi: float | None = None,
    sharex: bool = False,
    layout: Literal["constrained", "compressed", "tight"] = "constrained",
) -> tuple[Figure, Any]:
    """A new figure and its axes, as ``pyplot.subplots`` would give them.

    Args:
        rows: Number of rows of axes.
        cols: Number of columns of axes.
        figsize: Size (width, height) in [in].
        dpi: Resolution in dots per inch; matplotlib's default when ``None``.
        sharex: Share the x axis between the axes.
        layout: Matplotlib layout engine.

    Returns:
        The figure and one axes object, or an array of them.
    """
    figure = Figure(figsize=figsize, dpi=dpi, layout=layout)
    return figure, figure.subplots(rows, cols, sharex=sharex)
