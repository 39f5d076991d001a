"""Figures without pyplot: no global state, no GUI backend, safe on a headless machine."""

from __future__ import annotations

import io
from typing import Any, Literal

from matplotlib.figure import Figure

__all__ = ["figure_axes", "fixed_axes", "png_bytes"]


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


def fixed_axes(
    figsize: tuple[float, float],
    rect: tuple[float, float, float, float] = (0.15, 0.16, 0.81, 0.74),
) -> tuple[Figure, Any]:
    """A new figure with one axes at a fixed place: no layout engine, half the drawing time.

    For the many small figures of a report (one line plot each), whose labels fit the
    default margins.

    Args:
        figsize: Size (width, height) in [in].
        rect: The axes' (left, bottom, width, height) as shares of the figure.

    Returns:
        The figure and its axes.
    """
    figure = Figure(figsize=figsize)
    return figure, figure.add_axes(rect)


def png_bytes(figure: Figure, dpi: int = 90) -> bytes:
    """The figure as PNG bytes (for embedding in a page).

    Args:
        figure: The figure.
        dpi: Resolution in dots per inch.
    """
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
