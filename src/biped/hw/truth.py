"""What the joints did, set against what a PC program believed: the emulator's plant log.

A PC program measures its tracking error against the angles its boards report, referenced
on where it believes the robot started. An emulator knows the plant's own angles
(:meth:`biped.hw.emulator.BoardsEmulator.record_plant`, ``biped emulate --log``); this
module reads that log and a run's log (:class:`biped.hw.datalog.RunLog`, ``biped run
--log``) and gives the true tracking error: each tick's reference against the plant's
angle at the tick's wall time (linear between the plant's samples), beside the error the
program saw.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError

__all__ = ["TrueError", "plant_columns", "read_columns", "true_tracking_error"]

Array = NDArray[np.float64]


def plant_columns(joints: Sequence[str]) -> list[str]:
    """The columns of an emulator's plant log: times, then each joint's angle and duty.

    Args:
        joints: The plant's joints, in order.
    """
    return ["unix_s", "t_s", *(f"q_true_{j}" for j in joints), *(f"duty_{j}" for j in joints)]


def read_columns(path: Path, option: str = "--plant-log") -> dict[str, Array]:
    """The numeric columns of a CSV log by name (comment lines and the event column skipped).

    Args:
        path: The file.
        option: The option it came from, for messages.

    Raises:
        ValidationError: The file cannot be read or has no rows.
    """
    try:
        with path.open(newline="") as stream:
            rows = [r for r in csv.reader(stream) if r and not r[0].startswith("#")]
    except OSError as error:
        raise ValidationError(
            option, str(path), f"a log that can be read ({error.strerror})"
        ) from None
    if len(rows) < 2:
        raise ValidationError(option, str(path), "a log with a header and at least one row")
    header = rows[0]
    numeric = [name for name in header if name != "event"]
    width = len(header)
    body = [r[: len(numeric)] for r in rows[1:] if len(r) == width]
    values = np.array(body, dtype=float).reshape(len(body), len(numeric))
    return {name: values[:, i] for i, name in enumerate(numeric)}


@dataclass(frozen=True)
class TrueError:
    """A run's tracking error as the program saw it and as the plant had it.

    Attributes:
        joints: The joints, in order.
        believed_deg: Largest |reference - angle the program measured| of each joint [deg].
        true_deg: Largest |reference - plant's angle| of each joint [deg].
        belief_deg: Median |angle the program measured - plant's angle| of each joint
            [deg]: how far the program's idea of the pose was off (the median, since a
            measurement is a frame or two older than the tick it is set against: a fast
            joint moves that much meanwhile; a wrong start reference shows whole).
    """

    joints: tuple[str, ...]
    believed_deg: Array
    true_deg: Array
    belief_deg: Array

    def summary(self) -> str:
        """One line: the worst joint of each figure."""
        worst = int(np.argmax(self.true_deg))
        return (
            f"true tracking error {float(self.true_deg.max()):.2f} deg ({self.joints[worst]}), "
            f"the program's own {float(self.believed_deg.max()):.2f} deg; its idea of the pose "
            f"was off by {float(self.belief_deg.max()):.2f} deg (median, worst joint)"
        )


def true_tracking_error(run_log: Path, plant_log: Path) -> TrueError:
    """Set a run's log against the plant log of the emulator it drove.

    Args:
        run_log: The run's CSV (``q_ref_J`` and ``q_J`` columns, ``unix_s``).
        plant_log: The emulator's plant log (``q_true_J`` columns, ``unix_s``).

    Raises:
        ValidationError: A log cannot be read, they name different joints, or the plant
            log does not cover the run's ticks (the log of another emulator run?).
    """
    run = read_columns(run_log, "--log")
    plant = read_columns(plant_log)
    joints = tuple(name[len("q_ref_") :] for name in run if name.startswith("q_ref_"))
    missing = [j for j in joints if f"q_true_{j}" not in plant]
    if not joints or missing:
        raise ValidationError(
            "--plant-log", str(plant_log), f"the plant log of the run's joints {list(joints)}"
        )
    when = run["unix_s"]
    if when.size == 0 or when[0] < plant["unix_s"][0] or when[-1] > plant["unix_s"][-1]:
        raise ValidationError(
            "--plant-log",
            str(plant_log),
            "the log of the emulator this run drove, covering the run's ticks",
        )
    q_ref = np.column_stack([run[f"q_ref_{j}"] for j in joints])
    q_pc = np.column_stack([run[f"q_{j}"] for j in joints])
    q_true = np.column_stack(
        [np.interp(when, plant["unix_s"], plant[f"q_true_{j}"]) for j in joints]
    )
    return TrueError(
        joints,
        np.degrees(np.nanmax(np.abs(q_ref - q_pc), axis=0)),
        np.degrees(np.max(np.abs(q_ref - q_true), axis=0)),
        np.degrees(np.nanmedian(np.abs(q_pc - q_true), axis=0)),
    )
