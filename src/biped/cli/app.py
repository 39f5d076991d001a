"""Entry point of the ``biped`` command: the Typer app, its groups, and one-line errors."""

from __future__ import annotations

import signal
import sys
import textwrap
import threading
from collections.abc import Callable
from types import FrameType

import typer

from biped import __version__
from biped.cli.budget import KEPT, interrupted_line
from biped.cli.logs import LOG_LEVELS, configure_logging
from biped.cli.options import GROUP_SETTINGS
from biped.errors import BipedError, ValidationError
from biped.robots import registry

__all__ = ["app", "main"]


def _description() -> str:
    """What ``biped`` does, then each registered robot: what it is and where it comes from."""
    robots = [entry.robot for entry in registry.registered().values()]
    column = max((len(robot.name) for robot in robots), default=0) + 2
    lines = ["\b", "Robots (biped robots describes them):"]
    for robot in robots:
        # What it is, then where it comes from ("" where a plug-in leaves one out, which must
        # not stop the command); "\b" keeps the lines as they are, so each is wrapped here to
        # 78 characters with the indentation of the help.
        parts = (str(getattr(robot, part, "")) for part in ("title", "source"))
        text = [line for part in parts for line in textwrap.wrap(part, 74 - column)] or [""]
        lines.append(f"  {robot.name:{column}s}{text[0]}")
        lines += [" " * (2 + column) + line for line in text[1:]]
    return "Plan, control and simulate two-legged walking robots.\n\n" + "\n".join(lines)


