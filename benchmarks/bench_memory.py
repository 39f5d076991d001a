"""Benchmark: the peak memory and time of the commands, the lines fitted through them, and
the lines of ``robots/data/budget.toml`` the commands' estimates use.

Each run is measured in a forked child of this process (:func:`biped.resources.measure`),
which has every module imported already: the figures are what a command adds to its own
start-up. A part written after the plan (CSV, plots, animation) is the increase of the run's
peak over the peak of the plan alone. For each part the fitted line is printed beside the
one in ``budget.toml``; re-measure after a change that moves memory, and update the file
(rounding up) when the fit is above it. The whole benchmark takes about 10 minutes on a
2-core machine, most of it in the animations.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import math
import os

import numpy as np

from biped.cli.app import main as cli
from biped.jobs.budget import (
    costs,
    gait_estimate,
    walk_plan_estimate,
)
from biped.resources import Estimate, format_bytes, measure
from biped.robots.planar6.animation import frame_count
from biped.robots.planar6.pattern import CSV_VALUES as _CSV_PLANAR6
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10.gait import CSV_VALUES as _CSV_SPATIAL10
from biped.robots.spatial10.gait import Spatial10GaitParams

# What the commands import when they run, not at start-up (so that --help stays quick):
# imported here, before any fork, so that each figure is what the run adds, as budget.toml
# prices it (the commands' memory checks come after these imports).
for _module in (
    "rich.console",
    "rich.table",
    "biped.actuation.study",
    "biped.gait.zmp_study",
    "biped.report.files",
    "biped.robots.planar6.gait",
):
    importlib.import_module(_module)


def _run(argv: list[str]) -> Estimate:
    def command() -> None:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            status = cli(argv)
        if status != 0:
            raise RuntimeError(f"biped {' '.join(argv)} exited with {status}")

    return measure(command)


def _fit(units: list[float], values: list[float]) -> tuple[float, float]:
    """(intercept, slope) of the least-squares line through the points."""
    slope, intercept = np.polyfit(np.asarray(units, float), np.asarray(values, float), 1)
    return float(intercept), float(slope)


def _walk_plan(steps: int, passes: int) -> Estimate:
    import mujoco

    from biped.robots.spatial10 import Spatial10Params
    from biped.robots.spatial10.gait import plan_walk
    from biped.robots.spatial10.mass_model import Spatial10MassModel
    from biped.robots.spatial10.model import spatial10_mjcf

    robot = Spatial10Params.load()
    model = mujoco.MjModel.from_xml_string(spatial10_mjcf())
    masses = Spatial10MassModel.from_model(model, robot)
    gait = Spatial10GaitParams.load(steps=steps)
    return measure(lambda: plan_walk(robot, gait, masses.zmp_m, passes))


def main() -> dict[str, float]:
    """Measure each part at two or three sizes; print the fits and the file's lines."""
    import tempfile

    parts: dict[str, tuple[list[float], list[Estimate]]] = {}
    checks: list[tuple[str, Estimate, Estimate]] = []
    with tempfile.TemporaryDirectory() as folder:
        # planar6: the plan, then each output over the plan of the same size.
        p6 = {k: _run(["gait", "planar6", "--steps", str(k)]) for k in (100, 1000, 3000)}
        parts["planar6_plan"] = (
            [Planar6GaitParams(steps=k).samples for k in p6],
            list(p6.values()),
        )
        csv, plots = [], []
        for k in (300, 3000):
            n = Planar6GaitParams(steps=k).samples
            plan = _run(["gait", "planar6", "--steps", str(k)])
            base = ["gait", "planar6", "--steps", str(k), "--out", os.path.join(folder, f"p6_{k}")]
            only_csv = _run([*base, "--no-plots", "--no-gif"])
            with_plots = _run([*base, "--no-gif"])
            csv.append((_CSV_PLANAR6 * n, _less(only_csv, plan)))
            plots.append((n, _less(with_plots, plan, only_csv)))
            checks.append(
                (
                    f"planar6 --steps {k} --out --no-gif",
                    with_plots,
                    gait_estimate(Planar6GaitParams(steps=k), True, True, False),
                )
            )
        gif = []
        for k in (3, 12):
            gait = Planar6GaitParams(steps=k)
            plan = _run(["gait", "planar6", "--steps", str(k)])
            run = _run(
                [
                    "gait",
                    "planar6",
                    "--steps",
                    str(k),
                    "--out",
                    os.path.join(folder, f"g6_{k}"),
                    "--no-plots",
                ]
            )
            frames = frame_count(gait.samples, 1.0 / gait.rate_hz)
            gif.append((frames, _less(run, plan)))
        # spatial10
        s10 = {k: _run(["gait", "spatial10", "--steps", str(k)]) for k in (3, 10, 30)}
        parts["spatial10_plan"] = (
            [Spatial10GaitParams.load(steps=k).samples for k in s10],
            list(s10.values()),
        )
        plots10, csv10 = [], {}
        for k in (3, 10):
            n = Spatial10GaitParams.load(steps=k).samples
            base = [
                "gait",
                "spatial10",
                "--steps",
                str(k),
                "--out",
                os.path.join(folder, f"s10_{k}"),
            ]
            only_csv = csv10[k] = _run([*base, "--no-plots", "--no-gif"])
            with_plots = _run([*base, "--no-gif"])
            csv.append((_CSV_SPATIAL10 * n, _less(only_csv, s10[k])))
            plots10.append((n, _less(with_plots, s10[k], only_csv)))
            checks.append(
                (
                    f"spatial10 --steps {k} --out --no-gif",
                    with_plots,
                    gait_estimate(Spatial10GaitParams.load(steps=k), True, True, False),
                )
            )
        gif10 = _run(
            [
                "gait",
                "spatial10",
                "--steps",
                "3",
                "--out",
                os.path.join(folder, "g10"),
                "--no-plots",
            ]
        )
        parts["spatial10_gif"] = ([120.0], [_less(gif10, s10[3], csv10[3])])
        model = [(Spatial10GaitParams.load(steps=k).samples, _walk_plan(k, 1)) for k in (3, 10)]
        parts["spatial10_model_plan"] = ([u for u, _ in model], [e for _, e in model])
        zmp = _run(["zmp", "compare"])
        zmp_out = _run(["zmp", "compare", "--out", os.path.join(folder, "zmp")])
        parts["zmp_study"] = ([0.0], [zmp])
        parts["zmp_plots"] = ([0.0], [_less(zmp_out, zmp)])
        motor, motor_plots = [], []
        for pid_ms in ("0.1", "0.01"):
            units = 3 * 300 + 4 * round(0.3 / (float(pid_ms) * 1e-3))
            alone = _run(["motor", "compare", "--pid-dt-ms", pid_ms])
            drawn = _run(
                [
                    "motor",
                    "compare",
                    "--pid-dt-ms",
                    pid_ms,
                    "--out",
                    os.path.join(folder, f"m{pid_ms}"),
                ]
            )
            motor.append((units, alone))
            motor_plots.append((units, _less(drawn, alone)))
    parts["csv"] = ([u for u, _ in csv], [e for _, e in csv])
    parts["planar6_plots"] = ([u for u, _ in plots], [e for _, e in plots])
    parts["planar6_gif"] = ([u for u, _ in gif], [e for _, e in gif])
    parts["spatial10_plots"] = ([u for u, _ in plots10], [e for _, e in plots10])
    parts["motor_study"] = ([u for u, _ in motor], [e for _, e in motor])
    parts["motor_plots"] = ([u for u, _ in motor_plots], [e for _, e in motor_plots])
    return _print(parts, checks)


