"""Imports point one way only, and the generic layers do not reach into a robot's package.

Order (docs/architecture.md): control, gait, actuation, sim, walk, hw, report are generic; above
them ``robots`` (each robot's package uses every generic layer), then jobs and cli. The
top-level modules (errors, units, param_file, params, resources) serve every layer.

A robot's ``cli`` module (``robots/<name>/cli.py``, its own ``biped`` commands) belongs to
the cli layer; nothing else in a robot's package imports ``biped.cli``.

No two modules import each other, directly or around a circle (late imports inside functions
and imports for type checking count too).

A generic module that still imports a robot's package is a debt of the plug-in refactor:
each is listed in :data:`DEBTS` and may only go away; a new one fails the test. The jobs and
the CLI reach every robot through the registry and import no robot's package.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path
from types import ModuleType

import biped

LAYERS = ("control", "gait", "actuation", "sim", "walk", "hw", "report", "robots", "jobs", "cli")
_IMPORT = re.compile(
    r"^\s*(?:from|import)\s+biped\.(\w+)(?:\.(\w+))?(?:\s+import\s+\(?([\w, ]+))?", re.MULTILINE
)
ROOT = Path(biped.__file__).parent
_ROBOT_CLI = re.compile(r"robots/\w+/cli\.py")
# Generic modules that import a robot's package: the dispatch the registry is to replace.
DEBTS: dict[str, set[str]] = {}


def _imports() -> list[tuple[str, str, str | None]]:
    """(module path, imported layer, imported sub-module) of every biped import."""
    found = []
    for path in sorted(ROOT.rglob("*.py")):
        name = path.relative_to(ROOT).as_posix()
        for layer, sub, names in _IMPORT.findall(path.read_text(encoding="utf-8")):
            if sub:
                found.append((name, layer, sub))
            else:  # "from biped.robots import planar6, spatial10": each name imported
                subs = [n.split(" as ")[0].strip() for n in names.split(",") if n.strip()]
                found.extend((name, layer, s) for s in subs or [None])
    return found


def _layer(name: str) -> str:
    """The layer of a module path: its top folder, except a robot's cli module (cli)."""
    if _ROBOT_CLI.fullmatch(name):
        return "cli"
    return name.split("/")[0]


def _robot_packages() -> set[str]:
    return {p.name for p in (ROOT / "robots").iterdir() if (p / "__init__.py").is_file()}


def test_no_module_imports_from_a_layer_above_its_own() -> None:
    rank = {name: i for i, name in enumerate(LAYERS)}
    upward: list[str] = []
    checked = set()
    for name, target, sub in _imports():
        layer = _layer(name)
        if layer not in rank:
            continue
        checked.add(name)
        if target in rank and rank[target] > rank[layer]:
            if target == "robots" and sub in DEBTS.get(name, set()):
                continue
            upward.append(f"{name} imports biped.{target}.{sub}")
    assert len(checked) > 50  # the walk found the package
    assert not upward, "\n".join(upward)


def test_the_recorded_debts_are_all_still_there() -> None:
    # A debt paid is struck from DEBTS, so the list only shrinks.
    still = {(name, sub) for name, target, sub in _imports() if target == "robots"}
    stale = [f"{m}: {s}" for m, subs in DEBTS.items() for s in subs if (m, s) not in still]
    assert not stale, "paid, strike from DEBTS: " + ", ".join(stale)


def test_a_robot_package_does_not_import_another_robot() -> None:
    robots = _robot_packages()
    assert {"planar6", "spatial10"} <= robots
    crossing = [
        f"{name} imports biped.robots.{sub}"
        for name, target, sub in _imports()
        if name.startswith("robots/")
        and name.split("/")[1] in robots
        and target == "robots"
        and sub in robots
        and sub != name.split("/")[1]
    ]
    assert not crossing, "\n".join(crossing)


def test_only_a_robots_cli_module_is_in_the_cli_layer() -> None:
    assert _layer("robots/planar6/cli.py") == "cli"
    assert _layer("robots/planar6/gait.py") == "robots"
    assert _layer("robots/cli.py") == "robots"
    into_cli = [
        f"{name} imports biped.cli.{sub}"
        for name, target, sub in _imports()
        if name.startswith("robots/") and target == "cli" and _layer(name) != "cli"
    ]
    assert not into_cli, "\n".join(into_cli)


def test_jobs_and_cli_import_no_robot_package() -> None:
    # They ask the registry (biped.robots.registry, robot, experiment) for a robot.
    robots = _robot_packages()
    named = [
        f"{name} imports biped.robots.{sub}"
        for name, target, sub in _imports()
        if _layer(name) in ("jobs", "cli")
        and not _ROBOT_CLI.fullmatch(name)
        and target == "robots"
        and sub in robots
        and sub not in DEBTS.get(name, set())
    ]
    assert not named, "\n".join(named)


def _measures() -> ModuleType:
    """``tools/engine_measures.py``, which draws the import graph and finds its circles."""
    path = Path(__file__).resolve().parent.parent / "tools" / "engine_measures.py"
    spec = importlib.util.spec_from_file_location("engine_measures", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_circle_finder_finds_a_circle_and_nothing_else() -> None:
    measures = _measures()
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}, "f": set()}
    assert measures.circles(graph) == [["a", "b", "c"]]
    assert measures.circles({"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"c"}}) == [
        ["a", "b"],
        ["c", "d"],
    ]


def test_no_import_circle() -> None:
    # Every import counts, late ones inside functions and those for type checking too: a
    # circle through one is still a circle of the design.
    measures = _measures()
    graph = measures.import_graph(ROOT)
    assert len(graph) > 150 and "biped.robots.registry" in graph["biped.jobs.walk"]
    found = measures.circles(graph)
    assert not found, "modules that import each other:\n" + "\n".join(", ".join(c) for c in found)
