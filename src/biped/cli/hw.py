"""``biped emulate``, ``biped run`` and ``biped latency``: the hardware link and its study."""

from __future__ import annotations

import contextlib
import json
import math
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from biped.errors import RunStoppedError, ValidationError

if TYPE_CHECKING:
    from biped.hw.transport import Transport
    from biped.robots.spatial10.gait import Spatial10Walk

__all__ = ["emulate_command", "latency_command", "run_command"]

ROBOTS = ("planar6", "spatial10")


def _robot(robot: str) -> str:
    if robot not in ROBOTS:
        raise ValidationError("ROBOT", robot, f"one of {list(ROBOTS)}")
    return robot


def _baud(baud: int) -> int:
    if baud <= 0:
        raise ValidationError("--baud", baud, "a line rate > 0 bit/s, e.g. 9600 or 115200")
    return baud


# Longest walks `biped run` plans [steps]: planar6's default gait, an hour (3600 steps plan in
# 5 s and 0.33 GB here); spatial10's master holds at most 7 steps of its gait in its EEPROM.
_MAX_STEPS = {"planar6": 3600, "spatial10": 7}


def _check_steps(steps: int, largest: int) -> None:
    if not 2 <= steps <= largest:
        raise ValidationError("--steps", steps, f"an integer in [2, {largest}]")


