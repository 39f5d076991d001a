"""Benchmark: spatial10 IK of all ten joints over 100,000 samples (100 s at 1 kHz).

Target (issue 3): at most 50 ms median for the angles.
Run ``python benchmarks/bench_spatial10_ik.py``.
"""

from __future__ import annotations

import statistics
import timeit

import numpy as np

from biped.gait.swing import SwingProfile, swing_trajectory
from biped.robots.spatial10 import Spatial10Params, inverse_kinematics, joint_velocities

SAMPLES = 100_000
SAMPLE_TIME_S = 1e-3
TARGET_MS = 50.0
REPEATS = 21


def _walk(params: Spatial10Params) -> dict[str, np.ndarray]:
    """A swaying, advancing pelvis over a fixed right ankle; the left ankle swings to and fro."""
    t = np.arange(SAMPLES) * SAMPLE_TIME_S
    w = 2 * np.pi / 2.0
    pelvis = np.column_stack(
        [0.08 * np.sin(0.5 * w * t), -0.05 * (1 + np.sin(w * t)), np.full_like(t, params.z_cd_m)]
    )
    pelvis_v = np.column_stack(
        [0.04 * w * np.cos(0.5 * w * t), -0.05 * w * np.cos(w * t), np.zeros_like(t)]
    )
    phase_s = np.mod(t, 2.0)
    swing = swing_trajectory(
        phase_s, (-0.1, 0.1, 0.0), (0.1, 0.1, 0.0), 0.5, 1.5, SwingProfile.ARC_QUINTIC
    )
    return {
        "t_s": t,
        "pelvis_m": pelvis,
        "r_ankle_m": np.broadcast_to(np.array([0.0, -0.1, 0.0]), (SAMPLES, 3)),
        "l_ankle_m": swing.position_m,
        "pelvis_velocity_m_s": pelvis_v,
        "r_ankle_velocity_m_s": np.zeros((SAMPLES, 3)),
        "l_ankle_velocity_m_s": swing.velocity_m_s,
    }


def main() -> dict[str, float]:
    """Time the IK and print the medians.

    Returns:
        ``samples``, ``ik_median_ms`` (angles only), ``ik_with_rates_median_ms`` (angles and
        rates) and ``target_ms``.
    """
    params = Spatial10Params.load()
    walk = _walk(params)

    def angles() -> None:
        inverse_kinematics(
            params, walk["t_s"], walk["pelvis_m"], walk["r_ankle_m"], walk["l_ankle_m"]
        )

    def angles_and_rates() -> None:
        q = inverse_kinematics(
            params, walk["t_s"], walk["pelvis_m"], walk["r_ankle_m"], walk["l_ankle_m"]
        )
        joint_velocities(
            params,
            walk["t_s"],
            q,
            walk["pelvis_velocity_m_s"],
            walk["r_ankle_velocity_m_s"],
            walk["l_ankle_velocity_m_s"],
        )

    angles()
    angles_and_rates()
    ik_ms = 1e3 * statistics.median(timeit.repeat(angles, number=1, repeat=REPEATS))
    rates_ms = 1e3 * statistics.median(timeit.repeat(angles_and_rates, number=1, repeat=REPEATS))
    verdict = "ok" if ik_ms <= TARGET_MS else "SLOWER THAN TARGET"
    print(
        f"spatial10 IK, {SAMPLES} samples: {ik_ms:.2f} ms median (target {TARGET_MS:.0f} ms, "
        f"{verdict}); with joint rates {rates_ms:.2f} ms"
    )
    return {
        "samples": float(SAMPLES),
        "ik_median_ms": ik_ms,
        "ik_with_rates_median_ms": rates_ms,
        "target_ms": TARGET_MS,
    }


if __name__ == "__main__":
    main()
