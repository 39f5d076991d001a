"""The report folder of ``biped walk``: plots, Markdown and CSV tables, a video.

Contents (spatial10, free walk): ``summary.md``, ``summary.json``, ``log.csv`` (joints,
COM, ZMP, margin over time), ``tracking.png`` (joints against their references),
``zmp.png`` (measured centre of pressure against the planned ZMP, x and y),
``margin.png`` (stability margin of both over time), ``com_error.png`` and ``walk.gif``.

Contents (planar6, hung): ``summary.md`` with the Tables 6.1-6.2 layout (our numbers, the
thesis' in brackets), ``errors.csv``, ``summary.json``, per controller ``tracking_<c>.png``
and ``error_<c>.png`` (as Figs 6.2-6.49: every joint's angle against its reference, and the
error) and ``log_<c>.csv``, and ``walk.gif``.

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
from biped.report.files import atomic_write, write_csv, write_gif, write_json
from biped.robots.planar6 import JOINTS as PLANAR6_JOINTS
from biped.robots.planar6.hung import HungResult, error_table
from biped.robots.spatial10 import JOINTS as SPATIAL10_JOINTS
from biped.robots.spatial10.free_walk import FreeWalkResult
from biped.sim.walk_verdict import WalkVerdict

__all__ = ["save_gif", "verdict_rows", "write_free_report", "write_hung_report"]

Array = NDArray[np.float64]

_FRAMES = 120  # frames of the animation, the walk subsampled evenly
_FRAME_MS = 80


def _save(figure: Figure, path: Path) -> Path:
    return atomic_write(path, lambda stream: figure.savefig(stream, format="png", dpi=100))


def _joint_grid(t: Array, ref: Array, actual: Array, names: tuple[str, ...], title: str) -> Figure:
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


def _error_grid(t: Array, error: Array, names: tuple[str, ...], title: str) -> Figure:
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


def _render_frames(xml: str, qpos: Array, camera_distance_m: float) -> list[Image.Image] | None:
    """Frames from MuJoCo's offscreen renderer, or None when no GL context opens."""
    try:
        import mujoco

        model = mujoco.MjModel.from_xml_string(xml)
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
    xml: str | None = None,
    qpos: Array | None = None,
) -> Path:
    """Write the walk as an animated GIF: rendered by MuJoCo, else drawn by matplotlib.

    Args:
        path: Destination file.
        t: Log times in [s], shape (m,).
        bodies: World positions of the model's bodies in [m], shape (m, nbody, 3).
        chains: Body indices to join with lines in the fallback drawing.
        xml: The model, for MuJoCo rendering; the fallback alone when None.
        qpos: Full ``qpos`` at the log times, shape (m, nq), for MuJoCo rendering.
    """
    chosen = np.unique(np.linspace(0, t.shape[0] - 1, min(_FRAMES, t.shape[0])).astype(int))
    frames = None
    if xml is not None and qpos is not None and os.environ.get("BIPED_NO_GL") != "1":
        frames = _render_frames(xml, qpos[chosen], 1.6)
    if frames is None:
        frames = _stick_frames(bodies[chosen], t[chosen], chains)
    return write_gif(path, frames, _FRAME_MS)


def _write_text(path: Path, text: str) -> Path:
    def write(stream: IO[bytes]) -> None:
        stream.write(text.encode("utf-8"))

    return atomic_write(path, write)


def _markdown_table(rows: list[tuple[str, str]]) -> str:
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


