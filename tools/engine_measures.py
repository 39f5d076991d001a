"""The measures of the one-walk-engine refactor (docs/architecture.md), printed as JSON.

- ``walk_pipelines``: modules of ``src/biped`` that call the episode loop (``run_episode``)
  themselves, each one assembling its own walk;
- ``import_circles``: strongly connected sets of modules in the graph of every ``biped``
  import (function-level ones included: a circle through a late import is still a circle of
  the design), with their sizes;
- ``upward_imports``: imports from a lower layer to a higher one, each module in the layer
  of its folder (``tests/test_layers.py`` also lets a robot's ``cli.py`` import ``biped.cli``;
  here that import counts);
- ``string_keyed_reads``: parameter reads by string outside the loader (``params.py``,
  ``param_file.py``): ``["key"].value``, ``.section(...)``, ``.value(...)``;
- ``robot_lines``: lines of each built-in robot package, all and without its hardware stack
  and reproduction, and of the model-file loader;
- ``duplicates``: the first line of ``duplicates src`` when that command is on the PATH.

Run from the repository root: ``python tools/engine_measures.py``.
"""

from __future__ import annotations

import ast
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"
ROOT = SRC / "biped"
LAYERS = ("control", "gait", "actuation", "sim", "walk", "hw", "report", "robots", "jobs", "cli")
# A robot's hardware stack and reproduction: counted apart from the robot's data and walk.
HARDWARE = re.compile(
    r"(hardware|protocol|firmware\w*|c_firmware|emulator|board_link|program|latency|"
    r"reproduce\w*|thesis_figures|errata)\.py$|firmware_c/"
)
STRING_READ = re.compile(r"""\[["'][a-z_0-9]+["']\]\.value\b|\.section\(|\.value\(""")


def module_name(path: Path) -> str:
    """The dotted name of a module file under ``src``."""
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Every ``biped`` module and the ``biped`` modules it imports (anywhere in it)."""
    files = {module_name(p): p for p in sorted(root.rglob("*.py"))}

    def resolve(name: str) -> str | None:
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {m: set() for m in files}
    for name, path in files.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    targets.append(sub if sub in files else node.module)
            for target in targets:
                found = resolve(target) if target.startswith("biped") else None
                if found is not None and found != name:
                    graph[name].add(found)
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected sets of more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                part: list[str] = []
                while True:
                    top = stack.pop()
                    on_stack.discard(top)
                    part.append(top)
                    if top == node:
                        break
                if len(part) > 1:
                    found.append(sorted(part))
    return sorted(found)


def _layer(module: str) -> str | None:
    # By folder: a robot's cli module is in robots/, so its import of biped.cli runs up.
    parts = module.split(".")
    return parts[1] if len(parts) >= 3 and parts[1] in LAYERS else None


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """``a imports b`` for each import from a layer to one above it."""
    rank = {name: i for i, name in enumerate(LAYERS)}
    upward = []
    for name, targets in graph.items():
        layer = _layer(name)
        for target in sorted(targets):
            other = target.split(".")[1] if target.count(".") else None
            if layer in rank and other in rank and rank[other] > rank[layer]:
                upward.append(f"{name} imports {target}")
    return upward


def measures() -> dict[str, object]:
    """Every measure of the module notes."""
    graph = import_graph()
    pipelines = sorted(
        module_name(p)
        for p in ROOT.rglob("*.py")
        if p.name != "episode.py" and "run_episode(" in p.read_text(encoding="utf-8")
    )
    reads: dict[str, int] = {}
    for path in sorted(ROOT.rglob("*.py")):
        if path.name in ("params.py", "param_file.py") and path.parent == ROOT:
            continue
        count = len(STRING_READ.findall(path.read_text(encoding="utf-8")))
        if count:
            reads[path.relative_to(ROOT).as_posix()] = count
    lines: dict[str, dict[str, int]] = {}
    for package in ("planar6", "spatial10", "model_file"):
        folder = ROOT / "robots" / package
        every = {p: len(p.read_text(encoding="utf-8").splitlines()) for p in folder.rglob("*.py")}
        own = sum(n for p, n in every.items() if not HARDWARE.search(p.as_posix()))
        lines[package] = {"all": sum(every.values()), "without_hardware_reproduction": own}
    total = sum(len(p.read_text(encoding="utf-8").splitlines()) for p in ROOT.rglob("*.py"))
    robots = sum(
        len(p.read_text(encoding="utf-8").splitlines()) for p in (ROOT / "robots").rglob("*.py")
    )
    found = circles(graph)
    result: dict[str, object] = {
        "walk_pipelines": len(pipelines),
        "walk_pipeline_modules": pipelines,
        "import_circles": len(found),
        "import_circle_sizes": [len(c) for c in found],
        "upward_imports": upward_imports(graph),
        "string_keyed_reads": sum(reads.values()),
        "string_keyed_read_files": len(reads),
        "robot_lines": lines,
        "robots_share_of_lines": round(robots / total, 3),
    }
    if shutil.which("duplicates"):
        run = subprocess.run(
            ["duplicates", "--seconds", "120"],
            cwd=SRC,
            capture_output=True,
            text=True,
            check=False,
        )
        result["duplicates"] = run.stdout.splitlines()[0] if run.stdout else run.stderr.strip()
    return result


if __name__ == "__main__":
    json.dump(measures(), sys.stdout, indent=1)
    sys.stdout.write("\n")
