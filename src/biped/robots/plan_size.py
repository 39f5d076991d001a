"""How big a robot's planned walk and its files are, in the units of the measured costs.

The estimates of :mod:`biped.jobs.budget` put each part of a run on a line measured in
``robots/data/budget.toml`` (a fixed part plus a part per unit). A robot's gait says which of
those lines are its own and how many units each takes (:meth:`PlannedGait.plan_size`), so
the estimates name no robot: the plan (a unit is a sample), the CSV files ``biped gait
--out`` writes (a unit is a value), its plots (a sample) and its animation (a frame).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from biped.errors import ValidationError

__all__ = ["PlanSize", "PlannedGait"]


@dataclass(frozen=True)
class PlanSize:
    """A planned walk's size and the ``budget.toml`` parts that price it.

    Attributes:
        samples: Samples of the plan.
        plan_part: The part of planning it (unit: a sample).
        model_plan_part: The part of planning it against the full mass model (``biped walk``
            with second-stage preview passes); ``plan_part`` where the plan has no such stage.
        csv_values: Values per row of the CSV files ``biped gait --out`` writes, every table
            together (unit of the ``csv`` part: a value).
        plots_part: The part of its plots (unit: a sample).
        gif_part: The part of its animation (unit: a frame).
        gif_frames: Frames of its animation.
        preview_samples: Future reference samples N of the plan's preview servo (0: none),
            priced by the ``preview`` part (a unit is a previewed sample: the servo's gains
            and the window of reference increments grow with N, whatever the walk's length).
            A gait with N > 0 takes ``with_options(n_preview=k)``.
        preview_entry: The parameter-file entry that sets N (``"gait.n_preview"``), named
            when N alone would not fit in memory.
    """

    samples: int
    plan_part: str
    model_plan_part: str
    csv_values: int
    plots_part: str
    gif_part: str
    gif_frames: int
    preview_samples: int = 0
    preview_entry: str = ""

    def __post_init__(self) -> None:
        for name in ("samples", "csv_values", "gif_frames", "preview_samples"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValidationError(name, value, "an integer >= 0")

    def plan_part_for(self, zmp_passes: int) -> str:
        """The part of the plan with ``zmp_passes`` second-stage passes (0: the plain plan).

        Args:
            zmp_passes: Second-stage preview passes against the full mass model.
        """
        return self.model_plan_part if zmp_passes >= 1 else self.plan_part


class PlannedGait(Protocol):
    """A robot's gait parameters, as the estimates see them."""

    def plan_size(self) -> PlanSize:
        """The size of the walk these parameters plan, and the parts that price it."""
        ...

    def with_options(self, **options: Any) -> PlannedGait:
        """A copy with some fields replaced (``steps=k``), validated again.

        Args:
            options: Field values to replace.
        """
        ...
