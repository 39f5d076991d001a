"""Which robots exist: the packages under ``biped.robots`` and those other packages register.

A robot is found without editing anything here:

- a built-in is a sub-package of ``biped.robots`` with a ``robot`` module defining ``ROBOT``
  (found by scanning the package, so no robot is named in this module);
- another distribution registers ``ROBOT`` objects under the entry-point group
  ``biped.robots`` (in its ``pyproject.toml``: ``[project.entry-points."biped.robots"]
  my_biped = "my_package.robot:ROBOT"``).

Robots are loaded on first use; a plug-in that fails to load is reported with its entry
point and the error, and the others are still listed. A robot described by a model file
(``--robot-file``) joins them for the process through :func:`load_file`.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
from dataclasses import dataclass
from functools import cache
from importlib.metadata import entry_points
from pathlib import Path
from typing import TYPE_CHECKING

from biped.errors import BipedError, ValidationError
from biped.robots.robot import Robot

if TYPE_CHECKING:
    from biped.sim.plant import Plant

__all__ = [
    "ENTRY_POINT_GROUP",
    "FILE_CLI_MODULE",
    "PluginError",
    "Registered",
    "failures",
    "get",
    "load_file",
    "make_plant",
    "names",
    "registered",
]

ENTRY_POINT_GROUP = "biped.robots"

FILE_CLI_MODULE = "biped.robots.model_file.cli"
"""The commands of robots from model files (``biped gait file``): such a robot is loaded
when a command runs (:func:`load_file`), so its commands are registered for every file."""


class PluginError(BipedError):
    """A registered robot could not be loaded.

    Attributes:
        where: The module or entry point.
        error: What went wrong.
    """

    def __init__(self, where: str, error: str) -> None:
        self.where = where
        self.error = error
        super().__init__(f"robot plug-in {where} could not be loaded: {error}")


@dataclass(frozen=True)
class Registered:
    """One robot and where it was found.

    Attributes:
        robot: The robot.
        origin: ``built-in (biped.robots.NAME)`` or ``entry point NAME = VALUE (DIST)``.
    """

    robot: Robot
    origin: str


def _checked(value: object, where: str) -> Robot:
    if not isinstance(value, Robot):
        raise PluginError(where, f"ROBOT is a {type(value).__name__}, not a biped Robot")
    return value


def _builtins() -> list[Registered]:
    import biped.robots as package

    found = []
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        if not info.ispkg:
            continue
        name = f"{package.__name__}.{info.name}.robot"
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as error:
            if error.name == name:  # a sub-package that is not a robot (none today)
                continue
            raise
        robot = _checked(getattr(module, "ROBOT", None), name)
        found.append(Registered(robot, f"built-in ({package.__name__}.{info.name})"))
    return found


def _plugins() -> tuple[list[Registered], list[PluginError]]:
    found, failed = [], []
    for point in entry_points(group=ENTRY_POINT_GROUP):
        dist = point.dist.name if point.dist is not None else "unknown distribution"
        where = f"entry point {point.name} = {point.value} ({dist})"
        try:
            found.append(Registered(_checked(point.load(), where), where))
        except PluginError as error:
            failed.append(error)
        except Exception as error:  # a plug-in's own bug must not hide the other robots
            failed.append(PluginError(where, f"{type(error).__name__}: {error}"))
    return found, failed


@cache
def _load() -> tuple[dict[str, Registered], tuple[PluginError, ...]]:
    robots: dict[str, Registered] = {}
    plugins, failed = _plugins()
    for entry in _builtins() + plugins:
        name = entry.robot.name
        if name in robots:
            failed.append(
                PluginError(entry.origin, f"the name {name!r} is taken by {robots[name].origin}")
            )
            continue
        robots[name] = entry
    return robots, tuple(failed)


def registered() -> dict[str, Registered]:
    """Every robot that loaded, by name (built-ins first, in name order)."""
    return dict(_load()[0])


def failures() -> tuple[PluginError, ...]:
    """The plug-ins that did not load, or whose name was taken."""
    return _load()[1]


def names() -> tuple[str, ...]:
    """The names of every robot, built-ins first."""
    return tuple(_load()[0])


def load_file(path: str | os.PathLike[str]) -> Robot:
    """Register, for this process, the robot a robot file describes; return it.

    Args:
        path: The TOML robot file (:mod:`biped.robots.model_file.description`).

    Raises:
        ValidationError: The file or its model is not valid (the field is named), or its
            robot's name is taken by another robot.
    """
    from biped.robots.model_file.file_robot import FileRobot

    robot = FileRobot.from_file(Path(path))
    robots = _load()[0]
    taken = robots.get(robot.name)
    if taken is not None and taken.origin != f"robot file {robot.parameter_file}":
        raise ValidationError("robot.name", robot.name, f"a name not taken ({taken.origin})")
    robots[robot.name] = Registered(robot, f"robot file {robot.parameter_file}")
    return robot


def get(name: str) -> Robot:
    """The robot ``name``.

    Raises:
        ValidationError: No robot has that name; the message lists those that exist.
    """
    robots = _load()[0]
    if name not in robots:
        raise ValidationError("robot", name, f"one of {', '.join(robots)}")
    return robots[name].robot


def make_plant(robot: str, kind: str, dt_s: float) -> Plant:
    """The plant the emulator of the registered robot ``robot`` drives.

    Args:
        robot: A registered robot with a hardware stack.
        kind: One of :data:`biped.hw.emulator.PLANTS`.
        dt_s: Control period in [s].

    Raises:
        ValidationError: An unknown robot, one without boards, an unknown plant, or MuJoCo
            cannot be loaded.
    """
    stacks = {name: get(name).hardware() for name in names()}
    stack = stacks.get(robot)
    if stack is None:
        valid = [name for name, found in stacks.items() if found is not None]
        raise ValidationError("robot", robot, f"one of {', '.join(valid)}")
    return stack.plant(kind, dt_s)
