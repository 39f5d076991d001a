"""The planar6 walking pattern: seed 000's (sections 4.2-4.4) with Table 4.1's gait.

The pattern itself is any planar biped's (:mod:`biped.gait.planar_pattern`: timeline, foot
and hip splines, start and stop); planar6 adds its gait's parameter file (``[gait]`` of
``planar6.toml``) and the size of its plans. The names of the generic module are re-exported
here: :data:`Planar6Pattern` is :class:`~biped.gait.planar_pattern.PlanarPattern`, planned
on planar6's feet (``Planar6Params`` has ``l_an``, ``l_af``, ``l_ab``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from biped.errors import ValidationError
from biped.gait.planar_pattern import (
    FootKnots,
    FootSpline,
    PlanarGait,
    PlanarPattern,
    evaluate_pose,
    plan_pattern,
)
from biped.params import ParameterSet, Section, in_file_terms
from biped.robots.plan_size import PlanSize
from biped.robots.planar6 import JOINTS
from biped.robots.planar6.frames import frame_count
from biped.robots.planar6.params import shipped_parameters

__all__ = [
    "CSV_VALUES",
    "FootKnots",
    "FootSpline",
    "Planar6GaitParams",
    "Planar6Pattern",
    "evaluate_pose",
    "plan_pattern",
]

CSV_VALUES = 1 + 2 * len(JOINTS) + 17
"""Values per row of the CSV files of ``biped gait planar6 --out``: joints.csv (t, q, dq) and
task_space.csv (t, 8 coordinates and their rates)."""

# Parameter-file key, dataclass field.
_GAIT_KEYS: dict[str, str] = {
    "step_length": "step_length_m",
    "period": "period_s",
    "double_support_ratio": "double_support_ratio",
    "apex_time_ratio": "apex_time_ratio",
    "apex_forward_ratio": "apex_forward_ratio",
    "apex_height": "apex_height_m",
    "hip_height": "hip_height_m",
    "x_sd_ratio": "x_sd_ratio",
    "x_ed_ratio": "x_ed_ratio",
    "toe_off_angle": "toe_off_angle_rad",
    "heel_strike_angle": "heel_strike_angle_rad",
}


@dataclass(frozen=True)
class Planar6GaitParams(PlanarGait):
    """Gait parameters of Table 4.1 (seed 000), validated: the planar pattern's
    (:class:`~biped.gait.planar_pattern.PlanarGait`, every field described there) read from
    planar6's parameter file."""

    @classmethod
    def from_section(cls, gait: Section, **options: Any) -> Planar6GaitParams:
        """Build from a parsed ``[gait]`` section plus keyword options (steps, rate_hz, …)."""
        values: dict[str, Any] = {
            attr: gait[key].value for key, attr in _GAIT_KEYS.items() if key in gait
        }
        sources = {f"gait.{key}": gait[key].source for key in _GAIT_KEYS if key in gait}
        values.update(options)
        return cls(**values, sources=sources)

    @classmethod
    def load(cls, overrides: dict[str, Any] | None = None, **options: Any) -> Planar6GaitParams:
        """Table 4.1's gait from the shipped file, with override tables and options applied.

        Args:
            overrides: Raw TOML tables overriding entries of ``planar6.toml``.
            options: Field values that take precedence (``steps=4``, ``period_s=0.8``, …).

        Raises:
            ValidationError: A value out of range; one that came from ``overrides`` is
                named by its file key (``gait.period``) and quoted as written.
        """
        params = shipped_parameters()
        if overrides:
            params = params.with_overrides(overrides, "override file")
        return cls.from_parameters(params, **options)

    @classmethod
    def from_parameters(cls, params: ParameterSet, **options: Any) -> Planar6GaitParams:
        """The gait of planar6's parameter set (its ``[gait]``), with options applied.

        Args:
            params: planar6's parameters.
            options: Field values that take precedence (``steps=4``, ``period_s=0.8``, …).

        Raises:
            ValidationError: A value out of range; one that an override set is named by its
                file key (``gait.period``) and quoted as written.
        """
        try:
            return cls.from_section(params.section("gait"), **options)
        except ValidationError as error:
            # The checks name a field by its key, some with a note: "x_sd_ratio (/D_s)".
            key = error.field.partition(" (")[0]
            if f"gait.{key}" not in params.overridden or _GAIT_KEYS[key] in options:
                raise
            raise in_file_terms(error, params.sections, {error.field: f"gait.{key}"}) from None

    def plan_size(self) -> PlanSize:
        """The size of this walk for the estimates (:mod:`biped.jobs.budget`).

        Its plan samples at :attr:`rate_hz`; ``biped gait planar6 --out`` writes
        :data:`CSV_VALUES` a row, plots and an animation of at most 300 frames.
        """
        n = self.samples
        return PlanSize(
            samples=n,
            plan_part="planar6_plan",
            model_plan_part="planar6_plan",
            csv_values=CSV_VALUES,
            plots_part="planar6_plots",
            gif_part="planar6_gif",
            gif_frames=frame_count(n, 1.0 / self.rate_hz),
        )


Planar6Pattern = PlanarPattern
"""A planned planar6 walk in task space (:class:`biped.gait.planar_pattern.PlanarPattern`)."""
