"""Plots of the single-joint study in the manner of seed 001, Figs. 5.4-5.16."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from biped.actuation.study import Response, StudyResult
from biped.report.figures import figure_axes
from biped.report.files import atomic_write

__all__ = ["save_study_plots"]

_STATE_LABELS = ("θ [rad]", "θ̇ [rad/s]", "θ̈ [rad/s²]")


def _save(figure: Figure, path: Path) -> Path:
    atomic_write(path, lambda stream: figure.savefig(stream, format="png", dpi=110))
    return path


def _observer(run: Response) -> Figure:
    """Figs. 5.4-5.7: observer states against the motor's, and the output error."""
    figure, axes = figure_axes(4, 1, figsize=(7.0, 8.0), sharex=True)
    estimate = run.estimate if run.estimate is not None else run.state
    for i, label in enumerate(_STATE_LABELS):
        axes[i].plot(run.t, run.state[:, i], label="motor", color="tab:blue")
        axes[i].plot(run.t, estimate[:, i], label="observer", color="tab:red", linestyle="--")
        axes[i].set_ylabel(label)
        axes[i].grid(alpha=0.3)
    axes[0].legend(loc="best")
    axes[0].set_title("Observer and motor states (cf. seed 001, Figs. 5.4-5.7)")
    axes[3].plot(run.t, estimate[:, 0] - run.state[:, 0], color="tab:purple")
    axes[3].set_ylabel("ŷ - y [rad]")
    axes[3].set_xlabel("t [s]")
    axes[3].grid(alpha=0.3)
    return figure


def _loop(run: Response, title: str) -> Figure:
    """Figs. 5.8-5.10 and 5.11-5.16: output and reference, error, voltage."""
    figure, axes = figure_axes(3, 1, figsize=(7.0, 6.5), sharex=True)
    axes[0].plot(run.t, run.reference, label="reference", color="black", linestyle=":")
    axes[0].plot(run.t, run.y, label="output", color="tab:blue")
    axes[0].set_ylabel("θ [rad]")
    axes[0].legend(loc="best")
    axes[0].set_title(title)
    axes[1].plot(run.t, run.reference - run.y, color="tab:red")
    axes[1].set_ylabel("e [rad]")
    axes[2].plot(run.t, run.voltage, color="tab:green")
    axes[2].set_ylabel("V [V]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    return figure


def save_study_plots(result: StudyResult, folder: Path) -> list[Path]:
    """Write the study's plots as PNG files; returns their paths.

    Args:
        result: Output of :func:`biped.actuation.study.run_study`.
        folder: Destination folder (created if missing).
    """
    written = [_save(_observer(result.observer_run), folder / "observer_states.png")]
    titles = {
        "lq_observer": "LQ servo with observer (cf. Figs. 5.8-5.10)",
        "pid_unbounded": "PID, unbounded voltage (cf. Figs. 5.11-5.13)",
        "pid_bounded": "PID, voltage bounded (cf. Figs. 5.14-5.16)",
    }
    for name, title in titles.items():
        if name in result.steps:
            written.append(
                _save(_loop(result.steps[name], f"{title}: step"), folder / f"{name}_step.png")
            )
            written.append(
                _save(
                    _loop(result.trajectories[name], f"{title}: trajectory"),
                    folder / f"{name}_trajectory.png",
                )
            )
    return written
