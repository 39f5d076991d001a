"""Plan a planar6 walk, check FK(IK) on it and plot the knee angles.

Seed 000, chapters 3-4: cubic-spline feet and hip (4.11-4.26), closed-form IK (3.14-3.27),
joint rates from the leg Jacobians. Run: ``python examples/planar6_gait.py [OUT_DIR]``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from biped.robots.planar6 import JOINTS, Planar6Params, forward_kinematics
from biped.robots.planar6.gait import plan_walk, sole_points
from biped.robots.planar6.pattern import Planar6GaitParams


def main(out: Path) -> None:
    robot = Planar6Params.load()
    # Table 4.1's gait, six steps, sampled at 1 kHz.
    walk = plan_walk(robot, Planar6GaitParams.load(steps=6, rate_hz=1000))
    pose = walk.pattern.pose

    # Round trip: the D-H chain (Table 3.1) from the right toe must land on the planned hip
    # and left ankle.
    right_toe, _ = sole_points(robot, pose.right_ankle_xz, pose.right_foot_pitch)
    frames = forward_kinematics(robot, walk.joints.q, pose.right_foot_pitch, right_toe)
    hip_error = np.abs(frames.origin(3)[:, [0, 2]] - pose.hip_xz).max()
    ankle_error = np.abs(frames.origin(8)[:, [0, 2]] - pose.left_ankle_xz).max()
    print(
        f"{walk.joints.t.shape[0]} samples, FK(IK) error: hip {hip_error:.1e} m, "
        f"left ankle {ankle_error:.1e} m"
    )
    if max(hip_error, ankle_error) > 1e-9:
        raise SystemExit("FK(IK) round trip failed")

    speeds = np.degrees(np.abs(walk.joints.dq).max(axis=0))
    for name, speed in zip(JOINTS, speeds, strict=True):
        print(f"  {name:8s} max speed {speed:6.1f} deg/s")

    figure, axes = plt.subplots(figsize=(7, 3.5))
    for joint in ("r_knee", "l_knee"):
        axes.plot(walk.joints.t, np.degrees(walk.joints.q[:, JOINTS.index(joint)]), label=joint)
    axes.set_xlabel("t [s]")
    axes.set_ylabel("angle [deg]")
    axes.legend()
    out.mkdir(parents=True, exist_ok=True)
    figure.savefig(out / "planar6_knees.png")
    print(f"wrote {out / 'planar6_knees.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/examples"))
