"""``biped motor compare``: the single-joint study of seed 001, section 5.1.5."""

from __future__ import annotations

import json
import math
from dataclasses import replace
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
from biped.resources import check_memory, largest_fitting

if TYPE_CHECKING:
    from biped.actuation.study import StudyConfig, StudyResult

__all__ = ["compare_command", "motor_app", "study_table"]

motor_app = typer.Typer(
    rich_markup_mode=None,
    help="DC-motor joint control: the single-joint study of spatial10's thesis (section 5.1.5).",
    context_settings=GROUP_SETTINGS,
    no_args_is_help=True,
)


def _fmt(value: float | None, scale: float = 1.0, digits: int = 3) -> str:
    return "unstable" if value is None else f"{value * scale:.{digits}g}"


@motor_app.command("compare")
def compare_command(
    dt_ms: float | None = typer.Option(
        None, "--dt-ms", help="Sampling time of the LQ servo and observer [ms] (assumed 1)."
    ),
    pid_dt_ms: float | None = typer.Option(
        None, "--pid-dt-ms", help="Sampling time of the PID [ms] (0.1; unstable at 1 ms)."
    ),
    q_e: float | None = typer.Option(None, "--q-e", help="LQ weight on e² (assumed 1)."),
    r: float | None = typer.Option(None, "--r", help="LQ weight on ΔV² (assumed 1/24²)."),
    step: float | None = typer.Option(None, "--step", help="Step amplitude [rad] (assumed 1)."),
    out: Path | None = typer.Option(
        None, "--out", help="Folder for the plots (PNG), new or empty."
    ),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty --out whole."),
    as_json: bool = typer.Option(False, "--json", help="Print the figures as JSON."),
    csv: Path | None = typer.Option(None, "--csv", help=CSV_HELP),
) -> None:
    """Compare the LQ servo with observer against the PID, unbounded and bounded to ±24 V."""
    # Imported here, not above, so that ``biped --help`` does not load python-control.
    from biped.actuation.study import StudyConfig, run_study
    from biped.report.files import run_folder

    changes = {
        key: value
        for key, value in (
            ("sample_time_s", None if dt_ms is None else dt_ms * 1e-3),
            ("pid_sample_time_s", None if pid_dt_ms is None else pid_dt_ms * 1e-3),
            ("q_e", q_e),
            ("r", r),
            ("step_rad", step),
        )
        if value is not None
    }
    config = StudyConfig.load(None, **changes)
    _check_budget(config, plots=out is not None)
    check_csv_path(csv)
    written: list[Path] = []
    with run_folder(out, overwrite, note_kept) as run:
        result = run_study(config)
        if run is not None:
            from biped.report.motor_plots import save_study_plots

            written = run.final(save_study_plots(result, run.path))
    table = study_table(result)
    if csv is not None:
        written.append(write_table_csv(table, csv))
    if as_json:
        data = result.as_dict()
        data["files"] = [str(path) for path in written]
        print(json.dumps(data, indent=2))
        return
    _print(result, table, written)


def _check_budget(config: StudyConfig, plots: bool) -> None:
    """Refuse sampling times so short that the runs would not fit in memory; note long runs.

    The finer of the two sampling times sets the size of the study; the refusal names it and
    the shortest value that fits.
    """
    from biped.jobs.budget import motor_study_estimate

    estimate = motor_study_estimate(config, plots)
    pid_finer = config.pid_sample_time_s <= config.sample_time_s
    option = "--pid-dt-ms" if pid_finer else "--dt-ms"
    dt_s = config.pid_sample_time_s if pid_finer else config.sample_time_s

    def what_fits(limit_bytes: float) -> str:
        def memory_of(samples: int) -> float:
            dt = config.duration_s / samples
            coarser = (
                replace(config, pid_sample_time_s=dt)
                if pid_finer
                else replace(config, sample_time_s=dt)
            )
            return motor_study_estimate(coarser, plots).memory_bytes

        samples = max(10, round(config.duration_s / dt_s))
        largest = largest_fitting(memory_of, 10, samples, limit_bytes)
        if largest is None:
            return f"not even {option} {1e3 * config.duration_s / 10:g} (10 samples) fits"
        shortest_ms = 1e3 * config.duration_s / largest
        digits = 2 - math.floor(math.log10(shortest_ms))  # three significant digits, rounded up
        return f"{option} {math.ceil(shortest_ms * 10**digits) / 10**digits:g} or more fits"

    check_memory(option, f"{1e3 * dt_s:g}", estimate.memory_bytes, what_fits)
    note_long(estimate)


def study_table(result: StudyResult) -> TextTable:
    """The step responses of the study's controllers, one row each ("unstable": no figure).

    Args:
        result: The study.
    """
    from biped.actuation.study import CONTROLLERS

    c = result.config
    title = (
        f"single-joint study (Table 5.1 motor): LQ at T = {c.sample_time_s * 1e3:g} ms, "
        f"PID at T = {c.pid_sample_time_s * 1e3:g} ms, step {c.step_rad:g} rad"
    )
    headers = (
        "controller",
        "overshoot [%]",
        "settling 2 % [s]",
        "peak |V| [V]",
        "min V [V]",
        "max V [V]",
    )
    rows = []
    for name in CONTROLLERS:
        m = result.metrics[name]
        rows.append(
            (
                name,
                m.overshoot_pct,
                m.settling_s,
                m.peak_voltage_v,
                m.min_voltage_v,
                m.max_voltage_v,
            )
        )
    formats = ("", ".3g", ".3g", ".4g", ".4g", ".4g")
    return TextTable(title, headers, tuple(rows), formats, missing="unstable")


def _print(result: StudyResult, table: TextTable, written: list[Path]) -> None:
    from rich.console import Console

    console = Console()
    print_table(table, console)
    print_line(
        console,
        f"observer convergence (2 % of the initial error): {_fmt(result.observer_convergence_s)} s",
    )
    for path in written:
        print_line(console, f"wrote {path}")
