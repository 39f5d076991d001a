"""A walk's figures in words a reader understands without the code.

Lengths in [mm], angles in [deg], times in [s]; no key of the JSON summary and no Python
literal (``None``, ``True``) reaches the page. The verdict is said first, in one sentence:
what went well, or what failed and by how much.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from biped.sim.walk_result import WalkResult
from biped.sim.walk_verdict import Check, WalkVerdict

__all__ = [
    "CHECK_HEADER",
    "check_rows",
    "check_words",
    "fall_words",
    "free_walk_rows",
    "length_mm",
    "saturation_words",
    "speed_words",
    "verdict_sentence",
]

# The verdict's status in words.
_STATUS_WORDS = {"ok": "ok", "fell": "fell", "unstable": "unstable", "off_plan": "off its plan"}
# What each check of the verdict measures, in words.
_CHECK_WORDS = {
    "longest_edge_time_s": "longest time the centre of pressure stayed near the edge of the "
    "contact polygon",
    "foot_slip_m": "largest foot slip while planned down",
    "zmp_rms_error_m": "RMS distance of the centre of pressure from the planned ZMP",
    "max_tracking_error_deg": "largest joint tracking error",
    "max_steady_state_error_deg": "largest steady-state joint tracking error",
}


def length_mm(value_m: float | None, digits: int = 1) -> str:
    """A length given in [m] as millimetres (``"12.3 mm"``); ``"-"`` when not measured.

    Args:
        value_m: The length in [m], or None / NaN when not measured.
        digits: Decimals shown.
    """
    if value_m is None or not math.isfinite(value_m):
        return "-"
    return f"{_unsigned_zero(f'{1000.0 * value_m:.{digits}f}')} mm"


def _unsigned_zero(text: str) -> str:
    """``text`` without the sign of a number that rounds to zero (``-0.0`` is ``0.0``)."""
    return text.lstrip("-") if float(text) == 0.0 else text


def speed_words(real_time_factor: float, times: str = "×") -> str:
    """How fast the simulation ran against real time, with its direction.

    Args:
        real_time_factor: Simulated time over wall-clock time.
        times: The multiplication sign (``"x"`` for a terminal that may not show ``×``).
    """
    if not math.isfinite(real_time_factor) or real_time_factor <= 0.0:
        return "-"
    if real_time_factor >= 1.0:
        return f"simulated {real_time_factor:.1f}{times} faster than real time"
    return f"simulated {1.0 / real_time_factor:.1f}{times} slower than real time"


def saturation_words(joints: Sequence[str], percent: Sequence[float]) -> str:
    """Which joint was at its drive's limit most often, or that none was.

    Args:
        joints: The joint names.
        percent: The share of control periods each was saturated in [%].
    """
    shares = np.asarray(percent, dtype=float)
    if shares.size == 0 or not np.any(shares > 0.0):
        return "no joint saturated"
    worst = int(np.argmax(shares))
    return f"{joints[worst]}, {shares[worst]:.1f} % of the control periods at its limit"


def _value_words(name: str, value: float) -> str:
    """A check's figure in the unit its name ends with, lengths in [mm]."""
    if not math.isfinite(value):
        return "not measured"
    if name.endswith("_m"):
        return f"{_unsigned_zero(f'{1000.0 * value:.2f}')} mm"
    if name.endswith("_deg"):
        return f"{_unsigned_zero(f'{value:.2f}')} deg"
    if name.endswith("_s"):
        return f"{_unsigned_zero(f'{value:.2f}')} s"
    return f"{value:.4g}"


def _check_words(check: Check) -> str:
    return _CHECK_WORDS.get(check.name, check.name.replace("_", " "))


def check_words(check: Check) -> str:
    """What a check of the verdict measures, in words (as :func:`free_walk_rows` names it).

    Args:
        check: The check.
    """
    return _check_words(check)


CHECK_HEADER = ("question", "what is measured", "measured", "allowed", "result")
"""The columns of :func:`check_rows`."""


def check_rows(verdict: WalkVerdict) -> list[tuple[str, str, str, str, str]]:
    """One row per figure of the verdict (:data:`CHECK_HEADER`): its question, what it
    measures, its value, its limit and whether it passed.

    Args:
        verdict: The walk's verdict.
    """
    rows = []
    for check in verdict.checks:
        bound = "at least" if check.at_least else "at most"
        rows.append(
            (
                "stable" if check.question == "stable" else "tracked its plan",
                _check_words(check),
                _value_words(check.name, check.value),
                f"{bound} {_value_words(check.name, check.limit)}",
                "pass" if check.passed else "FAIL",
            )
        )
    return rows


