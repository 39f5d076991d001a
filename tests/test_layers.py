"""Imports point one way only: each layer imports from the layers above it, never below.

Order (docs: README "Layout"): robots, control, gait, actuation, sim, hw, report, jobs, cli;
the top-level modules (errors, units, param_file, params, resources) serve every layer.
"""

from __future__ import annotations

import re
from pathlib import Path

import biped

LAYERS = ("robots", "control", "gait", "actuation", "sim", "hw", "report", "jobs", "cli")
_IMPORT = re.compile(r"^\s*(?:from|import)\s+biped\.(\w+)", re.MULTILINE)


def test_no_module_imports_from_a_layer_below_its_own() -> None:
    root = Path(biped.__file__).parent
    rank = {name: i for i, name in enumerate(LAYERS)}
    upward: list[str] = []
    checked = 0
    for path in sorted(root.rglob("*.py")):
        layer = path.relative_to(root).parts[0]
        if layer not in rank:
            continue
        checked += 1
        for target in _IMPORT.findall(path.read_text(encoding="utf-8")):
            if target in rank and rank[target] > rank[layer]:
                upward.append(f"{path.relative_to(root)} imports biped.{target}")
    assert checked > 50  # the walk found the package
    assert not upward, "\n".join(upward)
