"""Benchmark: closed-loop tracking on the joint-level plant, as real-time factors.

- planar6: a 20-step walk (``plan_walk``), 6 joints, the chapter-6 PID (parameters II) on
  duty at 100 Hz, the plant integrated at 1 kHz (10 sub-steps per period) with H-bridges,
  current limit, PWM resolution, encoders, gravity and Coulomb friction; stepped period by
  period through the plant interface.
- spatial10: a 10-step walk of ``biped.robots.spatial10.gait`` sampled at 1 kHz, 10 joints, the
  LQ servo with observer at 1 kHz on Table 5.1's motor, run as one linear system over the
  trajectory (and, for comparison, stepped). If the walk planner is unavailable, a smooth
  synthetic 10-joint trajectory of the same length stands in, and the output says so.

Target (issue): at least 200× real time for each. Wall times exclude planning.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from biped.gait.trajectory import JointTrajectory
from biped.robots.planar6 import Planar6Params
from biped.robots.planar6.gait import plan_walk
from biped.robots.planar6.joint_model import track_planar6
from biped.robots.planar6.pattern import Planar6GaitParams
from biped.robots.spatial10.joint_model import track_spatial10
from biped.sim.closed_loop import TrackingResult


def _best(run: Callable[[], TrackingResult], repeats: int) -> TrackingResult:
    results = [run() for _ in range(repeats)]
    return min(results, key=lambda r: r.wall_s)


def _spatial10_trajectory() -> tuple[JointTrajectory, str]:
    try:
        from biped.robots.spatial10 import Spatial10Params
        from biped.robots.spatial10.gait import Spatial10GaitParams
        from biped.robots.spatial10.gait import plan_walk as plan_spatial10

        walk = plan_spatial10(Spatial10Params.load(), Spatial10GaitParams.load(steps=10, dt_s=1e-3))
        return walk.joints, "spatial10 10-step walk (biped.robots.spatial10.gait)"
    except Exception as error:  # the planner is optional here: fall back to a stand-in
        t = np.arange(0, 20.0, 1e-3)
        phase = np.arange(10)
        q = 0.3 * np.sin(2 * np.pi * 0.5 * t[:, None] + phase) * np.minimum(1.0, t[:, None])
        dq = np.gradient(q, 1e-3, axis=0)
        names = tuple(f"joint{i + 1}" for i in phase)
        trajectory = JointTrajectory(t, q, dq, np.gradient(dq, 1e-3, axis=0), names)
        return trajectory, f"synthetic smooth 10-joint trajectory (no spatial10 walk: {error})"


def main() -> dict[str, float]:
    """Run the benchmark, print the figures and return them."""
    walk = plan_walk(Planar6Params.load(), Planar6GaitParams.load(steps=20, rate_hz=100.0))
    planar6 = _best(lambda: track_planar6(walk.joints, "pid_II"), 3)
    trajectory, label = _spatial10_trajectory()
    linear = _best(lambda: track_spatial10(trajectory, method="linear"), 3)
    start = time.perf_counter()
    stepped = track_spatial10(trajectory, method="stepped")
    stepped_wall = time.perf_counter() - start
    agreement = float(np.abs(linear.q - stepped.q).max())
    figures = {
        "planar6_samples": float(walk.joints.t.size),
        "planar6_sim_s": float(walk.joints.t[-1]),
        "planar6_wall_ms": 1e3 * planar6.wall_s,
        "planar6_real_time_factor": planar6.real_time_factor,
        "planar6_max_error_deg": float(np.degrees(planar6.max_abs_error_rad).max()),
        "spatial10_samples": float(trajectory.t.size),
        "spatial10_wall_ms": 1e3 * linear.wall_s,
        "spatial10_real_time_factor": linear.real_time_factor,
        "spatial10_stepped_real_time_factor": stepped.real_time_factor,
        "spatial10_linear_vs_stepped_rad": agreement,
        "spatial10_max_error_deg": float(np.degrees(linear.max_abs_error_rad).max()),
    }
    print(
        f"planar6 20-step walk, {walk.joints.t.size} periods at 100 Hz, plant at 1 kHz: "
        f"{figures['planar6_wall_ms']:.0f} ms = {figures['planar6_real_time_factor']:.0f}x "
        f"real time (target >= 200x); max error {figures['planar6_max_error_deg']:.1f} deg"
    )
    print(
        f"{label}: {trajectory.t.size} samples at 1 kHz, LQ servo + observer: "
        f"{figures['spatial10_wall_ms']:.1f} ms = {figures['spatial10_real_time_factor']:.0f}x "
        f"real time (target >= 200x); stepped {stepped.real_time_factor:.0f}x "
        f"({stepped_wall:.1f} s); linear vs stepped {agreement:.1e} rad; max error "
        f"{figures['spatial10_max_error_deg']:.2f} deg"
    )
    return figures


if __name__ == "__main__":
    main()
