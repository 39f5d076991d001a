"""A walk's verdict: did the trunk fall, was the walk stable, did it track its plan.

Three questions, each answered by measured figures against thresholds of their own (the
``[verdict]`` section of the robot's parameter file), never inferred from the absence of an
error:

- *fell*: the fall detector of the walk (pelvis too low, trunk tilted, a leg or the trunk on
  the floor) fired;
- *stable*: the centre of pressure stayed inside the **actual** contact polygon (the convex
  hull of the soles' contact points) by at least ``support_margin``, except for stretches no
  longer than ``edge_time`` (the impact of a foot landing puts it on an edge for a sample or
  two; a foot rolling onto its edge keeps it there), and no foot slipped more than
  ``foot_slip`` while the plan had it down. A robot hung from a track has no such question
  (``stable`` is None);
- *tracked the plan*: the centre of pressure kept near the planned ZMP (RMS within
  ``zmp_rms``) and the joints near their plan (largest error within ``joint_error``; for the
  hung planar6, its steady-state error within ``hung_steady_error``).

The verdict's :attr:`WalkVerdict.status` is ``"ok"`` only when the robot did not fall, was
stable and tracked its plan; the command line turns the others into exit statuses of their
own (``docs/physics.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from biped.errors import ValidationError
from biped.params import Section
from biped.sim.walk_result import WalkResult

__all__ = ["Check", "VerdictLimits", "WalkVerdict", "free_walk_verdict", "hung_verdict"]


@dataclass(frozen=True)
class VerdictLimits:
    """Thresholds of the verdict (the robot's ``[verdict]``, in SI).

    Attributes:
        support_margin_m: Stable: how far inside the actual contact polygon the centre of
            pressure must stay in [m].
        edge_time_s: Stable: the longest it may come nearer the edge than that in [s].
        foot_slip_m: Stable: largest slip of a foot while planned down in [m].
        zmp_rms_m: Tracked: largest RMS distance of the centre of pressure from the planned
            ZMP in [m].
        joint_error_rad: Tracked (free walks): largest joint error in [rad].
        hung_steady_error_rad: Tracked (a hung walk): largest steady-state joint error in
            [rad]; None for a robot that has no hung walk.
    """

    support_margin_m: float
    edge_time_s: float
    foot_slip_m: float
    zmp_rms_m: float
    joint_error_rad: float
    hung_steady_error_rad: float | None = None

    @classmethod
    def from_section(cls, section: Section) -> VerdictLimits:
        """Read the ``[verdict]`` section of a robot's parameter file.

        Args:
            section: The parsed section; ``hung_steady_error`` only for a robot with a hung
                walk.
        """
        return cls(
            support_margin_m=section["support_margin"].value,
            edge_time_s=section["edge_time"].value,
            foot_slip_m=section["foot_slip"].value,
            zmp_rms_m=section["zmp_rms"].value,
            joint_error_rad=section["joint_error"].value,
            hung_steady_error_rad=(
                section["hung_steady_error"].value if "hung_steady_error" in section else None
            ),
        )


@dataclass(frozen=True)
class Check:
    """One measured figure against its threshold.

    Attributes:
        name: What is measured, as the summary names it (e.g. ``"foot_slip_m"``).
        question: ``"stable"`` or ``"tracked"``.
        value: The measured figure, in the unit its name ends with.
        limit: The threshold in the same unit.
        at_least: True when the figure must be >= the limit, False when <=.
    """

    name: str
    question: str
    value: float
    limit: float
    at_least: bool

    @property
    def passed(self) -> bool:
        """Whether the figure is on the right side of its limit (NaN never passes)."""
        if not math.isfinite(self.value):
            return False
        return self.value >= self.limit if self.at_least else self.value <= self.limit

    def describe(self) -> str:
        """One phrase, e.g. ``"foot_slip_m 0.031 > 0.02"``."""
        sign = (">=" if self.at_least else "<=") if self.passed else ("<" if self.at_least else ">")
        return f"{self.name} {self.value:.4g} {sign} {self.limit:.4g}"


@dataclass(frozen=True)
class WalkVerdict:
    """Fell, stable, tracked: the three answers and the figures behind them.

    Attributes:
        fell: Whether the trunk fell.
        checks: The measured figures against their thresholds.
        applies_stable: Whether stability is a question for this experiment (not for a robot
            hung from a track).
    """

    fell: bool
    checks: tuple[Check, ...]
    applies_stable: bool = True

    def _answer(self, question: str) -> bool:
        return all(c.passed for c in self.checks if c.question == question)

    @property
    def stable(self) -> bool | None:
        """Whether every stability figure passed (None where the question does not apply)."""
        return self._answer("stable") if self.applies_stable else None

    @property
    def tracked(self) -> bool:
        """Whether every tracking figure passed."""
        return self._answer("tracked")

    @property
    def status(self) -> str:
        """``"ok"``, ``"fell"``, ``"unstable"`` or ``"off_plan"`` (the first that applies)."""
        if self.fell:
            return "fell"
        if self.stable is False:
            return "unstable"
        if not self.tracked:
            return "off_plan"
        return "ok"

    def failed(self) -> list[Check]:
        """The checks that did not pass."""
        return [c for c in self.checks if not c.passed]

    def summary(self) -> dict[str, object]:
        """JSON-ready: the answers, the status, and each figure with its limit."""
        return {
            "status": self.status,
            "fell": self.fell,
            "stable": self.stable,
            "tracked": self.tracked,
            "checks": {
                c.name: {
                    "question": c.question,
                    "value": c.value,
                    "limit": c.limit,
                    "bound": "min" if c.at_least else "max",
                    "passed": c.passed,
                }
                for c in self.checks
            },
        }


def free_walk_verdict(result: WalkResult[Any], limits: VerdictLimits) -> WalkVerdict:
    """The verdict of a free walk (any robot: the one result record) from its log.

    The figures skip the first :data:`biped.sim.walk_result.SETTLE_S` as the summary
    does, and end at a fall.

    Args:
        result: The walk's result.
        limits: The thresholds.
    """
    edge_s = result.longest_edge_time_s(limits.support_margin_m)
    return WalkVerdict(
        fell=result.fell,
        checks=(
            Check("longest_edge_time_s", "stable", edge_s, limits.edge_time_s, False),
            Check("foot_slip_m", "stable", float(result.slip_m), limits.foot_slip_m, False),
            Check("zmp_rms_error_m", "tracked", result.zmp_rms_error_m, limits.zmp_rms_m, False),
            Check(
                "max_tracking_error_deg",
                "tracked",
                result.max_tracking_error_deg,
                math.degrees(limits.joint_error_rad),
                False,
            ),
        ),
    )


def hung_verdict(max_steady_error_deg: float, limits: VerdictLimits) -> WalkVerdict:
    """The verdict of planar6 hung from its track: it cannot fall; did it track its gait.

    Args:
        max_steady_error_deg: Largest steady-state joint error in [deg].
        limits: The thresholds.

    Raises:
        ValidationError: ``limits`` has no ``hung_steady_error``.
    """
    if limits.hung_steady_error_rad is None:
        raise ValidationError("verdict.hung_steady_error", None, "a joint error for a hung walk")
    check = Check(
        "max_steady_state_error_deg",
        "tracked",
        max_steady_error_deg,
        math.degrees(limits.hung_steady_error_rad),
        False,
    )
    return WalkVerdict(fell=False, checks=(check,), applies_stable=False)