def _less(run: Estimate, plan: Estimate, earlier: Estimate | None = None) -> Estimate:
    """What a run adds to its plan: its peak above the plan's; its time above the earlier
    run's (``earlier``: the same run without this output), or above the plan's."""
    before = earlier if earlier is not None else plan
    return Estimate(
        max(0.0, run.memory_bytes - plan.memory_bytes), max(0.0, run.time_s - before.time_s)
    )


def _print(
    parts: dict[str, tuple[list[float], list[Estimate]]],
    checks: list[tuple[str, Estimate, Estimate]],
) -> dict[str, float]:
    table = costs()
    figures: dict[str, float] = {}
    print(
        f"{'part':22s} {'fit: fixed':>11s} {'per unit':>10s} {'s fixed':>8s} {'ms/unit':>9s}"
        f"   {'file: fixed':>11s} {'per unit':>10s} {'s fixed':>8s} {'ms/unit':>9s}"
    )
    for name, (units, runs) in parts.items():
        memory = [r.memory_bytes for r in runs]
        times = [r.time_s for r in runs]
        if len(units) > 1 and len(set(units)) > 1:
            fixed, per_unit = _fit(units, memory)
            fixed_s, per_unit_s = _fit(units, times)
        else:  # one size: all fixed, or all per unit
            scale = units[0] if units[0] else 1.0
            fixed, per_unit = (memory[0], 0.0) if not units[0] else (0.0, memory[0] / scale)
            fixed_s, per_unit_s = (times[0], 0.0) if not units[0] else (0.0, times[0] / scale)
        cost = table[name]
        print(
            f"{name:22s} {fixed / 1e6:9.1f}MB {per_unit:9.0f}B {fixed_s:8.2f} "
            f"{1e3 * per_unit_s:9.5f}   {cost.fixed_bytes / 1e6:9.1f}MB "
            f"{cost.bytes_per_unit:9.0f}B {cost.fixed_s:8.2f} {1e3 * cost.s_per_unit:9.5f}"
        )
        figures[f"{name}_per_unit_B"] = per_unit
        figures[f"{name}_fixed_MB"] = fixed / 1e6
    print("whole commands: measured peak, estimate, estimate / measured")
    for label, measured, estimate in checks:
        ratio = estimate.memory_bytes / max(measured.memory_bytes, 1.0)
        print(
            f"  {label:40s} {format_bytes(measured.memory_bytes):>10s} "
            f"{format_bytes(estimate.memory_bytes):>10s} {ratio:6.2f}"
            f"   time {measured.time_s:6.1f} s, estimate {estimate.time_s:6.1f} s"
        )
        figures[f"ratio {label}"] = ratio
    walk = walk_plan_estimate(Spatial10GaitParams.load(steps=10), zmp_passes=1)
    print(
        f"walk planning estimate, spatial10 Table 4.1 10 steps, 1 pass: "
        f"{format_bytes(walk.memory_bytes)}, {walk.time_s:.1f} s"
    )
    assert all(math.isfinite(v) for v in figures.values())
    return figures


if __name__ == "__main__":
    main()