app = typer.Typer(
    rich_markup_mode=None,
    name="biped",
    help=_description(),
    context_settings=GROUP_SETTINGS,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
gait_app = typer.Typer(
    rich_markup_mode=None,
    help="Plan a walking pattern and its joint trajectories.",
    context_settings=GROUP_SETTINGS,
    no_args_is_help=True,
)
app.add_typer(gait_app, name="gait")
robot_app = typer.Typer(
    rich_markup_mode=None,
    help="Write a robot file from a model file (biped robot init), and check one.",
    context_settings=GROUP_SETTINGS,
    no_args_is_help=True,
)


def _version(value: bool) -> None:
    if value:
        print(f"biped {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
    verbose: bool = typer.Option(
        False,
        "-v",
        "--verbose",
        help="Log more to stderr: -v INFO records, -vv DEBUG ones too (default: warnings and "
        "errors, such as what a hardware link reports).",
    ),
    log_level: bool = typer.Option(
        False,
        "--log-level",
        help=f"--log-level LEVEL, LEVEL one of {', '.join(LOG_LEVELS)}: log records at or "
        "above it to stderr (wins over -v; default warning).",
    ),
) -> None:
    """Plan, control and simulate two-legged walking robots."""
    # -v and --log-level are read by main() before Typer sees the command line (a root
    # option that takes a value would have Typer load pydantic for every command, help
    # screens included); they are declared here for the help.


def _register() -> None:
    # Commands live in modules of their own; each registers here, in the order --help lists
    # them: the hardware commands, each robot's own commands at the top (biped latency),
    # the others; then the groups, with each robot's commands in them (biped gait NAME).
    from biped.cli.hw import emulate_command, run_command
    from biped.cli.motor import motor_app
    from biped.cli.reproduce import reproduce_command
    from biped.cli.robot_commands import robot_commands
    from biped.cli.robots import model_command, robots_command
    from biped.cli.view import view_command
    from biped.cli.walk import walk_command
    from biped.cli.zmp import zmp_app

    first: dict[str, Callable[..., None]] = {"emulate": emulate_command, "run": run_command}
    then: dict[str, Callable[..., None]] = {
        "walk": walk_command,
        "robots": robots_command,
        "model": model_command,
        "view": view_command,
        "reproduce": reproduce_command,
    }
    groups = {"gait": gait_app, "motor": motor_app, "zmp": zmp_app, "robot": robot_app}
    taken = {(name,) for name in (*first, *then, *groups)}
    own = robot_commands(("gait", "robot"), taken)
    for name, command in first.items():
        app.command(name)(command)
    for path, command in own.items():
        if len(path) == 1:
            app.command(path[0])(command)
    for name, command in then.items():
        app.command(name)(command)
    app.add_typer(motor_app, name="motor")
    app.add_typer(zmp_app, name="zmp")
    app.add_typer(robot_app, name="robot")
    for path, command in own.items():
        if len(path) == 2:
            groups[path[0]].command(path[1])(command)


_register()


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that it stops as on Ctrl-C: motors braked,
    unfinished output folders removed."""


_INTERRUPTED = 130
"""Exit status of an interrupted command (128 + SIGINT)."""

_terminated: list[int] = []  # the SIGTERMs received (Typer turns the exception into exit 130)


def _terminate(signum: int, frame: FrameType | None) -> None:
    _terminated.append(signum)
    raise _Terminated


def main(argv: list[str] | None = None) -> int:
    """Run the command line; print bad input as one line and return a non-zero status."""
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if in_main else None
    _terminated.clear()
    KEPT.clear()
    try:
        status = _main(argv)
        if _terminated:
            print(interrupted_line("terminated"), file=sys.stderr)
            return 143
        return status
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)


def _logging_options(argv: list[str]) -> tuple[int, str | None, list[str]]:
    """Take -v/--verbose and --log-level out of the root's options (those before the
    command); return how many -v, the level, and the rest of the command line.

    Args:
        argv: The command line, without the program's name.

    Raises:
        ValidationError: ``--log-level`` has no value.
    """
    verbose, level, rest = 0, None, []
    tokens = iter(argv)
    for token in tokens:
        if not token.startswith("-"):  # the command: the rest is its own
            rest.append(token)
            rest.extend(tokens)
            break
        if token == "--verbose" or (len(token) > 1 and token.strip("v") == "-"):
            verbose += 1 if token == "--verbose" else len(token) - 1
        elif token == "--log-level":
            level = next(tokens, None)
            if level is None:
                raise ValidationError("--log-level", "", f"one of {', '.join(LOG_LEVELS)}")
        elif token.startswith("--log-level="):
            level = token.partition("=")[2]
        else:
            rest.append(token)
    return verbose, level, rest


def _main(argv: list[str] | None) -> int:
    try:
        verbose, level, args = _logging_options(list(sys.argv[1:] if argv is None else argv))
        configure_logging(verbose, level)
        result = app(args=args, standalone_mode=False, prog_name="biped")
        if result == _INTERRUPTED:
            # Typer catches a KeyboardInterrupt (Ctrl-C, SIGTERM, a viewer's window closed)
            # raised in a command and returns 130, which no command returns itself.
            return _interrupted(_Terminated() if _terminated else KeyboardInterrupt())
    except typer.Exit as stop:
        return int(stop.exit_code)
    except typer.Abort:
        print("biped: aborted", file=sys.stderr)
        return 130
    except typer.TyperException as error:
        # Usage errors: unknown option, bad value, missing argument.
        message = error.format_message() if hasattr(error, "format_message") else str(error)
        if _no_command(error):
            # `biped` (or `biped gait`) alone: its help, as the mistake needs no more; exit 2
            # as Click's own no-command case and argparse's missing subcommand, so that a
            # script that lost its command fails. `biped --help` prints it with status 0.
            print(message, file=sys.stderr)
            return 2
        print(f"biped: error: {message}", file=sys.stderr)
        return 2
    except BipedError as error:
        # Bad input is an error (2); a safe stop (3) or a walk's verdict (4-6) is a result.
        if error.exit_status == 2:
            print(f"biped: error: {error}", file=sys.stderr)
        else:
            print(f"biped: {error}", file=sys.stderr)
        return error.exit_status
    except OSError as error:
        # The file system or a device refused (full disk, no permission, a vanished port).
        where = f"{error.filename}: " if error.filename else ""
        print(f"biped: error: {where}{error.strerror or error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as stop:
        return _interrupted(stop)
    return int(result) if isinstance(result, int) else 0


def _no_command(error: Exception) -> bool:
    """Whether ``error`` is Typer's "no command given, here is the help" (a group called
    without arguments); matched by name, as Typer keeps its Click exceptions private."""
    return any(kind.__name__ == "NoArgsIsHelpError" for kind in type(error).__mro__)


def _interrupted(stop: KeyboardInterrupt) -> int:
    """Say in one line that the command was interrupted and what it kept; exit status 130.

    Ctrl-C, or a viewer's window closed (which says so); SIGTERM is said by :func:`main`.
    """
    if not isinstance(stop, _Terminated):
        why = str(stop)
        print(interrupted_line(f"interrupted ({why})" if why else "interrupted"), file=sys.stderr)
    return _INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