def write_free_report(
    result: FreeWalkResult, folder: Path, video: bool = True, verdict: WalkVerdict | None = None
) -> list[Path]:
    """Write the report of a free spatial10 walk; returns the files written.

    Args:
        result: The walk.
        folder: Destination folder (created if missing).
        video: Write ``walk.gif``.
        verdict: The walk's verdict, written into the summaries.
    """
    from biped.sim.mjcf import spatial10_mjcf

    summary: dict[str, Any] = result.summary()
    if verdict is not None:
        summary["verdict"] = verdict.summary()
    t = result.t
    files = [write_json(folder / "summary.json", summary)]
    header = ["t_s"]
    header += [f"{j}_ref_rad" for j in SPATIAL10_JOINTS] + [f"{j}_rad" for j in SPATIAL10_JOINTS]
    header += ["com_x_m", "com_y_m", "com_z_m", "com_plan_x_m", "com_plan_y_m"]
    header += ["zmp_x_m", "zmp_y_m", "zmp_plan_x_m", "zmp_plan_y_m", "margin_m", "margin_plan_m"]
    header += ["support_margin_m"]
    table = np.column_stack(
        [
            t,
            result.q_ref,
            result.q,
            result.com_m,
            result.com_plan_m,
            result.zmp_m,
            result.zmp_plan_m,
            result.margin_m,
            result.margin_plan_m,
            result.support_margin_m,
        ]
    )
    files.append(write_csv(folder / "log.csv", header, table))
    files.append(
        _save(
            _joint_grid(t, result.q_ref, result.q, SPATIAL10_JOINTS, "spatial10 joint tracking"),
            folder / "tracking.png",
        )
    )
    figure, axes = figure_axes(2, 1, figsize=(8.0, 5.0), sharex=True)
    for axis, ax in enumerate(axes):
        ax.plot(t, result.zmp_plan_m[:, axis], "k--", label="planned ZMP")
        ax.plot(t, result.zmp_m[:, axis], color="tab:blue", linewidth=0.8, label="measured (CoP)")
        ax.set_ylabel(f"{'xy'[axis]} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[1].set_xlabel("t [s]")
    files.append(_save(figure, folder / "zmp.png"))
    figure, ax = figure_axes(figsize=(8.0, 3.0))
    ax.plot(t, result.margin_plan_m, "k--", label="planned ZMP in planned support")
    ax.plot(
        t, result.margin_m, color="tab:blue", linewidth=0.8, label="measured in planned support"
    )
    ax.plot(
        t,
        result.support_margin_m,
        color="tab:red",
        linewidth=0.8,
        label="measured in actual contact polygon",
    )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("ZMP margin [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    files.append(_save(figure, folder / "margin.png"))
    figure, ax = figure_axes(figsize=(8.0, 3.0))
    ax.plot(t, 1000.0 * result.com_error_m, color="tab:green")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("COM error [mm]")
    ax.grid(alpha=0.3)
    files.append(_save(figure, folder / "com_error.png"))
    com_max_mm = 1000 * summary["com_max_error_m"]
    com_rms_mm = 1000 * summary["com_rms_error_m"]
    rows = [
        ("controller", result.controller),
        (
            "fell",
            f"{result.fell}"
            + (f" at {result.fall_time_s:.2f} s ({result.fall_reason})" if result.fell else ""),
        ),
        ("steps completed", f"{result.steps_completed} of {result.steps_planned}"),
        ("simulated time", f"{result.sim_time_s:.2f} s"),
        ("real-time factor", f"{result.real_time_factor:.1f}"),
        ("max joint tracking error", f"{result.max_tracking_error_deg:.3f} deg"),
        ("ZMP RMS error (CoP vs pattern)", f"{1000 * result.zmp_rms_error_m:.2f} mm"),
        ("ZMP max error", f"{1000 * float(summary['zmp_max_error_m']):.2f} mm"),
        (
            "min stability margin (CoP in the actual contact polygon)",
            f"{1000 * float(summary['min_support_margin_m']):.1f} mm",
        ),
        (
            "min margin of the CoP in the planned support",
            f"{1000 * float(summary['min_margin_in_planned_support_m']):.1f} mm",
        ),
        (
            "min stability margin, planned",
            f"{1000 * float(summary['min_planned_margin_m']):.1f} mm",
        ),
        (
            "COM max / RMS error",
            f"{com_max_mm:.1f} / {com_rms_mm:.1f} mm",
        ),
        ("foot slip", f"{1000 * result.slip_m:.2f} mm"),
        ("sinking", f"{1000 * result.sinking_m:.2f} mm"),
        (
            "most saturated joint",
            f"{result.most_saturated_joint} ({float(result.saturated_pct.max()):.1f} %)",
        ),
    ]
    if verdict is not None:
        rows = verdict_rows(verdict) + rows
    text = "# spatial10 walk\n\n" + _markdown_table(rows)
    files.append(_write_text(folder / "summary.md", text))
    if video:
        free = result.bodies_m
        qpos = _free_qpos(result)
        chains = [[1, 2, 3, 4], [1, 5, 6, 7]]
        files.append(save_gif(folder / "walk.gif", t, free, chains, spatial10_mjcf(), qpos))
    return files


def _free_qpos(result: FreeWalkResult) -> Array | None:
    """Approximate full qpos rows for rendering: pelvis position, upright, joint angles."""
    import mujoco

    from biped.sim.mjcf import spatial10_mjcf

    model = mujoco.MjModel.from_xml_string(spatial10_mjcf())
    rows = np.tile(model.qpos0, (result.t.shape[0], 1))
    rows[:, :3] = result.bodies_m[:, 1]
    for column, name in enumerate(SPATIAL10_JOINTS):
        rows[:, model.jnt_qposadr[model.joint(name).id]] = result.q[:, column]
    return rows


def write_hung_report(
    results: tuple[HungResult, ...],
    folder: Path,
    video: bool = True,
    verdict: WalkVerdict | None = None,
) -> list[Path]:
    """Write the report of hung planar6 runs; returns the files written.

    Args:
        results: One run per controller, on the same gait.
        folder: Destination folder (created if missing).
        video: Write ``walk.gif`` of the best run.
        verdict: The verdict of a single controller's run, written into the summaries.
    """
    from biped.sim.mjcf import planar6_mjcf

    files: list[Path] = []
    table = error_table(list(results))
    best = min(results, key=lambda r: float(r.max_steady_error_deg.max()))
    text = (
        "# planar6 hung from its track (seed 000, chapter 6)\n\n"
        + (_markdown_table(verdict_rows(verdict)) + "\n" if verdict is not None else "")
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
    )
    files.append(_write_text(folder / "summary.md", text))
    header = ["controller_index", *[f"{j}_deg" for j in PLANAR6_JOINTS]]
    rows = np.column_stack(
        [np.arange(len(results)), np.vstack([r.max_steady_error_deg for r in results])]
    )
    files.append(write_csv(folder / "errors.csv", header, rows))
    files.append(
        write_json(
            folder / "summary.json",
            {r.controller: r.steady_errors_deg() for r in results}
            | ({"verdict": verdict.summary()} if verdict is not None else {}),
        )
    )
    for r in results:
        files.append(
            _save(
                _joint_grid(r.t, r.q_ref, r.q, PLANAR6_JOINTS, f"planar6 hung, {r.controller}"),
                folder / f"tracking_{r.controller}.png",
            )
        )
        files.append(
            _save(
                _error_grid(r.t, r.q_ref - r.q, PLANAR6_JOINTS, f"tracking error, {r.controller}"),
                folder / f"error_{r.controller}.png",
            )
        )
        log_header = ["t_s", *[f"{j}_ref_rad" for j in PLANAR6_JOINTS]]
        log_header += [f"{j}_rad" for j in PLANAR6_JOINTS] + [f"{j}_v" for j in PLANAR6_JOINTS]
        log = np.column_stack([r.t, r.q_ref, r.q, r.voltage_v])
        files.append(write_csv(folder / f"log_{r.controller}.csv", log_header, log))
    if video:
        import mujoco

        xml = planar6_mjcf()
        model = mujoco.MjModel.from_xml_string(xml)
        qpos = np.tile(model.qpos0, (best.t.shape[0], 1))
        qpos[:, model.jnt_qposadr[model.joint("track").id]] = best.trunk_x_m
        for column, name in enumerate(PLANAR6_JOINTS):
            qpos[:, model.jnt_qposadr[model.joint(name).id]] = best.q[:, column]
        chains = [[1, 2, 3, 4], [1, 5, 6, 7]]
        files.append(save_gif(folder / "walk.gif", best.t, best.bodies_m, chains, xml, qpos))
    return files
