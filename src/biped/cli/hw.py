"""``biped emulate`` and ``biped run``: a robot's boards, emulated or real, and a walk on them.

Both take the robot from the registry and reach its boards through its hardware stack
(:meth:`biped.robots.robot.Robot.hardware`, :mod:`biped.robots.hardware`): what every robot
shares is checked here, the rest by the stack, and each option's help gives every robot's
part. A study of one robot's link (``biped latency``) is one of that robot's own commands.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from biped.cli.options import choices
from biped.cli.tables import fill_line
from biped.errors import RunStoppedError, ValidationError
from biped.hw.emulator import PLANTS, BoardsEmulator
from biped.robots import registry
from biped.robots.hardware import FIRMWARES

if TYPE_CHECKING:
    from biped.hw.transport import Transport
    from biped.robots.hardware import HardwareStack

__all__ = ["emulate_command", "run_command"]


def _stacks() -> dict[str, HardwareStack]:
    """Every registered robot that has boards, and its hardware stack, registry order."""
    found = {name: registry.get(name).hardware() for name in registry.names()}
    return {name: stack for name, stack in found.items() if stack is not None}


_STACKS = _stacks()


def _stack(robot: str) -> HardwareStack:
    if robot not in _STACKS:
        raise ValidationError("ROBOT", robot, f"one of {list(_STACKS)}")
    return _STACKS[robot]


def _baud(baud: int) -> int:
    if baud <= 0:
        raise ValidationError("--baud", baud, "a line rate > 0 bit/s, e.g. 9600 or 115200")
    return baud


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


def _limit_max_deg(robot: str) -> float:
    """The narrowest joint range of the robot [deg]: a tracking limit beyond it means none."""
    found = registry.get(robot)
    lower, upper = found.joint_limits_rad(found.load_params())
    return math.degrees(min(u - lo for lo, u in zip(lower, upper, strict=True)))


# The options' help, each robot's part from its stack.
_ROBOTS_HELP = "The robot: " + " or ".join(_STACKS) + "."
_FIRMWARE_HELP = " ".join(
    f"{name} boards: {stack.firmware_note}."
    for name, stack in _STACKS.items()
    if stack.firmware_note
)
_PORT_HELP = (
    "; ".join(
        ["Serial port"]
        + [
            f"{name} needs {stack.ports_note}"
            for name, stack in _STACKS.items()
            if stack.ports_note
        ]
    )
    + "."
)
_CONTROLLER_HELP = (
    "; ".join(f"{name}: {stack.controllers_note}" for name, stack in _STACKS.items()) + "."
)
_STEPS_HELP = (
    "Steps of the walk: "
    + ", ".join(
        f"{name} 2-{stack.max_steps}" + (f" ({stack.steps_note})" if stack.steps_note else "")
        for name, stack in _STACKS.items()
    )
    + "."
)


def emulate_command(
    robot: str = typer.Argument(..., help=_ROBOTS_HELP),
    baud: int = typer.Option(9600, "--baud", help="Line rate [bit/s] (planar6's thesis: 9600)."),
    plant: str = typer.Option(
        "joint",
        "--plant",
        metavar=choices(PLANTS),
        help="joint (joint-level) or mujoco (the robot on a test stand).",
    ),
    duration: float | None = typer.Option(
        None, "--duration", help="Stop after this many seconds (default: until Ctrl-C)."
    ),
    firmware: str = typer.Option(
        "python", "--firmware", metavar=choices(FIRMWARES), help=_FIRMWARE_HELP
    ),
    log: Path | None = typer.Option(
        None,
        "--log",
        help="CSV of the plant's own joint angles and duties every sample, from the start "
        "(what the joints did, whatever the PC believes; biped run --plant-log reads it).",
    ),
) -> None:
    """Emulate the robot's microcontrollers on pseudo-terminals and print their paths."""
    stack = _stack(robot)
    _baud(baud)
    if duration is not None and not (math.isfinite(duration) and duration > 0.0):
        raise ValidationError("--duration", duration, "a time > 0 s")
    if firmware not in FIRMWARES:
        raise ValidationError("--firmware", firmware, " or ".join(f"'{f}'" for f in FIRMWARES))
    _check_log(log)
    emulator = stack.emulator(baud, plant, firmware)
    if log is not None:
        if not isinstance(emulator, BoardsEmulator):
            emulator.close()
            raise ValidationError("--log", str(log), f"no plant log for {robot}'s emulator")
        emulator.record_plant(log)
    try:
        for name, path in zip(emulator.names, emulator.ports, strict=True):
            print(f"{name}: {path}", flush=True)
        print(f"emulating {robot} at {baud} baud; Ctrl-C to stop", flush=True)
        with contextlib.suppress(KeyboardInterrupt):
            emulator.run(duration)
    finally:
        emulator.close()


