"""The report folder of hung planar6 runs: the Tables 6.1-6.2 layout, logs, plots, animation.

Contents: ``summary.md`` with the Tables 6.1-6.2 layout (our numbers, the thesis' in
brackets), ``errors.csv``, ``summary.json``, per controller ``tracking_<c>.png`` and
``error_<c>.png`` (as Figs 6.2-6.49: every joint's angle against its reference, and the
error) and ``log_<c>.csv``, and the video of the best run ``walk.mp4`` (or ``walk.gif``;
:mod:`biped.report.video`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from biped.report.files import write_csv, write_json
from biped.report.video import Footage, write_walk_video
from biped.report.walk_report import (
    error_grid,
    joint_grid,
    markdown_table,
    save_figure,
    verdict_rows,
    write_text,
)
from biped.robots.planar6.hung import HungResult, error_table
from biped.robots.planar6.params import JOINTS as PLANAR6_JOINTS
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["write_hung_report"]


def write_hung_report(
    results: tuple[HungResult, ...],
    folder: Path,
    video: str | bool = "mp4",
    verdict: WalkVerdict | None = None,
) -> list[Path]:
    """Write the report of hung planar6 runs; returns the files written.

    Args:
        results: One run per controller, on the same gait.
        folder: Destination folder (created if missing).
        video: ``mp4``, ``gif`` or ``none`` (True is mp4, False none): the best run's.
        verdict: The verdict of a single controller's run, written into the summaries.
    """

    files: list[Path] = []
    table = error_table(list(results))
    best = min(results, key=lambda r: float(r.max_steady_error_deg.max()))
    shown = write_walk_video(folder, _footage(best), video)
    text = (
        "# planar6 hung from its track (seed 000, chapter 6)\n\n"
        + (markdown_table(verdict_rows(verdict)) + "\n" if verdict is not None else "")
        + "Maximum steady-state tracking errors [deg], layout of Tables 6.1-6.2; the thesis' "
        "values in brackets where it reports the gain set.\n\n"
        f"Steady window: {best.steady_window_s[0]:.1f}-{best.steady_window_s[1]:.1f} s.\n\n"
        + table
        + "\n| controller | real-time factor | max error, whole walk [deg] | most saturated |\n"
        "|---|---|---|---|\n"
        + "".join(
            f"| {r.controller} | {r.real_time_factor:.1f} | {float(r.max_error_deg.max()):.2f} | "
            f"{PLANAR6_JOINTS[int(np.argmax(r.saturated_pct))]} "
            f"({float(r.saturated_pct.max()):.1f} %) |\n"
            for r in results
        )
        + ("\n" + markdown_table([shown.row()]) if shown is not None else "")
    )
    files.append(write_text(folder / "summary.md", text))
    header = ["controller_index", *[f"{j}_deg" for j in PLANAR6_JOINTS]]
    rows = np.column_stack(
        [np.arange(len(results)), np.vstack([r.max_steady_error_deg for r in results])]
    )
    files.append(write_csv(folder / "errors.csv", header, rows))
    files.append(
        write_json(
            folder / "summary.json",
            {r.controller: r.steady_errors_deg() for r in results}
            | ({"verdict": verdict.summary()} if verdict is not None else {})
            | ({"video": shown.summary()} if shown is not None else {}),
        )
    )
    for r in results:
        files.append(
            save_figure(
                joint_grid(r.t, r.q_ref, r.q, PLANAR6_JOINTS, f"planar6 hung, {r.controller}"),
                folder / f"tracking_{r.controller}.png",
            )
        )
        files.append(
            save_figure(
                error_grid(r.t, r.q_ref - r.q, PLANAR6_JOINTS, f"tracking error, {r.controller}"),
                folder / f"error_{r.controller}.png",
            )
        )
        log_header = ["t_s", *[f"{j}_ref_rad" for j in PLANAR6_JOINTS]]
        log_header += [f"{j}_rad" for j in PLANAR6_JOINTS] + [f"{j}_v" for j in PLANAR6_JOINTS]
        log = np.column_stack([r.t, r.q_ref, r.q, r.voltage_v])
        files.append(write_csv(folder / f"log_{r.controller}.csv", log_header, log))
    if shown is not None:
        files.append(folder / shown.file)
    return files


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
