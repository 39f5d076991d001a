"""The video's fallback drawing: a matplotlib side view (x-z) of the logged body positions.

Used where no OpenGL context opens. One figure is drawn into again for every frame (its
lines moved, the canvas redrawn and read back), so a frame costs one canvas draw and no
image file.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

from biped.report.footage import Footage
from biped.report.video_mujoco import COP_RGBA, ZMP_RGBA

__all__ = ["stick_frames"]

_DPI = 100


def stick_frames(
    footage: Footage, samples: NDArray[np.intp], width: int, height: int
) -> Iterator[NDArray[np.uint8]]:
    """The frames of the logged samples ``samples``, each an RGB image.

    Args:
        footage: What to show (its bodies, chains and markers).
        samples: The logged sample of each frame.
        width: Frame width in [px].
        height: Frame height in [px].
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width / _DPI, height / _DPI), dpi=_DPI)
    canvas = FigureCanvasAgg(figure)
    axes = figure.add_axes((0.07, 0.1, 0.9, 0.86))
    bodies = footage.bodies_m
    x_all, z_all = bodies[..., 0], bodies[..., 2]
    floor_z = float(np.nanmin(z_all)) - 0.03
    x_lo, x_hi = float(np.nanmin(x_all)) - 0.3, float(np.nanmax(x_all)) + 0.3
    z_hi = float(np.nanmax(z_all)) + 0.1
    # Equal scales in x and z, from the axes' size in pixels; room above for the overlay.
    box = axes.get_position()
    width_px, height_px = box.width * width, box.height * height
    scale = max((x_hi - x_lo) / width_px, 1.5 * (z_hi - floor_z + 0.05) / height_px)
    centre = 0.5 * (x_lo + x_hi)
    axes.set_xlim(centre - 0.5 * scale * width_px, centre + 0.5 * scale * width_px)
    axes.set_ylim(floor_z - 0.05, floor_z - 0.05 + scale * height_px)
    axes.axhline(floor_z, color="0.45", linewidth=1.5)
    axes.set_xlabel("x [m]")
    axes.set_ylabel("z [m]")
    axes.grid(alpha=0.3)
    colours = ("tab:blue", "tab:orange", "0.4")
    lines = [
        axes.plot([], [], "-o", markersize=4, linewidth=3, color=colours[i % len(colours)])[0]
        for i, _ in enumerate(footage.chains)
    ]
    zmp = axes.plot([], [], "o", markersize=9, color=ZMP_RGBA[:3])[0]
    cop = axes.plot([], [], "o", markersize=7, color=COP_RGBA[:3])[0]
    for sample in samples:
        for line, chain in zip(lines, footage.chains, strict=True):
            line.set_data(bodies[sample, list(chain), 0], bodies[sample, list(chain), 2])
        for marker, points in ((zmp, footage.zmp_plan_m), (cop, footage.cop_m)):
            if points is not None and np.isfinite(points[sample, 0]):
                marker.set_data([points[sample, 0]], [floor_z])
            else:
                marker.set_data([], [])
        canvas.draw()  # type: ignore[no-untyped-call]
        yield np.asarray(canvas.buffer_rgba())[..., :3].copy()  # type: ignore[no-untyped-call]