def _check_log(log: Path | None) -> None:
    """A log path that can be written, checked before anything moves or is planned."""
    if log is None:
        return
    if log.is_dir():
        raise ValidationError("--log", str(log), "a file path (this is a folder)")
    folder = log.parent if str(log.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValidationError(
            "--log", str(log), f"a file in a folder that can be made ({error.strerror})"
        ) from None
    if not os.access(folder, os.W_OK):
        raise ValidationError("--log", str(log), f"a file in a writable folder ({folder} is not)")


def _open_all(ports: list[str], baud: int) -> list[Transport]:
    """Open every port, or none: a failure closes the ones already open."""
    from biped.hw.transport import open_serial

    opened: list[Transport] = []
    try:
        for path in ports:
            opened.append(open_serial(path, baud))
    except BaseException:
        for transport in opened:
            transport.close()
        raise
    return opened


def _check_fits_the_master(walk: Spatial10Walk, steps: int) -> None:
    from biped.robots.spatial10.program import upload_frames
    from biped.robots.spatial10.protocol import EEPROM_BYTES, WalkHeader, upload_bytes

    needed = upload_bytes(WalkHeader.decode(upload_frames(walk)[0].payload))
    if needed > EEPROM_BYTES:
        raise ValidationError(
            "--steps",
            steps,
            f"a walk the master's {EEPROM_BYTES}-byte EEPROM holds ({steps} steps need "
            f"{needed} bytes)",
        )


def _limit_max_deg(robot: str) -> float:
    """The narrowest joint range of the robot [deg]: a tracking limit beyond it means none."""
    if robot == "planar6":
        from biped.robots.planar6 import Planar6Params

        params = Planar6Params.load()
        spans = [u - lo for lo, u in zip(params.lower, params.upper, strict=True)]
    else:
        from biped.robots.spatial10 import Spatial10Params

        robot10 = Spatial10Params.load()
        spans = [u - lo for lo, u in zip(robot10.lower_rad, robot10.upper_rad, strict=True)]
    return math.degrees(min(spans))


def emulate_command(
    robot: str = typer.Argument(..., help="planar6 or spatial10."),
    baud: int = typer.Option(9600, "--baud", help="Line rate [bit/s] (seed 000: 9600)."),
    plant: str = typer.Option("joint", "--plant", help="joint (joint-level) or mujoco."),
    duration: float | None = typer.Option(
        None, "--duration", help="Stop after this many seconds (default: until Ctrl-C)."
    ),
    firmware: str = typer.Option(
        "python",
        "--firmware",
        help="planar6 boards: python (emulated) or c (the ATmega16 firmware's core, "
        "compiled with the system C compiler).",
    ),
) -> None:
    """Emulate the robot's microcontrollers on pseudo-terminals and print their paths."""
    from biped.hw.emulator import Planar6Emulator, make_plant
    from biped.robots.spatial10.emulator import Spatial10Emulator

    _robot(robot)
    _baud(baud)
    if duration is not None and not (math.isfinite(duration) and duration > 0.0):
        raise ValidationError("--duration", duration, "a time > 0 s")
    if firmware not in ("python", "c"):
        raise ValidationError("--firmware", firmware, "'python' or 'c'")
    emulator: Planar6Emulator | Spatial10Emulator
    if robot == "planar6":
        emulator = Planar6Emulator(baud, make_plant(robot, plant, 0.01), firmware=firmware)
    else:
        if firmware != "python":
            raise ValidationError("--firmware", firmware, "'python' for spatial10")
        emulator = Spatial10Emulator(baud, make_plant(robot, plant, 1e-3))
    try:
        for name, path in zip(emulator.names, emulator.ports, strict=True):
            print(f"{name}: {path}", flush=True)
        print(f"emulating {robot} at {baud} baud; Ctrl-C to stop", flush=True)
        with contextlib.suppress(KeyboardInterrupt):
            emulator.run(duration)
    finally:
        emulator.close()


def run_command(
    robot: str = typer.Argument(..., help="planar6 or spatial10."),
    port: list[str] = typer.Option(
        ..., "--port", help="Serial port; planar6 needs two (right leg, then left leg)."
    ),
    baud: int = typer.Option(9600, "--baud", help="Line rate [bit/s]."),
    controller: str | None = typer.Option(
        None,
        "--controller",
        help="planar6: a chapter-6 gain set (pid_II); spatial10: lq_servo (on the slaves).",
    ),
    steps: int = typer.Option(
        3,
        "--steps",
        help="Steps of the walk: planar6 2-3600, spatial10 2-7 (the master's 4 KB EEPROM).",
    ),
    log: Path | None = typer.Option(None, "--log", help="CSV log of every tick."),
    limit_deg: float = typer.Option(
        45.0,
        "--limit-deg",
        help="Tracking-error stop [deg], at most the narrowest joint range. A run that stops "
        "safely before completing exits with status 3.",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the figures as JSON."),
) -> None:
    """Walk the robot through its microcontrollers (real ports or ``biped emulate``).

    The boards are checked first (which leg on which port, protocol version); exit status 0
    when the walk completed, 3 when the robot was stopped safely part-way, 2 on bad input.
    """
    from biped.hw.transport import open_serial
    from biped.jobs.budget import gait_estimate
    from biped.resources import check_size
    from biped.robots.planar6.program import ProgramConfig, RunResult

    _robot(robot)
    _baud(baud)
    if len(set(port)) < len(port):
        raise ValidationError("--port", port, "different ports, one per board")
    limit_max_deg = _limit_max_deg(robot)
    if not (math.isfinite(limit_deg) and 0.0 < limit_deg <= limit_max_deg):
        raise ValidationError(
            "--limit-deg",
            limit_deg,
            f"an angle in (0, {limit_max_deg:.1f}] deg, the narrowest joint range (a larger "
            "limit would not stop the robot before a joint left its range)",
        )
    config = ProgramConfig(tracking_limit_rad=math.radians(limit_deg))
    result: RunResult
    if robot == "planar6":
        from biped.actuation.pid import GAIN_SETS, DutyPID, load_gain_set
        from biped.robots.planar6 import Planar6Params
        from biped.robots.planar6.gait import plan_walk
        from biped.robots.planar6.latency import count_rad
        from biped.robots.planar6.pattern import Planar6GaitParams
        from biped.robots.planar6.program import run_planar6

        controller = controller or "pid_II"
        if controller not in GAIN_SETS:
            raise ValidationError("--controller", controller, f"one of {list(GAIN_SETS)}")
        if len(port) != 2:
            raise ValidationError("--port", port, "two ports for planar6: right leg, left leg")
        _check_steps(steps, _MAX_STEPS["planar6"])
        _check_log(log)
        gait6 = Planar6GaitParams(steps=steps)
        check_size(
            "--steps",
            steps,
            lambda k: gait_estimate(gait6.with_options(steps=k)),
            2,
            "steps",
            "free memory first",
        )
        transports = _open_all(port, baud)  # before planning: a wrong port fails at once
        try:
            walk = plan_walk(Planar6Params.load(), gait6)
            result = run_planar6(
                transports,
                walk.joints,
                DutyPID(load_gain_set(controller)),
                count_rad(),
                config,
                log,
            )
        finally:
            for transport in transports:
                transport.close()
    else:
        from biped.robots.spatial10 import Spatial10Params
        from biped.robots.spatial10.gait import Spatial10GaitParams
        from biped.robots.spatial10.gait import plan_walk as plan_spatial10
        from biped.robots.spatial10.program import run_spatial10

        if controller not in (None, "lq_servo"):
            raise ValidationError("--controller", controller, "lq_servo (on the slaves)")
        if len(port) != 1:
            raise ValidationError("--port", port, "one port for spatial10: the master")
        _check_steps(steps, _MAX_STEPS["spatial10"])
        _check_log(log)
        gait = Spatial10GaitParams.load(
            steps=steps, step_period_s=1.0, double_support_s=0.4, hold_s=0.5, n_preview=600
        )
        check_size(
            "--steps",
            steps,
            lambda k: gait_estimate(gait.with_options(steps=k)),
            2,
            "steps",
            "free memory first",
        )
        transport = open_serial(port[0], baud)  # before planning: a wrong port fails at once
        try:
            walk10 = plan_spatial10(Spatial10Params.load(), gait)
            _check_fits_the_master(walk10, steps)
            result = run_spatial10(transport, walk10, baud, config, log)
        finally:
            transport.close()
    if as_json:
        print(json.dumps(result.as_dict(), indent=2))
    else:
        print(
            f"{result.ticks} ticks, stop: {result.stop_reason}; "
            f"bad CRC {result.counters.get('frames_bad_crc', 0)}, "
            f"dropped {result.counters.get('frames_dropped', 0)}, "
            f"p99 tick {result.p99_tick_ms:.3f} ms, "
            f"max tracking error {result.max_tracking_error_deg:.2f} deg"
        )
    if result.stop_reason != "completed":
        raise RunStoppedError(result.stop_reason, result.message)


def latency_command(
    steps: int = typer.Option(3, "--steps", help="Steps of the planar6 walk."),
    controller: str = typer.Option("pid_II", "--controller", help="Chapter-6 gain set."),
    as_json: bool = typer.Option(False, "--json", help="Print the table as JSON."),
) -> None:
    """Tracking error of planar6 at 9600 and 115200 baud over the emulator, and in process."""
    from biped.actuation.pid import GAIN_SETS
    from biped.robots.planar6 import Planar6Params
    from biped.robots.planar6.gait import plan_walk
    from biped.robots.planar6.latency import latency_study
    from biped.robots.planar6.pattern import Planar6GaitParams

    if controller not in GAIN_SETS:
        raise ValidationError("--controller", controller, f"one of {list(GAIN_SETS)}")
    start = time.monotonic()
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams(steps=steps))
    rows = latency_study(walk.joints, controller)
    if as_json:
        table = [
            {
                "label": r.label,
                "baud": r.baud,
                "delay_periods": r.delay_periods,
                "max_error_deg": list(r.max_error_deg),
            }
            for r in rows
        ]
        print(json.dumps(table, indent=2))
        return
    joints = walk.joints.joints
    print(f"{'run':28s} delay " + " ".join(f"{j:>8s}" for j in joints))
    for r in rows:
        print(
            f"{r.label:28s} {r.delay_periods:5d} " + " ".join(f"{e:8.2f}" for e in r.max_error_deg)
        )
    print(f"(max |error| per joint in deg; {time.monotonic() - start:.1f} s)")
