"""What the commands' options share: how a fixed set of values shows, and the groups' settings.

The commands check their values themselves (each refusal names the option and the valid
values), so an option with a fixed set keeps ``str`` as its type and shows the set as its
metavar, as Typer shows an enum's.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

__all__ = ["GROUP_SETTINGS", "choices"]

GROUP_SETTINGS: dict[str, Any] = {"default_map": {"help": False}}
"""The context settings of ``biped`` and of each command group: a --help not given is False.

Typer converts an option's value unless it is a bool; the value of a --help not given is
None, and building its converter loads pydantic, which no help screen needs. With False as
its default, ``biped CMD --help`` converts no value of the groups above CMD.
"""


def choices(values: Iterable[str]) -> str:
    """The metavar of an option that takes one of ``values``: ``<a|b|c>``."""
    return "<" + "|".join(values) + ">"
