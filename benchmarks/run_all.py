"""Run every ``benchmarks/bench_*.py`` (each has a ``main()``) and print its figures."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path


def main() -> int:
    """Import and run each benchmark module in turn."""
    folder = Path(__file__).resolve().parent
    for path in sorted(folder.glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        if spec is None or spec.loader is None:
            continue
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        print(f"== {path.stem}")
        module.main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
