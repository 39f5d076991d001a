"""Benchmark: a 20-step planar6 walk at 1 kHz, end to end, against a per-sample Python loop.

Target (issue): splines + IK + velocities for about 20,000 samples in under 20 ms median.
The baseline is the same IK and Jacobian solve written one sample at a time, as a
straightforward port of eqs. (3.14)-(3.27) would do, timed in the same run.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable

import numpy as np

from biped.robots.planar6 import (
    Planar6Params,
    Planar6Pose,
    inverse_kinematics,
    joint_accelerations,
    joint_velocities,
)
from biped.robots.planar6.pattern import Planar6GaitParams, plan_pattern


def _median_s(run: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _loop_ik_and_rates(
    robot: Planar6Params, pose: Planar6Pose, velocity: Planar6Pose
) -> np.ndarray:
    """One sample at a time: law of cosines, atan2, then a 3×3 solve per leg."""
    hip, hip_v = pose.hip_xz, velocity.hip_xz
    right = (pose.right_ankle_xz, pose.right_foot_pitch, velocity.right_ankle_xz)
    left = (pose.left_ankle_xz, pose.left_foot_pitch, velocity.left_ankle_xz)
    legs = (
        (*right, velocity.right_foot_pitch, robot.l2, robot.l1),
        (*left, velocity.left_foot_pitch, robot.l4, robot.l5),
    )
    n = hip.shape[0]
    out = np.empty((n, 12))
    for i in range(n):
        for leg, (ankle, pitch, ankle_v, pitch_v, thigh, shank) in enumerate(legs):
            dx, dz = ankle[i, 0] - hip[i, 0], ankle[i, 1] - hip[i, 1]
            reach = math.hypot(dx, dz)
            knee = math.acos((reach**2 - thigh**2 - shank**2) / (2 * thigh * shank))
            a1 = math.atan2(-dx, -dz) - math.atan2(
                shank * math.sin(knee), thigh + shank * math.cos(knee)
            )
            a2 = a1 + knee
            jac = np.array(
                [
                    [-thigh * math.cos(a1) - shank * math.cos(a2), -shank * math.cos(a2), 0.0],
                    [thigh * math.sin(a1) + shank * math.sin(a2), shank * math.sin(a2), 0.0],
                    [1.0, 1.0, 1.0],
                ]
            )
            rhs = np.array([ankle_v[i, 0] - hip_v[i, 0], ankle_v[i, 1] - hip_v[i, 1], pitch_v[i]])
            rates = np.linalg.solve(jac, rhs)
            out[i, 6 * leg : 6 * leg + 6] = [a1, knee, pitch[i] - a2, *rates]
    return out


def main() -> dict[str, float]:
    """Run the benchmark, print the figures and return them."""
    robot = Planar6Params.load()
    gait = Planar6GaitParams.load(steps=20, rate_hz=1000.0)
    pattern = plan_pattern(robot, gait)

    def end_to_end() -> None:
        planned = plan_pattern(robot, gait)
        q = inverse_kinematics(robot, planned.pose, planned.t)
        dq = joint_velocities(robot, q, planned.velocity)
        joint_accelerations(robot, q, dq, planned.velocity, planned.acceleration)

    def ik_and_rates() -> None:
        q = inverse_kinematics(robot, pattern.pose, pattern.t)
        joint_velocities(robot, q, pattern.velocity)

    samples = pattern.t.size
    ours_total = _median_s(end_to_end, 21)
    ours_ik = _median_s(ik_and_rates, 21)
    loop = _median_s(lambda: _loop_ik_and_rates(robot, pattern.pose, pattern.velocity), 3)
    # The loop computes what ik_and_rates computes; check so the comparison is fair.
    reference = _loop_ik_and_rates(robot, pattern.pose, pattern.velocity)
    q = inverse_kinematics(robot, pattern.pose, pattern.t)
    dq = joint_velocities(robot, q, pattern.velocity)
    np.testing.assert_allclose(reference[:, [1, 6 + 1]], q[:, [1, 4]], atol=1e-12)
    np.testing.assert_allclose(reference[:, [4, 6 + 4]], dq[:, [1, 4]], atol=1e-9)
    figures = {
        "samples": float(samples),
        "end_to_end_ms": 1e3 * ours_total,
        "ik_and_rates_ms": 1e3 * ours_ik,
        "per_sample_loop_ms": 1e3 * loop,
        "speedup_vs_loop": loop / ours_ik,
    }
    print(
        f"planar6 gait, {samples} samples (20 steps at 1 kHz): end to end (splines, IK, "
        f"q̇, q̈) {figures['end_to_end_ms']:.1f} ms median (target < 20 ms); IK + q̇ "
        f"{figures['ik_and_rates_ms']:.2f} ms vs per-sample loop "
        f"{figures['per_sample_loop_ms']:.0f} ms = {figures['speedup_vs_loop']:.0f}x"
    )
    return figures


if __name__ == "__main__":
    main()