def run_command(
    robot: str = typer.Argument(..., help=_ROBOTS_HELP),
    port: list[str] = typer.Option(..., "--port", help=_PORT_HELP),
    baud: int = typer.Option(9600, "--baud", help="Line rate [bit/s]."),
    controller: str | None = typer.Option(None, "--controller", help=_CONTROLLER_HELP),
    steps: int = typer.Option(3, "--steps", help=_STEPS_HELP),
    log: Path | None = typer.Option(None, "--log", help="CSV log of every tick."),
    limit_deg: float = typer.Option(
        45.0,
        "--limit-deg",
        help="Tracking-error stop [deg], at most the narrowest joint range. A run that stops "
        "safely before completing exits with status 3.",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the figures as JSON."),
    plant_log: Path | None = typer.Option(
        None,
        "--plant-log",
        help="The plant log of the emulator driven (biped emulate --log): the tracking "
        "error against the plant's own angles is reported beside the program's (needs --log).",
    ),
) -> None:
    """Walk the robot through its microcontrollers (real ports or biped emulate).

    The boards are checked first (which leg on which port, protocol version); exit status 0
    when the walk completed, 3 when the robot was stopped safely part-way, 2 on bad input.
    """
    from biped.hw.run import ProgramConfig
    from biped.jobs.budget import gait_estimate
    from biped.resources import check_size

    stack = _stack(robot)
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
    if plant_log is not None and log is None:
        raise ValidationError("--plant-log", str(plant_log), "given with --log (the run's log)")
    config = ProgramConfig(tracking_limit_rad=math.radians(limit_deg))
    controller = stack.check_run(port, controller, steps)
    _check_log(log)
    gait = stack.run_gait(steps)
    check_size(
        "--steps",
        steps,
        lambda k: gait_estimate(gait.with_options(steps=k)),
        2,
        "steps",
        "free memory first",
    )
    transports = _open_all(port, baud)  # before planning: a wrong port fails at once
    try:
        result = stack.run(transports, gait, baud, controller, config, log)
    finally:
        for transport in transports:
            transport.close()
    truth = None
    if plant_log is not None and log is not None and result.ticks:
        from biped.hw.truth import true_tracking_error

        time.sleep(0.5)  # the emulator writes its log every 0.25 s
        truth = true_tracking_error(log, plant_log)
    if as_json:
        figures = result.as_dict()
        if truth is not None:
            figures["true_tracking_error_deg"] = float(truth.true_deg.max())
            figures["belief_error_deg"] = float(truth.belief_deg.max())
        print(json.dumps(figures, indent=2))
    else:
        if result.home_ticks:
            print(
                f"homing: {result.home_ticks} ticks from {result.home_from_deg:.1f} deg off "
                "the walk's first pose"
            )
        print(
            f"{result.ticks} ticks, stop: {result.stop_reason}; "
            f"bad CRC {result.counters.get('frames_bad_crc', 0)}, "
            f"dropped {result.counters.get('frames_dropped', 0)}, "
            f"p99 tick {result.p99_tick_ms:.3f} ms, "
            f"worst tick {result.worst_tick_ms:.3f} ms, "
            f"overruns {result.counters.get('overruns', 0)}, "
            f"max tracking error {result.max_tracking_error_deg:.2f} deg"
        )
        if result.line:
            print(fill_line(result.line))
        if truth is not None:
            print(truth.summary())
        # Every kind of link event, counted (each was logged as it happened).
        counts = ", ".join(f"{label} {count}" for label, count in result.event_counts())
        print(fill_line(f"link events: {counts}", subsequent_indent="  "))
    if result.stop_reason != "completed":
        raise RunStoppedError(result.stop_reason, result.message)
