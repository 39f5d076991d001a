"""Every public function documents each of its arguments (Google style ``Args:``)."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from collections.abc import Iterator

import pytest

import biped

# Entry points whose options are documented by their ``help=`` texts instead: the CLI, and
# each robot's own commands (``biped.robots.<name>.cli``).
_CLI_PACKAGE = "biped.cli"
_ROBOT_CLI = re.compile(r"biped\.robots\.\w+\.cli")


def _public_callables() -> Iterator[tuple[str, object]]:
    for info in pkgutil.walk_packages(biped.__path__, prefix="biped."):
        if info.name.startswith(_CLI_PACKAGE) or _ROBOT_CLI.fullmatch(info.name):
            continue
        module = importlib.import_module(info.name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if getattr(obj, "__module__", None) != module.__name__:
                continue  # re-exported: checked where it is defined
            if inspect.isfunction(obj):
                yield f"{module.__name__}.{name}", obj
            elif inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if inspect.isfunction(member) and not attr.startswith("_"):
                        yield f"{module.__name__}.{name}.{attr}", member


def _undocumented(function: object) -> list[str]:
    doc = inspect.getdoc(function) or ""
    signature = inspect.signature(function)  # type: ignore[arg-type]
    skip = {"self", "cls"}
    params = [
        p
        for p in signature.parameters.values()
        if p.name not in skip and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    ]
    if len(params) <= 1 and "Args:" not in doc:
        return []  # a one-argument function may say what its argument is in prose
    return [p.name for p in params if f"{p.name}:" not in doc and f"{p.name} (" not in doc]


CASES = sorted(_public_callables())


@pytest.mark.parametrize(("name", "function"), CASES, ids=[name for name, _ in CASES])
def test_public_function_documents_its_arguments(name: str, function: object) -> None:
    missing = _undocumented(function)
    assert not missing, f"{name} does not document: {', '.join(missing)}"
