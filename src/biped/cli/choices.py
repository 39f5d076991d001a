"""How an option's help shows a fixed set of values: ``<a|b>``, as Typer shows an enum's.

The commands check their values themselves (each refusal names the option and the valid
values), so an option with a fixed set keeps ``str`` as its type and shows the set as its
metavar.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["choices"]


def choices(values: Iterable[str]) -> str:
    """The metavar of an option that takes one of ``values``: ``<a|b|c>``."""
    return "<" + "|".join(values) + ">"
