"""What every walk report is made of: plots of joints and errors, tables, files, the video.

Each robot's package writes its own report folder from these parts
(:mod:`biped.robots.spatial10.report`, :mod:`biped.robots.planar6.hung_report`,
:mod:`biped.robots.planar6.free_report`, :mod:`biped.robots.model_file.walk3d_report`); the
other plots are in :mod:`biped.report.walk_plots`, the page in :mod:`biped.report.walk_page`.

Video: MuJoCo's offscreen renderer when an OpenGL context opens (``MUJOCO_GL=egl`` with
Mesa or a GPU driver), else a matplotlib side view of the logged body positions; both are
written as an animated GIF (no encoder is needed).
"""

from __future__ import annotations

import io
import os
import warnings
from pathlib import Path
from typing import IO, Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray
from PIL import Image

from biped.report.figures import figure_axes
from biped.report.files import atomic_write, write_gif

__all__ = [
    "error_grid",
    "joint_grid",
    "save_figure",
    "save_gif",
    "write_text",
]

Array = NDArray[np.float64]

_FRAMES = 120  # frames of the animation, the walk subsampled evenly
_FRAME_MS = 80


def save_figure(figure: Figure, path: Path) -> Path:
    """Write ``figure`` as a PNG at ``path``, atomically.

    Args:
        figure: The figure.
        path: Destination file.
    """
    return atomic_write(path, lambda stream: figure.savefig(stream, format="png", dpi=100))


def joint_grid(t: Array, ref: Array, actual: Array, names: tuple[str, ...], title: str) -> Figure:
    """Each joint's measured angle over the desired one, in [deg], two columns.

    At a small error the two lines lie on each other: :func:`error_grid` draws the difference.

    Args:
        t: Times in [s], shape (n,).
        ref: Desired angles in [rad], shape (n, k).
        actual: Measured angles in [rad], shape (n, k).
        names: The k joint names.
        title: Figure title.
    """
    cols = 2
    rows = (len(names) + 1) // cols
    figure, axes = figure_axes(rows, cols, figsize=(10.0, 1.2 + 1.7 * rows), sharex=True)
    for j, (name, ax) in enumerate(zip(names, np.ravel(axes), strict=False)):
        ax.plot(t, np.degrees(ref[:, j]), color="k", linestyle="--", label="desired (plan)")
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


def _render_frames(
    xml: str | Any, qpos: Array, camera_distance_m: float
) -> list[Image.Image] | None:
    """Frames from MuJoCo's offscreen renderer, or None when no GL context opens."""
    try:
        import mujoco

        model = mujoco.MjModel.from_xml_string(xml) if isinstance(xml, str) else xml
        data = mujoco.MjData(model)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            renderer = mujoco.Renderer(model, 240, 320)
        camera = mujoco.MjvCamera()
        camera.distance = camera_distance_m
        camera.elevation = -15.0
        camera.azimuth = 120.0
        frames = []
        for row in qpos:
            data.qpos[:] = row
            mujoco.mj_kinematics(model, data)
            camera.lookat[:] = (data.xpos[1, 0], 0.0, data.xpos[1, 2] * 0.6)
            renderer.update_scene(data, camera)
            frames.append(Image.fromarray(renderer.render()))
        renderer.close()
        return frames
    except Exception:  # any GL failure: no context, no library, no display
        return None


def _stick_frames(bodies: Array, t: Array, chains: list[list[int]]) -> list[Image.Image]:
    """A matplotlib side view (x-z) of the logged body positions."""
    figure, axes = figure_axes(figsize=(4.8, 3.2), dpi=72)
    x_all = bodies[..., 0]
    axes.set_xlim(float(np.nanmin(x_all)) - 0.3, float(np.nanmax(x_all)) + 0.3)
    z_all = bodies[..., 2]
    axes.set_ylim(float(np.nanmin(z_all)) - 0.1, float(np.nanmax(z_all)) + 0.15)
    axes.set_aspect("equal")
    axes.axhline(float(np.nanmin(z_all)) - 0.05, color="0.4")
    axes.set_xlabel("x [m]")
    axes.set_ylabel("z [m]")
    lines = [axes.plot([], [], "-o", markersize=3, linewidth=2)[0] for _ in chains]
    label = axes.text(0.02, 0.92, "", transform=axes.transAxes)
    frames = []
    for row in range(bodies.shape[0]):
        for line, chain in zip(lines, chains, strict=True):
            line.set_data(bodies[row, chain, 0], bodies[row, chain, 2])
        label.set_text(f"t = {t[row]:6.2f} s")
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=72)
        frames.append(Image.open(buffer).convert("RGB"))
    return frames


def save_gif(
    path: Path,
    t: Array,
    bodies: Array,
    chains: list[list[int]],
    xml: str | Any = None,
    qpos: Array | None = None,
) -> Path:
    """Write the walk as an animated GIF: rendered by MuJoCo, else drawn by matplotlib.

    Args:
        path: Destination file.
        t: Log times in [s], shape (m,).
        bodies: World positions of the model's bodies in [m], shape (m, nbody, 3).
        chains: Body indices to join with lines in the fallback drawing.
        xml: The model (its MJCF text, or the compiled ``mujoco.MjModel`` the walk ran on),
            for MuJoCo rendering; the fallback alone when None.
        qpos: Full ``qpos`` at the log times, shape (m, nq), for MuJoCo rendering.
    """
    chosen = np.unique(np.linspace(0, t.shape[0] - 1, min(_FRAMES, t.shape[0])).astype(int))
    frames = None
    if xml is not None and qpos is not None and os.environ.get("BIPED_NO_GL") != "1":
        frames = _render_frames(xml, qpos[chosen], 1.6)
    if frames is None:
        frames = _stick_frames(bodies[chosen], t[chosen], chains)
    return write_gif(path, frames, _FRAME_MS)


def write_text(path: Path, text: str) -> Path:
    """Write UTF-8 ``text`` at ``path``, atomically.

    Args:
        path: Destination file.
        text: The text.
    """

    def write(stream: IO[bytes]) -> None:
        stream.write(text.encode("utf-8"))

    return atomic_write(path, write)
