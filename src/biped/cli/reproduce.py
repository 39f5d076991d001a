"""``biped reproduce``: every table and figure of both theses beside ours, as one report."""

from __future__ import annotations

import json
from pathlib import Path

import typer

__all__ = ["reproduce_command"]

DEFAULT_OUT = Path("out/reproduce")


def reproduce_command(
    out: Path = typer.Option(
        DEFAULT_OUT,
        "--out",
        help="Report folder: new, empty, or an earlier report (replaced, its cache reused).",
    ),
    only: list[str] = typer.Option(
        [], "--only", help="Compute only this row id or id prefix (repeatable)."
    ),
    fast: bool = typer.Option(False, "--fast", help="Leave the figures out."),
    overwrite: bool = typer.Option(
        False, "--overwrite", help="Replace a non-empty --out that is not an earlier report."
    ),
    as_json: bool = typer.Option(
        False, "--json", help="Print every row as JSON (no progress bar)."
    ),
) -> None:
    """Reproduce the theses' tables and figures: HTML, Markdown and JSON in --out."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from biped.jobs.reproduce import (
        CACHE_FOLDER,
        REPORT_FILES,
        ReproduceOptions,
        run_reproduce,
        write_reproduce,
    )
    from biped.report.files import run_folder
    from biped.report.reproduce import Status
    from biped.report.reproduce_page import as_json as report_json
    from biped.report.run_cache import RunCache

    earlier = out / REPORT_FILES[2]
    replace = overwrite or earlier.is_file()  # an earlier report is replaced, its cache kept
    options = ReproduceOptions(only=tuple(only), figures=not fast)
    command = "biped reproduce" + (" --fast" if fast else "")
    command += "".join(f" --only {o}" for o in only)
    console = Console(stderr=True)
    with run_folder(out, replace) as run:
        assert run is not None  # --out always names a folder
        cache = RunCache(run.path / CACHE_FOLDER, out / CACHE_FOLDER if out.is_dir() else None)
        with Progress(
            TextColumn("{task.description:<40}"),
            BarColumn(),
            TimeElapsedColumn(),
            console=console,
            transient=True,
            disable=as_json,
        ) as bar:
            task = bar.add_task("reproduce", total=1.0)

            def progress(share: float, row: str) -> None:
                bar.update(task, completed=share, description=row)

            report = run_reproduce(options, cache, progress, command)
        write_reproduce(report, run.path)
    if as_json:
        print(json.dumps(report_json(report), indent=2))
        return
    counts = {s: sum(r.status is s for r in report.rows) for s in Status}
    print(
        f"{len(report.rows)} rows in {report.wall_s:.0f} s ({report.cached_rows} from the cache; "
        f"{report.cold_s:.0f} s from cold): "
        + ", ".join(f"{n} {s.value}" for s, n in counts.items())
    )
    print(f"wrote {out / REPORT_FILES[0]} and {out / REPORT_FILES[1]}")
