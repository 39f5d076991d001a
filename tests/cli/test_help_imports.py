"""``biped --help`` and every command's ``--help`` load none of the heavy libraries.

The command modules import MuJoCo, SciPy, Matplotlib, Numba, python-control and PyAV inside
the commands, where they are used, so that the help and the registry stay quick; and a help
screen has Typer convert no value, which would load pydantic
(:data:`biped.cli.options.GROUP_SETTINGS`). This checks what a fresh interpreter has in
``sys.modules`` after each help screen, beyond what ``import typer`` loads itself (timings
are ``benchmarks/bench_cli_help.py``'s).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import biped

HEAVY = ("mujoco", "scipy", "matplotlib", "numba", "control", "pydantic", "av")

# In a fresh interpreter: import the app, run each help screen, and print, for the import
# and each screen, the heavy libraries it loaded first.
_PROBE = """
import contextlib, io, json, sys
heavy = tuple(sys.argv[1:])

def loaded():
    return sorted({name.split(".")[0] for name in sys.modules} & set(heavy))

import typer.main
typer_own = set(loaded())  # Typer's own: not the commands' to avoid

from biped.cli.app import app, main

found = {"import biped.cli.app": sorted(set(loaded()) - typer_own)}
before = set(loaded())

def paths(command, path=()):
    yield path
    for name, sub in getattr(command, "commands", {}).items():
        yield from paths(sub, (*path, name))

for path in paths(typer.main.get_command(app)):
    with contextlib.redirect_stdout(io.StringIO()) as text:
        status = main([*path, "--help"])
    new = sorted(set(loaded()) - before)
    before |= set(new)
    found[" ".join(("biped", *path, "--help"))] = [status, new, "Usage:" in text.getvalue()]
print(json.dumps(found))
"""


def test_help_loads_no_heavy_library() -> None:
    env = dict(os.environ)
    src = str(Path(biped.__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, *HEAVY],
        capture_output=True,
        text=True,
        env=env,
        check=True,
        timeout=120,
    )
    found = json.loads(done.stdout)
    assert found.pop("import biped.cli.app") == []
    assert {"biped --help", "biped walk --help", "biped gait spatial10 --help"} <= set(found)
    assert all(status == 0 and usage for status, _, usage in found.values()), found
    loading = {screen: heavy for screen, (_, heavy, _) in found.items() if heavy}
    assert not loading, f"help screens that load heavy libraries: {loading}"
