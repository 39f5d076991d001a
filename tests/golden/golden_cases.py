"""What the two reference robots do, recorded: every command on fixed arguments.

A refactor must not change what planar6 and spatial10 do. Each case below runs one command
(in this process, through :func:`biped.cli.app.main`) or one virtual-time bench on fixed
arguments and returns its outputs as text: the CSV files and JSON summaries it writes and
what it prints with ``--json``. ``python tests/golden/golden_cases.py --record`` writes them to
``tests/data/golden/<case>/``; ``test_golden.py`` runs every case again and compares.

Left out of the comparison, because they measure the machine and not the robot: wall-clock
times, real-time factors and versions; the output folder's path is written ``<out>``. Every
other value is compared: text exactly, numbers within what a CPU's BLAS kernel and compiled
instructions can move them (``golden_compare.py``).
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent.parent / "data" / "golden"
# Keys whose values measure the machine (time, speed) or the run's place, never the robot.
VOLATILE_KEYS = frozenset(
    {
        "real_time_factor",
        "wall_time_s",
        "elapsed_s",
        "plan_time_s",
        "simulation_time_s",
        "report_time_s",
        "version",
        "versions",
        "out",
        "out_dir",
        "command",
        "created",
    }
)


def _volatile(key: str) -> bool:
    return key in VOLATILE_KEYS or key.startswith("wall")


def _scrub(value: object) -> object:
    """``value`` with every volatile key removed, at any depth."""
    if isinstance(value, dict):
        return {k: _scrub(v) for k, v in value.items() if not _volatile(k)}
    if isinstance(value, list):
        return [_scrub(v) for v in value]
    return value


def _json_text(text: str) -> str:
    return json.dumps(_scrub(json.loads(text)), indent=1, sort_keys=True) + "\n"


def _cli(argv: list[str], files: tuple[str, ...] = (), out_flag: bool = True) -> dict[str, str]:
    """Run ``biped ARGV --json`` (with ``--out`` to a fresh folder); stdout and ``files``."""
    from biped.cli.app import main

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        args = [*argv, "--json"] + (["--out", str(out)] if out_flag else [])
        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer):
            status = main(args)
        stdout = buffer.getvalue().replace(str(out), "<out>")
        result = {"status.txt": f"{status}\n", "stdout.json": _json_text(stdout)}
        for name in files:
            text = (out / name).read_text(encoding="utf-8").replace(str(out), "<out>")
            result[name] = _json_text(text) if name.endswith(".json") else text
    return result


def _planar6_bench() -> dict[str, str]:
    """The PC program walks the two emulated leg boards (Python firmware) in virtual time."""
    from biped.actuation.pid import DutyPID, load_gain_set
    from biped.hw.virtual import VirtualBench
    from biped.robots.planar6 import Planar6Params
    from biped.robots.planar6.emulator import Planar6Emulator
    from biped.robots.planar6.gait import plan_walk
    from biped.robots.planar6.latency import count_rad
    from biped.robots.planar6.params import shipped_parameters as planar6_parameters
    from biped.robots.planar6.pattern import Planar6GaitParams
    from biped.robots.planar6.program import run_planar6

    walk = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=2)).joints
    emulator = Planar6Emulator(9600, q0_rad=walk.q[0], firmware="python", open_ptys=False)
    bench = VirtualBench(emulator)
    result = run_planar6(
        bench.ports,
        walk,
        DutyPID(load_gain_set("pid_II", planar6_parameters())),
        count_rad(),
        clock=bench.clock,
    )
    bench.clock.sleep(0.1)
    lines = [f"{s.t_s!r} {s.board} {s.levels} {s.brake} {s.applied}" for s in bench.trace]
    return {
        "trace.txt": "\n".join(lines) + "\n",
        "result.txt": f"{result.stop_reason}\n{result.q.tolist()!r}\n",
    }


def _spatial10_bench() -> dict[str, str]:
    """The PC program walks the emulated master and slaves over the joint-level plant."""
    from biped.hw.virtual import VirtualBench
    from biped.robots.spatial10 import Spatial10Params
    from biped.robots.spatial10.emulator import Spatial10Emulator
    from biped.robots.spatial10.gait import Spatial10GaitParams
    from biped.robots.spatial10.gait import plan_walk as plan_spatial10
    from biped.robots.spatial10.program import run_spatial10

    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
    )
    walk = plan_spatial10(Spatial10Params.load(), gait)
    emulator = Spatial10Emulator(baud=115200, open_ptys=False)
    bench = VirtualBench(emulator)
    result = run_spatial10(bench.ports[0], walk, 115200, clock=bench.clock)
    bench.clock.sleep(0.1)
    return {"result.txt": f"{result.stop_reason}\n{result.q.tolist()!r}\n"}


_SPATIAL10_GAIT = (
    "gait spatial10 --steps 3 --step-period 0.8 --double-support 0.2 --preview 300"
    " --decimate 5 --no-gif --no-plots"
)
CASES: dict[str, Callable[[], dict[str, str]]] = {
    "gait_planar6": lambda: _cli(
        ["gait", "planar6", "--steps", "3", "--no-gif", "--no-plots"],
        ("joints.csv", "task_space.csv", "summary.json"),
    ),
    "gait_spatial10": lambda: _cli(
        _SPATIAL10_GAIT.split(),
        ("joints.csv", "com_zmp.csv", "feet.csv", "summary.json"),
    ),
    "zmp_compare": lambda: _cli(["zmp", "compare"], out_flag=False),
    "motor_compare": lambda: _cli(["motor", "compare"], out_flag=False),
    # A walk's summary.json is the text its --json prints (tests/cli/test_walk_report.py),
    # so stdout.json holds it.
    "walk_spatial10_brisk": lambda: _cli(
        ["walk", "--gait", "brisk", "--steps", "4", "--no-video"], ("log.csv",)
    ),
    "walk_planar6_free": lambda: _cli(
        ["walk", "--robot", "planar6", "--steps", "3", "--no-video"], ("log.csv",)
    ),
    "walk_planar6_hung": lambda: _cli(
        [
            "walk",
            "--robot",
            "planar6",
            "--hung",
            "--controller",
            "pid_II",
            "--steps",
            "3",
            "--no-video",
        ]
    ),
    "bench_planar6": _planar6_bench,
    "bench_spatial10": _spatial10_bench,
}


def record(names: list[str]) -> None:
    """Run the cases ``names`` (all when empty) and write their outputs under GOLDEN."""
    for name in names or list(CASES):
        folder = GOLDEN / name
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.iterdir():
            old.unlink()
        for file, text in CASES[name]().items():
            (folder / file).write_text(text, encoding="utf-8")
        print(f"recorded {name}: {sorted(p.name for p in folder.iterdir())}")


if __name__ == "__main__":
    if sys.argv[1:2] != ["--record"]:
        sys.exit("usage: python tests/golden/golden_cases.py --record [CASE ...]")
    record(sys.argv[2:])
