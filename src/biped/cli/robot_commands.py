"""The commands a robot's package adds to ``biped`` (``biped gait <name>``), by registry.

A robot names the module of its own commands in :attr:`biped.robots.robot.Robot.cli_module`;
that module defines ``COMMANDS``, a dict from a command group of ``biped`` (``"gait"``) to
the Typer command the group runs under the robot's name. :func:`robot_commands` collects
them for every registered robot, so :mod:`biped.cli.app` names no robot. A plug-in whose
commands cannot be loaded is left out with a warning on stderr; the other robots keep theirs.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Collection

from biped.robots import registry
from biped.robots.registry import PluginError
from biped.robots.robot import Robot

__all__ = ["robot_commands"]

Command = Callable[..., None]


def _commands(robot: Robot, groups: Collection[str]) -> dict[str, Command]:
    """``robot``'s commands by group, checked against the groups ``biped`` has."""
    where = f"{robot.cli_module} (commands of robot {robot.name})"
    try:
        module = importlib.import_module(str(robot.cli_module))
    except Exception as error:  # a plug-in's own bug must not stop the other commands
        raise PluginError(where, f"{type(error).__name__}: {error}") from error
    commands = getattr(module, "COMMANDS", None)
    if not isinstance(commands, dict):
        raise PluginError(where, "COMMANDS is not a dict of command group to command")
    for group, command in commands.items():
        if group not in groups:
            raise PluginError(where, f"no group {group!r}; one of {', '.join(groups)}")
        if not callable(command):
            raise PluginError(where, f"the {group} command is a {type(command).__name__}")
    return dict(commands)


def robot_commands(groups: Collection[str]) -> dict[str, dict[str, Command]]:
    """Each command group's robot commands: group → robot name → command, registry order.

    Args:
        groups: The command groups ``biped`` has; a command for any other is refused.
    """
    found: dict[str, dict[str, Command]] = {group: {} for group in groups}
    for name, entry in registry.registered().items():
        if entry.robot.cli_module is None:
            continue
        try:
            commands = _commands(entry.robot, groups)
        except PluginError as error:
            print(f"biped: warning: {error}", file=sys.stderr)
            continue
        for group, command in commands.items():
            found[group][name] = command
    return found
