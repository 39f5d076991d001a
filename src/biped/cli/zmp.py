"""``biped zmp``: the ZMP tracking studies of seed 001, §3.5."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from biped.cli.budget import note_kept, note_long
from biped.cli.options import GROUP_SETTINGS
from biped.cli.tables import (
    CSV_HELP,
    TextTable,
    check_csv_path,
    print_line,
    print_table,
    write_table_csv,
)
from biped.resources import check_memory

if TYPE_CHECKING:
    from biped.gait.zmp_study import ZmpStudy

__all__ = ["compare_command", "study_summary", "study_table", "zmp_app"]

zmp_app = typer.Typer(
    rich_markup_mode=None,
    help="ZMP tracking control: continuous LQ servo against LQ preview servo "
    "(spatial10's thesis, section 3.5).",
    context_settings=GROUP_SETTINGS,
    no_args_is_help=True,
)

_MEASURES = (
    ("corner_error_m", "corner"),
    ("ramp_error_m", "ramp"),
    ("overshoot_m", "overshoot"),
    ("undercut_m", "undercut"),
    ("steady_state_error_m", "steady"),
)


def study_summary(study: ZmpStudy) -> dict[str, object]:
    """The comparison table as plain data (lengths in [m])."""
    p = study.parameters
    return {
        "parameters": asdict(p),
        "rows": [asdict(row) for row in study.rows],
        "k_preview_first_last": [float(study.k_preview[0]), float(study.k_preview[-1])]
        if study.k_preview.size
        else [],
    }


@zmp_app.command("compare")
def compare_command(
    as_json: bool = typer.Option(False, "--json", help="Print the table as JSON."),
    out: Path | None = typer.Option(
        None, "--out", help="Folder (new or empty) for PNG plots like Figs. 3.8-3.13 and 3.32."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty --out whole."),
    csv: Path | None = typer.Option(None, "--csv", help=CSV_HELP),
) -> None:
    """Compare the servos of §3.5 on the rectangular reference of Figs. 3.3-3.4."""
    # Imported here, not above, so that ``biped --help`` does not load SciPy and the servos.
    from rich.console import Console

    from biped.gait.zmp_study import run_zmp_study
    from biped.jobs.budget import zmp_study_estimate
    from biped.report.files import run_folder

    estimate = zmp_study_estimate(plots=out is not None)
    check_memory(
        "biped zmp compare",
        "",
        estimate.memory_bytes,
        lambda limit: "the study has a fixed size: free memory first",
    )
    note_long(estimate)
    check_csv_path(csv)
    written: list[Path] = []
    with run_folder(out, overwrite, note_kept) as run:
        study = run_zmp_study()
        if run is not None:
            from biped.report.zmp_plots import save_study_plots

            written = run.final(save_study_plots(study, run.path))
    table = study_table(study)
    if csv is not None:
        write_table_csv(table, csv)
    if as_json:
        summary = study_summary(study)
        summary["plots"] = [str(path) for path in written]
        print(json.dumps(summary, indent=2))
        return
    console = Console()
    print_table(table, console)
    if written:
        print_line(console, f"wrote {len(written)} plots to {out}")
    if csv is not None:
        print_line(console, f"wrote {csv}")


def study_table(study: ZmpStudy) -> TextTable:
    """The comparison table: each controller setting's errors along x and y in [mm].

    Args:
        study: The study.
    """
    headers = ["controller", "setting"]
    for _, label in _MEASURES:
        headers += [f"{label} x [mm]", f"{label} y [mm]"]
    rows = []
    for row in study.rows:
        values: list[str | float] = [row.controller, row.setting]
        for key, _ in _MEASURES:
            values += [1e3 * getattr(row.x, key), 1e3 * getattr(row.y, key)]
        rows.append(tuple(values))
    formats = ("", "", *(".4f",) * (len(headers) - 2))
    return TextTable("ZMP tracking, seed 001 §3.5", tuple(headers), tuple(rows), formats, keys=2)