def _failed_words(checks: Sequence[Check]) -> str:
    parts = []
    for check in checks:
        side = "less than the" if check.at_least else "more than the"
        parts.append(
            f"{_check_words(check)} {_value_words(check.name, check.value)}, {side} "
            f"{_value_words(check.name, check.limit)} allowed"
        )
    return "; ".join(parts)


def verdict_sentence(verdict: WalkVerdict | None, fall: str = "", missing: str = "") -> str:
    """The verdict in one sentence, bold status first (Markdown).

    Args:
        verdict: The walk's verdict; None where the run has none.
        fall: When and why it fell (``"at t = 1.93 s (trunk tilted) after 1 of 10 steps"``).
        missing: Why there is no verdict, said when ``verdict`` is None.
    """
    if verdict is None:
        return f"**Verdict: none** — {missing or 'this run has no single verdict'}."
    if verdict.fell:
        return f"**Verdict: fell** — it fell {fall}".rstrip() + "."
    parts = ["did not fall"]
    if verdict.stable is not None:
        failed = [c for c in verdict.checks if c.question == "stable" and not c.passed]
        parts.append(f"was not stable: {_failed_words(failed)}" if failed else "stable")
    failed = [c for c in verdict.checks if c.question == "tracked" and not c.passed]
    parts.append(
        f"did not track its plan: {_failed_words(failed)}" if failed else "tracked its plan"
    )
    status = _STATUS_WORDS.get(verdict.status, verdict.status)
    return f"**Verdict: {status}** — " + ", ".join(parts) + "."


def fall_words(result: WalkResult[Any]) -> str:
    """When and why a free walk fell, for the verdict's sentence; "" when it did not.

    Args:
        result: The walk.
    """
    if not result.fell:
        return ""
    when = f"at t = {result.fall_time_s:.2f} s " if result.fall_time_s is not None else ""
    at_fall = result.step_at_fall()
    during = f", in step {at_fall[0]}, which moves the {at_fall[1]} foot" if at_fall else ""
    return (
        f"{when}({result.fall_reason}) after {result.steps_completed} of "
        f"{result.steps_planned} steps{during}"
    )


def free_walk_rows(result: WalkResult[Any], joints: Sequence[str]) -> list[tuple[str, str]]:
    """The figures every free walk reports, in words and units.

    Args:
        result: The walk.
        joints: Its joint names, in the order of its logged columns.
    """
    fell = (
        f"yes, at {result.fall_time_s:.2f} s ({result.fall_reason})"
        if result.fell and result.fall_time_s is not None
        else ("yes" if result.fell else "no")
    )
    at_fall = result.step_at_fall()
    if at_fall:
        fell += f", in step {at_fall[0]}, which moves the {at_fall[1]} foot"
    settled = result.t >= 0.1
    error = result.zmp_error_m[settled]
    zmp_max = float(np.nanmax(error)) if np.isfinite(error).any() else math.nan
    planned = result.margin_m[settled]
    planned = planned[np.isfinite(planned)]
    return [
        ("fell", fell),
        ("steps completed", f"{result.steps_completed} of {result.steps_planned}"),
        (
            "distance walked (planned)",
            f"{length_mm(result.distance_m, 0)} ({length_mm(result.planned_distance_m, 0)})",
        ),
        ("simulated time", f"{result.sim_time_s:.2f} s"),
        ("speed", speed_words(result.real_time_factor)),
        (_CHECK_WORDS["max_tracking_error_deg"], f"{result.max_tracking_error_deg:.2f} deg"),
        (_CHECK_WORDS["zmp_rms_error_m"], length_mm(result.zmp_rms_error_m, 2)),
        ("largest distance of the centre of pressure from the planned ZMP", length_mm(zmp_max, 2)),
        (
            "least stability margin (centre of pressure inside the actual contact polygon)",
            length_mm(result.min_support_margin_m),
        ),
        (
            "least margin of the centre of pressure inside the planned support",
            length_mm(float(planned.min()) if planned.size else math.nan),
        ),
        (_CHECK_WORDS["foot_slip_m"], length_mm(result.slip_m, 2)),
        ("most saturated joint", saturation_words(joints, result.saturated_pct.tolist())),
    ]
