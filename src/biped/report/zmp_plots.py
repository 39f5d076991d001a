"""Plots of the ZMP tracking studies in the manner of seed 001, Figs. 3.8-3.13 and 3.32."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from biped.gait.com_pattern import ComPattern
from biped.gait.zmp_study import ZmpStudy
from biped.report.files import atomic_write

__all__ = ["save_pattern_plots", "save_preview_gain_plot", "save_study_plots"]

_AXES = ("x", "y")


def _save(figure: Figure, path: Path) -> Path:
    atomic_write(path, lambda stream: figure.savefig(stream, format="png", dpi=110))
    plt.close(figure)
    return path


def save_pattern_plots(pattern: ComPattern, folder: Path, stem: str, title: str) -> list[Path]:
    """Per axis: reference, ZMP and COM (Fig. 3.8); jerk input (3.9); ZMP error (3.10).

    Args:
        pattern: The COM pattern.
        folder: Output folder (created if missing).
        stem: File name prefix.
        title: Plot title prefix (the controller setting).

    Returns:
        The files written.
    """
    written: list[Path] = []
    t = pattern.t
    for axis, name in enumerate(_AXES):
        figure, axes = plt.subplots(figsize=(7.0, 3.2), layout="constrained")
        axes.plot(t, pattern.zmp_reference[:, axis], label="ZMP reference", color="black")
        axes.plot(t, pattern.zmp[:, axis], label="ZMP", color="tab:red", linestyle="--")
        axes.plot(t, pattern.com[:, axis], label="COM", color="tab:blue")
        axes.set(xlabel="t [s]", ylabel=f"{name} [m]", title=f"{title}: {name} ZMP and COM")
        axes.grid(alpha=0.3)
        axes.legend(loc="best")
        written.append(_save(figure, folder / f"{stem}_{name}_zmp_com.png"))
        figure, axes = plt.subplots(figsize=(7.0, 3.2), layout="constrained")
        axes.plot(t, pattern.jerk[:, axis], color="tab:green")
        axes.set(xlabel="t [s]", ylabel=f"u_{name} [m/s³]", title=f"{title}: input u_{name}")
        axes.grid(alpha=0.3)
        written.append(_save(figure, folder / f"{stem}_{name}_input.png"))
        figure, axes = plt.subplots(figsize=(7.0, 3.2), layout="constrained")
        axes.plot(t, 1e3 * pattern.zmp_error[:, axis], color="tab:purple")
        axes.set(xlabel="t [s]", ylabel="error [mm]", title=f"{title}: {name} ZMP error")
        axes.grid(alpha=0.3)
        written.append(_save(figure, folder / f"{stem}_{name}_error.png"))
    return written


def save_preview_gain_plot(k_preview: np.ndarray, dt_s: float, path: Path) -> Path:
    """The preview gains K2(i) against i (Fig. 3.32).

    Args:
        k_preview: K2(1 … N), shape (N,).
        dt_s: Sample period in [s] (for the axis label).
        path: PNG file to write.
    """
    figure, axes = plt.subplots(figsize=(7.0, 3.2), layout="constrained")
    index = np.arange(1, k_preview.shape[0] + 1)
    axes.plot(index, k_preview, color="tab:blue")
    axes.set(
        xlabel=f"i (future sample, T = {1e3 * dt_s:g} ms)",
        ylabel="K2(i)",
        title="Preview gains K2(i)",
    )
    axes.grid(alpha=0.3)
    return _save(figure, path)


def save_study_plots(study: ZmpStudy, folder: Path) -> list[Path]:
    """Every plot of the study: three per axis and setting, and the K2(i) curve.

    Args:
        study: The study results.
        folder: Output folder (created if missing).
    """
    written: list[Path] = []
    for row, pattern in zip(study.rows, study.patterns, strict=True):
        stem = f"{row.controller}_" + re.sub(r"[^0-9A-Za-z]+", "", row.setting.split("=")[-1])
        written += save_pattern_plots(pattern, folder, stem, f"{row.controller} {row.setting}")
    written.append(
        save_preview_gain_plot(study.k_preview, study.parameters.dt_s, folder / "k2_preview.png")
    )
    return written
