"""What the ``biped gait`` commands share: overrides, options given, data files, summary.

Each ``biped gait <robot>`` command reads an optional ``--params`` file, keeps the options
given on the command line, checks that the walk fits in memory before planning it, writes
``joints.csv``, its own tables (streamed, every ``--decimate``-th sample) and
``summary.json`` to ``--out``, and prints the summary as JSON or as a table; the robot's
module says what goes in the tables and the plots.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from biped.cli.budget import check_decimate, note_long
from biped.params import load_toml
from biped.resources import check_size

if TYPE_CHECKING:
    from biped.cli.tables import TextTable
    from biped.gait.trajectory import JointTrajectory

__all__ = [
    "CsvTable",
    "check_plan_size",
    "given_options",
    "load_overrides",
    "show_summary",
    "write_plan_data",
]

CsvTable = tuple[str, Sequence[str], Sequence[NDArray[np.float64]]]
"""A table of the plan folder: file name, column names, columns (arrays (n,) or (n, k)
whose widths add up to len(header))."""


def load_overrides(params: Path | None) -> tuple[dict[str, Any] | None, str]:
    """The tables of a ``--params`` file and where they come from, for error messages.

    Args:
        params: The TOML file named by ``--params``, or None.

    Returns:
        (the raw TOML tables, None without a file; their origin).
    """
    overrides = load_toml(params) if params is not None else None
    origin = f"override file {params.name}" if params is not None else "override"
    return overrides, origin


def check_plan_size(
    gait: Any,
    written: bool,
    plots: bool,
    gif: bool,
    decimate: int,
    hint: str,
    preview_option: str = "",
) -> None:
    """Refuse, before any work, a ``biped gait`` run that would not fit in memory.

    A preview horizon too long on its own is named first (by ``preview_option``, or the
    parameter-file entry that set it), then the number of steps.

    Args:
        gait: The gait to plan (a robot's gait parameters, with ``steps``).
        written: ``--out`` was given (the CSV files are written).
        plots: The plots are written.
        gif: The animation is written.
        decimate: Every ``decimate``-th sample goes to the CSV files.
        hint: What else shrinks the plan (e.g. "lower --rate").
        preview_option: The option that set the preview horizon (``--preview``); empty when
            it was not given (the gait's parameter-file entry is named).
    """
    from biped.jobs.budget import check_preview, gait_estimate

    check_decimate(decimate)
    check_preview(
        gait,
        lambda planned: gait_estimate(planned, written, plots, gif, decimate),
        preview_option,
    )
    note_long(
        check_size(
            "--steps",
            gait.steps,
            lambda k: gait_estimate(gait.with_options(steps=k), written, plots, gif, decimate),
            2,
            "steps",
            hint,
        )
    )


def given_options(**options: Any) -> dict[str, Any]:
    """The options given on the command line: those that are not None.

    Args:
        options: Field values, None where the option was left out.
    """
    return {key: value for key, value in options.items() if value is not None}


def write_plan_data(
    folder: Path,
    joints: JointTrajectory,
    tables: Sequence[CsvTable],
    summary: object,
    decimate: int = 1,
) -> list[Path]:
    """Write ``joints.csv``, the robot's tables and ``summary.json`` to the plan folder.

    ``joints.csv`` holds ``t``, then ``q_<joint>`` [rad] and ``dq_<joint>`` [rad/s] for every
    joint. Each table is streamed to disk in chunks (no table is held whole in memory).

    Args:
        folder: The folder named by ``--out`` (created if missing).
        joints: The planned joint trajectories.
        tables: The robot's own tables, written in this order after ``joints.csv``.
        summary: JSON-ready summary of the plan (of every sample, whatever ``decimate``).
        decimate: Write every ``decimate``-th sample to the CSV files (1: all).

    Returns:
        The paths written, in order.

    Raises:
        ValidationError: ``folder`` exists and is not a folder.
    """
    from biped.report.files import output_folder, write_csv_columns, write_json

    output_folder(folder)
    header = ["t"] + [f"q_{j}" for j in joints.joints] + [f"dq_{j}" for j in joints.joints]
    every = [("joints.csv", header, (joints.t, joints.q, joints.dq)), *tables]
    written = [
        write_csv_columns(folder / name, names, columns, decimate) for name, names, columns in every
    ]
    written.append(write_json(folder / "summary.json", summary))
    return written


def show_summary(
    summary: dict[str, object],
    written: Sequence[Path],
    as_json: bool,
    describe: Callable[[], tuple[TextTable, str]],
    csv: Path | None = None,
) -> None:
    """Print the summary of a plan: as JSON with the files written, or as a table.

    Args:
        summary: JSON-ready summary of the plan (``files`` is added to it for JSON).
        written: Files written to the plan folder, empty when none.
        as_json: Print JSON instead of the table.
        describe: Builds the per-joint table and the line of totals printed below it.
        csv: Also write the per-joint table to this CSV file (``--csv``).
    """
    from biped.cli.tables import print_line, print_table, write_table_csv

    table, totals = describe()
    if csv is not None:
        write_table_csv(table, csv)
    if as_json:
        summary["files"] = [str(path) for path in written]
        if csv is not None:
            summary["csv"] = str(csv)
        print(json.dumps(summary, indent=2))
        return
    from rich.console import Console

    console = Console()
    print_table(table, console)
    print_line(console, totals)
    if written:
        print_line(console, f"wrote {len(written)} files to {written[0].parent}")
    if csv is not None:
        print_line(console, f"wrote {csv}")
