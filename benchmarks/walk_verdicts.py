"""The verdict of each reference walk, with the figures behind it (docs/physics.md's table).

Run: ``python benchmarks/walk_verdicts.py``. Prints one Markdown row per walk: the status,
the figures the verdict checks (longest stretch with the centre of pressure near the edge of
the actual contact polygon, foot slip, ZMP RMS error, largest joint error) and, for
comparison, the smallest margin of the centre of pressure in the actual contact polygon and
in the planned support.
"""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

from biped.errors import InfeasiblePlanError
from biped.jobs.walk import WalkFailedError, WalkOptions, run_walk

WALKS: tuple[tuple[str, WalkOptions], ...] = (
    ("spatial10, Table 4.1, 10 steps", WalkOptions()),
    ("spatial10, brisk, 20 steps", WalkOptions(gait="brisk")),
    ("spatial10, brisk, pd_ff", WalkOptions(gait="brisk", controller="pd_ff")),
    ("spatial10, brisk, pd", WalkOptions(gait="brisk", controller="pd")),
    ("spatial10, brisk, thesis plan", WalkOptions(gait="brisk", zmp_passes=0)),
    ("planar6 free, hip for margin", WalkOptions(robot="planar6")),
    ("planar6 free, thesis hip", WalkOptions(robot="planar6", hip="thesis")),
    ("planar6 hung, pid_II", WalkOptions(robot="planar6", hung=True, controller="pid_II")),
    ("planar6 hung, pd_I", WalkOptions(robot="planar6", hung=True, controller="pd_I")),
)


def _mm(value: object) -> str:
    return f"{1000 * float(value):.1f}" if isinstance(value, float) else "-"  # type: ignore[arg-type]


def main() -> None:
    print(
        "| walk | verdict | edge time [ms] | slip [mm] | ZMP RMS [mm] | joint error [deg] "
        "| min margin, actual / planned support [mm] |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, options in WALKS:
        try:
            outcome = run_walk(options)
        except InfeasiblePlanError as error:
            print(f"| {name} | refused: plan {-1000 * error.margin_m:.0f} mm outside | |||||")
            continue
        except WalkFailedError as error:
            print(f"| {name} | fell at {error.time_s:.2f} s | |||||")
            continue
        verdict = outcome.verdict
        if verdict is None:
            continue
        checks = {c.name: c.value for c in verdict.checks}
        s = outcome.summary
        edge = checks.get("longest_edge_time_s")
        error = checks.get("max_tracking_error_deg", checks.get("max_steady_state_error_deg"))
        print(
            f"| {name} | {verdict.status} | {_mm(edge)} | {_mm(checks.get('foot_slip_m'))} "
            f"| {_mm(checks.get('zmp_rms_error_m'))} | {float(error or 0.0):.2f} "
            f"| {_mm(s.get('min_support_margin_m'))} / "
            f"{_mm(s.get('min_margin_in_planned_support_m'))} |"
        )


if __name__ == "__main__":
    main()
