"""How long ``biped --help`` and every ``biped CMD --help`` take, against a bare start-up.

The baseline is ``python -c "import numpy, typer"``: the least a Typer command line on
numpy starts with. Each help screen (the top level, every command, every command group) runs
as a fresh process of this interpreter, as the ``biped`` entry point runs it, with
``PYTHONPATH`` at the ``biped`` this process imports. Each runs :data:`ROUNDS` times, in
turn with the baseline so that all see the same machine load, and keeps its best (shortest)
wall-clock time: on a loaded machine other jobs only ever add time. It prints each time,
its ratio to the baseline (the target is at most :data:`TARGET_RATIO`) and each process'
peak resident memory.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import typer.main

import biped
from biped.cli.app import app

ROUNDS = 5
"""Runs of each process; each keeps its best."""

TARGET_RATIO = 3.0
"""The most a help screen may take, in baseline start-ups."""

_BASELINE = ("-c", "import numpy, typer")
# What the ``biped`` entry point runs (pyproject.toml [project.scripts]).
_ENTRY = ("-c", "import sys; from biped.cli.app import main; sys.exit(main())")


def _paths(command: Any, path: tuple[str, ...] = ()) -> Iterator[tuple[str, ...]]:
    """The path of ``command`` and of every command and group below it, depth first."""
    yield path
    for name, sub in getattr(command, "commands", {}).items():
        yield from _paths(sub, (*path, name))


def _environment() -> dict[str, str]:
    src = str(Path(biped.__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    return env


# Run in a fresh interpreter, so that neither the time to fork this (large) process nor its
# memory, which a child's peak would count, is measured: read {name: args} as JSON, run each
# in turn ROUNDS times, print {name: [best wall-clock s, peak resident MB]} as JSON.
_MEASURE = """
import json, os, subprocess, sys, tempfile, time
cases, rounds = json.load(sys.stdin), int(sys.argv[1])
best = {name: [float("inf"), 0.0] for name in cases}
for _ in range(rounds):
    for name, args in cases.items():
        with tempfile.TemporaryFile() as errors:
            start = time.perf_counter()
            child = subprocess.Popen(
                [sys.executable, *args], stdout=subprocess.DEVNULL, stderr=errors
            )
            _, status, usage = os.wait4(child.pid, 0)
            elapsed = time.perf_counter() - start
            child.returncode = os.waitstatus_to_exitcode(status)
            if child.returncode != 0:
                errors.seek(0)
                sys.exit(f"{name} exited with {child.returncode}: {errors.read().decode()}")
        best[name][0] = min(best[name][0], elapsed)
        best[name][1] = max(best[name][1], usage.ru_maxrss / 1024)  # kB on Linux
print(json.dumps(best))
"""


def _measure(cases: dict[str, tuple[str, ...]]) -> dict[str, tuple[float, float]]:
    """{name: (best wall-clock [s], peak resident memory [MB])} of each case's process."""
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, str(ROUNDS)],
        input=json.dumps(cases),
        capture_output=True,
        text=True,
        env=_environment(),
        check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(done.stderr.strip())
    return {name: (s, mb) for name, (s, mb) in json.loads(done.stdout).items()}


def main() -> dict[str, float]:
    """Time the baseline and every help screen; print and return the figures."""
    cases = {"baseline": _BASELINE}
    for path in _paths(typer.main.get_command(app)):
        cases[" ".join(("biped", *path, "--help"))] = (*_ENTRY, *path, "--help")
    best = _measure(cases)
    baseline_s, baseline_mb = best.pop("baseline")
    width = max(len(name) for name in best)
    print(
        f"{'baseline: import numpy, typer':{width}s} {1e3 * baseline_s:7.0f} ms"
        f"          {baseline_mb:5.0f} MB"
    )
    figures = {"baseline_ms": 1e3 * baseline_s, "baseline_peak_mb": baseline_mb}
    for name, (elapsed, peak_mb) in best.items():
        ratio = elapsed / baseline_s
        mark = "" if ratio <= TARGET_RATIO else f"  over {TARGET_RATIO:g}x"
        print(f"{name:{width}s} {1e3 * elapsed:7.0f} ms {ratio:5.2f}x  {peak_mb:5.0f} MB{mark}")
        key = "_".join(name.split()[1:-1]) or "biped"
        figures[f"help_{key}_ms"] = 1e3 * elapsed
        figures[f"help_{key}_ms_ratio"] = ratio
        figures[f"help_{key}_peak_mb"] = peak_mb
    worst = max(figures[k] for k in figures if k.endswith("_ms_ratio"))
    figures["help_worst_ms_ratio"] = worst
    print(f"worst ratio {worst:.2f}x (target <= {TARGET_RATIO:g}x)")
    print(json.dumps(figures, indent=2))
    return figures


if __name__ == "__main__":
    main()
