"""The commands a robot's package adds to ``biped`` (``biped gait <name>``), by registry.

A robot names the module of its own commands in :attr:`biped.robots.robot.Robot.cli_module`;
that module defines ``COMMANDS``, a dict from a command's path under ``biped`` to the Typer
command: ``("gait", "<name>")`` puts it in a command group (``biped gait <name>``),
``("<command>",)`` at the top (planar6's ``biped latency``). :func:`robot_commands` collects
them for every registered robot, and those of robots from model files
(:data:`biped.robots.registry.FILE_CLI_MODULE`: ``biped gait file``), so :mod:`biped.cli.app`
names no robot. A robot whose commands cannot be loaded, or that claims a path already
taken, is left out with a warning on stderr; the other robots keep theirs.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Collection

from biped.robots import registry
from biped.robots.registry import PluginError

__all__ = ["robot_commands"]

Command = Callable[..., None]
Path = tuple[str, ...]


def _commands(
    module_name: str, where: str, groups: Collection[str], taken: Collection[Path]
) -> dict[Path, Command]:
    """The commands of ``module_name`` by path, checked against the groups and the paths taken."""
    try:
        module = importlib.import_module(module_name)
    except Exception as error:  # a plug-in's own bug must not stop the other commands
        raise PluginError(where, f"{type(error).__name__}: {error}") from error
    commands = getattr(module, "COMMANDS", None)
    if not isinstance(commands, dict):
        raise PluginError(where, "COMMANDS is not a dict of command path to command")
    for path, command in commands.items():
        shape = isinstance(path, tuple) and len(path) in (1, 2)
        if not shape or not all(isinstance(part, str) and part for part in path):
            raise PluginError(where, f"the path {path!r} is not (group, name) or (name,)")
        if len(path) == 2 and path[0] not in groups:
            raise PluginError(where, f"no group {path[0]!r}; one of {', '.join(groups)}")
        if path in taken:
            raise PluginError(where, f"the command biped {' '.join(path)} is taken")
        if not callable(command):
            raise PluginError(where, f"the command {path!r} is a {type(command).__name__}")
    return dict(commands)


def robot_commands(groups: Collection[str], taken: Collection[Path] = ()) -> dict[Path, Command]:
    """Every registered robot's commands by their path under ``biped``, registry order.

    Args:
        groups: The command groups of ``biped`` a robot may add to (``"gait"``).
        taken: The paths of the commands ``biped`` has already.
    """
    found: dict[Path, Command] = {}
    modules = [
        (str(entry.robot.cli_module), f"{entry.robot.cli_module} (commands of robot {name})")
        for name, entry in registry.registered().items()
        if entry.robot.cli_module is not None
    ]
    modules.append((registry.FILE_CLI_MODULE, f"{registry.FILE_CLI_MODULE} (robot files)"))
    for module_name, where in modules:
        try:
            commands = _commands(module_name, where, groups, {*taken, *found})
        except PluginError as error:
            print(f"biped: warning: {error}", file=sys.stderr)
            continue
        found.update(commands)
    return found
