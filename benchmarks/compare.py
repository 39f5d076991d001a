"""Every benchmark on two revisions in one run, side by side: the ratio of each figure.

``python benchmarks/compare.py BASE [--repeat N] [--only NAME,...]`` checks BASE (a commit,
tag or branch) out into a temporary worktree, then runs the benchmarks of BASE against its
own sources and the working tree's against the working tree's, alternating the two N times
(default 2) so that both see the same machine load, and keeps each figure's best run (the
least disturbed: the shortest time, the highest rate). It prints, per figure, base, new and
new / base, and whether that is better or worse; a timing figure that is more than 5 % worse
is marked ``WORSE``. Figures that are not timings (counts, errors) must be equal and are
marked ``changed`` otherwise. ``make bench-compare BASE=...`` runs it.

Each revision runs in a process of its own with ``PYTHONPATH`` at its own ``src``, one BLAS
thread, plots off.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Run inside each revision: import its bench_*.py and print {module: figures} as JSON.
_RUNNER = """
import importlib.util, io, json, sys, contextlib
from pathlib import Path
out = {}
for path in sorted(Path(sys.argv[1]).glob("bench_*.py")):
    if sys.argv[2] and path.stem not in sys.argv[2].split(","):
        continue
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    with contextlib.redirect_stdout(io.StringIO()):
        figures = module.main()
    out[path.stem] = {k: v for k, v in figures.items() if isinstance(v, (int, float))}
    print(path.stem, file=sys.stderr, flush=True)
print(json.dumps(out))
"""
_HIGHER = ("real_time_factor", "speedup", "_rtf", "_x_real")
_LOWER = ("_s", "_ms", "_us", "_bytes", "_mb", "_mib", "_kb")
TOLERANCE = 0.05


def direction(key: str) -> int:
    """+1 when a higher value is better, -1 when lower is, 0 when it must not change."""
    if key.endswith("_per_s"):  # a rate: steps per second
        return 1
    if key.startswith("s_per") or key.endswith(_LOWER) or "_ms_" in key:
        return -1
    if any(part in key for part in _HIGHER):
        return 1
    if "time" in key:
        return -1
    return 0


def _run(tree: Path, only: str) -> dict[str, dict[str, float]]:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), OPENBLAS_NUM_THREADS="1")
    env["MPLBACKEND"] = "Agg"
    done = subprocess.run(
        [sys.executable, "-c", _RUNNER, str(tree / "benchmarks"), only],
        env=env,
        cwd=tree,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        sys.exit(f"benchmarks of {tree} failed:\n{done.stderr[-3000:]}")
    return dict(json.loads(done.stdout.strip().splitlines()[-1]))


def _best(runs: list[dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    best: dict[str, dict[str, float]] = {}
    for run in runs:
        for module, figures in run.items():
            for key, value in figures.items():
                old = best.setdefault(module, {}).get(key)
                sign = direction(key)
                if old is None or (sign > 0 and value > old) or (sign < 0 and value < old):
                    best[module][key] = value
    return best


def main() -> int:
    """Compare the benchmarks of a base revision and of the working tree."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base", help="the revision to compare against (commit, tag, branch)")
    parser.add_argument("--repeat", type=int, default=2, help="runs of each revision (2)")
    parser.add_argument("--only", default="", help="bench module names, comma-separated")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")
    with tempfile.TemporaryDirectory() as tmp:
        base_tree = Path(tmp) / "base"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base_tree), args.base],
            check=True,
            capture_output=True,
        )
        try:
            base_runs, new_runs = [], []
            for _ in range(args.repeat):
                base_runs.append(_run(base_tree, args.only))
                new_runs.append(_run(ROOT, args.only))
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base_tree)],
                check=False,
                capture_output=True,
            )
    base, new = _best(base_runs), _best(new_runs)
    worse = 0
    print(f"{'figure':58} {'base':>12} {'new':>12} {'new/base':>9}")
    for module in sorted(set(base) | set(new)):
        for key in sorted(set(base.get(module, {})) | set(new.get(module, {}))):
            a, b = base.get(module, {}).get(key), new.get(module, {}).get(key)
            name = f"{module}.{key}"[:58]
            if a is None or b is None:
                print(f"{name:58} {a!s:>12} {b!s:>12}  (only in one)")
                continue
            ratio = b / a if a else math.inf if b else 1.0
            sign = direction(key)
            mark = ""
            if sign == 0 and not math.isclose(a, b, rel_tol=1e-9):
                mark = "changed"
            elif sign != 0 and (ratio - 1.0) * sign < -TOLERANCE:
                mark = "WORSE"
                worse += 1
            elif sign != 0 and (ratio - 1.0) * sign > TOLERANCE:
                mark = "better"
            print(f"{name:58} {a:12.5g} {b:12.5g} {ratio:9.3f} {mark}")
    print(f"{worse} timing figure(s) more than {TOLERANCE:.0%} worse than {args.base}")
    return 1 if worse else 0


if __name__ == "__main__":
    sys.exit(main())
