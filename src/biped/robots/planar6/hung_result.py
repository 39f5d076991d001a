"""One hung planar6 run's result, and the layout of the thesis' Tables 6.1-6.2.

The run itself is :func:`biped.robots.planar6.hung.run_hung`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from biped.robots.planar6 import JOINTS
from biped.robots.theses import printed

if TYPE_CHECKING:
    import mujoco

__all__ = ["HungResult", "error_table", "thesis_tables_deg"]

Array = NDArray[np.float64]

_THESIS_TABLE = {"pd_I": "6_1", "pd_II": "6_1", "pid_I": "6_2", "pid_II": "6_2"}


@cache
def thesis_tables_deg() -> dict[str, dict[str, tuple[float, float]]]:
    """Maximum steady-state errors (right, left) in [deg] of seed 000, Tables 6.1 and 6.2.

    Read from the theses' data file (``theses.toml``, sections ``s000_table_6_1`` and
    ``s000_table_6_2``), the one place the printed values are kept; keyed by gain set, then
    joint (``ankle``, ``knee``, ``hip``).
    """
    return {
        controller: {
            joint: (
                printed(f"s000_table_{table}", f"{controller}_{joint}_right"),
                printed(f"s000_table_{table}", f"{controller}_{joint}_left"),
            )
            for joint in ("ankle", "knee", "hip")
        }
        for controller, table in _THESIS_TABLE.items()
    }


@dataclass(frozen=True)
class HungResult:
    """One hung run: the log and its figures of merit.

    Attributes:
        controller: Controller name (:data:`CONTROLLERS`).
        t: Control sample times in [s], shape (n,).
        q_ref: Reference joint angles in [rad], shape (n, 6), order :data:`JOINTS`.
        q: Measured (encoder) joint angles in [rad], shape (n, 6).
        voltage_v: Armature voltage applied in each period in [V], shape (n, 6).
        current_a: Armature current at each sample in [A], shape (n, 6).
        trunk_x_m: Trunk position on the track in [m], shape (n,).
        sole_load_n: Normal force of the floor on the right and left sole in [N], (n, 2).
        bodies_m: World positions of every body (for drawing) in [m], shape (n, nbody, 3).
        steady_window_s: (start, end) of the steady-state window in [s].
        max_steady_error_deg: Largest |error| in the window per joint in [deg], shape (6,).
        max_error_deg: Largest |error| over the whole walk per joint in [deg], shape (6,).
        saturated_pct: Share of the periods each joint was saturated in [%], shape (6,)
            (the rule of :mod:`biped.sim.measures`).
        wall_s: Wall-clock time of the simulation in [s].
        model: The compiled model the run stepped (for drawing); None when not kept.
        mjcf: The MJCF text of the model (for the video); empty when not kept.
        step_starts_s: When each step's swing starts in [s] (the video counts them).
    """

    controller: str
    t: Array
    q_ref: Array
    q: Array
    voltage_v: Array
    current_a: Array
    trunk_x_m: Array
    sole_load_n: Array
    bodies_m: Array
    steady_window_s: tuple[float, float]
    max_steady_error_deg: Array
    max_error_deg: Array
    saturated_pct: Array
    wall_s: float
    model: mujoco.MjModel | None = None
    mjcf: str = ""
    step_starts_s: tuple[float, ...] = ()

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time."""
        return float(self.t[-1] - self.t[0]) / max(self.wall_s, 1e-9)

    def steady_errors_deg(self) -> dict[str, float]:
        """Largest steady-state error per joint in [deg], keyed by joint name."""
        return {j: float(e) for j, e in zip(JOINTS, self.max_steady_error_deg, strict=True)}


def error_table(results: list[HungResult], thesis: bool = True) -> str:
    """Maximum steady-state errors in the layout of seed 000, Tables 6.1-6.2, as Markdown.

    One pair of columns (right leg, left leg) per controller; rows ankle, knee, hip. With
    ``thesis``, the thesis' own numbers follow each of its gain sets in brackets.

    Args:
        results: Runs to tabulate, in column order.
        thesis: Add the thesis' values next to the sets it reports.
    """
    header = "| joint [deg] |" + "".join(
        f" {r.controller} right | {r.controller} left |" for r in results
    )
    rule = "|---|" + "---|---|" * len(results)
    lines = [header, rule]
    tables = thesis_tables_deg()
    for part in ("ankle", "knee", "hip"):
        cells = []
        for r in results:
            errors = r.steady_errors_deg()
            for side, index in (("r", 0), ("l", 1)):
                cell = f"{errors[f'{side}_{part}']:.2f}"
                if thesis and r.controller in tables:
                    cell += f" ({tables[r.controller][part][index]:.2f})"
                cells.append(cell)
        lines.append(f"| {part.capitalize()} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
