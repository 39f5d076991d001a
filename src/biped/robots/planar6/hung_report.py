"""The report of hung planar6 runs: the Tables 6.1-6.2 layout, logs, plots, the video.

Files: ``errors.csv``, per controller ``tracking_<c>.png`` and ``error_<c>.png`` (as Figs
6.2-6.49: every joint's angle against its reference, and the error) and ``log_<c>.csv``,
and the video of the best run ``walk.mp4`` (or ``walk.gif``; :mod:`biped.report.video`). The
page (with the Tables 6.1-6.2 layout: our numbers, the thesis' in brackets) and
``summary.json`` are written from the returned :class:`~biped.report.walk_page.ReportPage`
by :func:`biped.jobs.walk.run_walk`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from biped.report.files import write_csv
from biped.report.video import Footage, write_walk_video
from biped.report.walk_page import Plot, ReportPage, Table
from biped.report.walk_report import error_grid, joint_grid, save_figure
from biped.report.walk_words import saturation_words, speed_words
from biped.robots.planar6.hung import HungResult, error_table
from biped.robots.planar6.params import JOINTS as PLANAR6_JOINTS
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["write_hung_report"]

_NO_SUPPORT = (
    "Hung from its track, the robot is held up by the track rather than balanced on its "
    "feet: this walk has no ZMP, centre of pressure or support polygon to draw, and "
    "stability is not asked (the verdict asks whether it tracked its gait)."
)


def write_hung_report(
    results: tuple[HungResult, ...],
    folder: Path,
    video: str | bool = "mp4",
    verdict: WalkVerdict | None = None,
) -> ReportPage:
    """Write the logs, plots and video of hung planar6 runs; returns their page.

    Args:
        results: One run per controller, on the same gait.
        folder: Destination folder (created if missing).
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none): the best run's.
        verdict: The verdict of a single controller's run, said first on the page.
    """
    files: list[Path] = []
    best = min(results, key=lambda r: float(r.max_steady_error_deg.max()))
    header = ["controller_index", *[f"{j}_deg" for j in PLANAR6_JOINTS]]
    rows = np.column_stack(
        [np.arange(len(results)), np.vstack([r.max_steady_error_deg for r in results])]
    )
    files.append(write_csv(folder / "errors.csv", header, rows))
    plots: list[Plot] = []
    for r in results:
        c = r.controller
        files.append(
            save_figure(
                joint_grid(
                    r.t,
                    r.q_ref,
                    r.q,
                    PLANAR6_JOINTS,
                    f"planar6 hung, {c}: joint angles, desired and measured",
                ),
                folder / f"tracking_{c}.png",
            )
        )
        files.append(
            save_figure(
                error_grid(
                    r.t,
                    r.q_ref - r.q,
                    PLANAR6_JOINTS,
                    f"planar6 hung, {c}: joint tracking error (desired − measured)",
                ),
                folder / f"error_{c}.png",
            )
        )
        plots += [
            Plot(
                f"tracking_{c}.png",
                f"Joint angles with {c}: desired and measured",
                "Each joint's planned angle (dashed) and the encoder's [deg] (as Figs 6.2-6.49).",
            ),
            Plot(
                f"error_{c}.png",
                f"Joint tracking error with {c}",
                "Desired minus measured angle of each joint [deg]; each panel names its largest.",
            ),
        ]
        log_header = ["t_s", *[f"{j}_ref_rad" for j in PLANAR6_JOINTS]]
        log_header += [f"{j}_rad" for j in PLANAR6_JOINTS] + [f"{j}_v" for j in PLANAR6_JOINTS]
        log = np.column_stack([r.t, r.q_ref, r.q, r.voltage_v])
        files.append(write_csv(folder / f"log_{c}.csv", log_header, log))
    shown = write_walk_video(folder, _footage(best), video)
    if shown is not None:
        files.append(folder / shown.file)
    window = f"{best.steady_window_s[0]:.1f} s to {best.steady_window_s[1]:.1f} s"
    single = len(results) == 1
    figures = [
        (
            "controller",
            best.controller
            if single
            else f"all {len(results)} compared; the figures below are the best one's, "
            f"{best.controller}",
        ),
        ("fell", "no (hung from its track)"),
        ("steady-state window", window),
        ("speed", speed_words(best.real_time_factor)),
        (
            "largest steady-state joint tracking error",
            f"{float(best.max_steady_error_deg.max()):.2f} deg "
            f"({PLANAR6_JOINTS[int(np.argmax(best.max_steady_error_deg))]})",
        ),
        (
            "largest joint tracking error over the whole walk",
            f"{float(best.max_error_deg.max()):.2f} deg",
        ),
        ("most saturated joint", saturation_words(PLANAR6_JOINTS, best.saturated_pct.tolist())),
    ]
    if shown is not None:
        figures.append(shown.row())
    tables = [
        Table.from_markdown(
            "Largest steady-state tracking errors (layout of Tables 6.1-6.2)",
            error_table(list(results)),
            f"In [deg] over the steady window, {window}; the thesis' values in brackets where "
            "it reports the gain set.",
        ),
        Table(
            "Each controller",
            ("controller", "speed", "largest error, whole walk [deg]", "most saturated joint"),
            tuple(
                (
                    r.controller,
                    speed_words(r.real_time_factor),
                    f"{float(r.max_error_deg.max()):.2f}",
                    saturation_words(PLANAR6_JOINTS, r.saturated_pct.tolist()),
                )
                for r in results
            ),
        ),
    ]
    data = [
        ("errors.csv", "largest steady-state error of each joint [deg], one row per controller")
    ]
    data += [
        (
            f"log_{r.controller}.csv",
            f"{r.controller}: every control sample: angles [rad], voltages [V]",
        )
        for r in results
    ]
    return ReportPage(
        title="planar6 hung from its track (seed 000, chapter 6)",
        verdict=verdict,
        figures=tuple(figures),
        plots=tuple(plots),
        data=tuple(data),
        missing_verdict=f"a comparison of {len(results)} controllers has no single verdict; "
        "each one's errors are in the tables below",
        notes=(_NO_SUPPORT,),
        tables=tuple(tables),
        summary_entries={"video": shown.summary()} if shown is not None else {},
        files=tuple(files),
    )


def _footage(best: HungResult) -> Footage:
    """What the video shows: the run's states (track position and joint angles; no ZMP, the
    trunk is held)."""
    from biped.robots.planar6.model import planar6_mjcf

    model = best.model
    if model is None:
        import mujoco

        model = mujoco.MjModel.from_xml_string(best.mjcf or planar6_mjcf())
    qpos = np.tile(model.qpos0, (best.t.shape[0], 1))
    qpos[:, model.jnt_qposadr[model.joint("track").id]] = best.trunk_x_m
    for column, name in enumerate(PLANAR6_JOINTS):
        qpos[:, model.jnt_qposadr[model.joint(name).id]] = best.q[:, column]
    return Footage(
        t=best.t,
        bodies_m=best.bodies_m,
        chains=((1, 2, 3, 4), (1, 5, 6, 7)),
        mjcf=best.mjcf or planar6_mjcf(),
        qpos=qpos,
        step_starts_s=best.step_starts_s,
        title=f"planar6 hung, {best.controller}",
    )
