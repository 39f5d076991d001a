"""spatial10 as a :class:`~biped.robots.robot.Robot`: what the registry and contract tests use."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from biped.params import ParameterSet, load_toml
from biped.robots.robot import Array, Robot, RobotModel
from biped.robots.spatial10.fk import Spatial10Pose, forward_kinematics
from biped.robots.spatial10.ik import inverse_kinematics
from biped.robots.spatial10.params import JOINTS, Spatial10Params

if TYPE_CHECKING:
    from biped.report.reproduce import Reproduction
    from biped.robots.experiment import WalkExperiment
    from biped.robots.hardware import HardwareStack

__all__ = ["ROBOT", "Spatial10Robot"]


def _in_pelvis(pose: Spatial10Pose, vector: Array) -> Array:
    """World vectors (n, 3) in the pelvis' axes."""
    return np.asarray(np.einsum("nji,nj->ni", pose.rotation_world_pelvis, vector), dtype=float)


class Spatial10Robot(Robot):
    """The 10-DOF 3D biped of seed 001: hip roll and pitch, knee, ankle pitch and roll per leg."""

    name = "spatial10"
    title = "10-DOF 3D biped: hip roll/pitch, knee, ankle pitch/roll per leg"
    source = 'seed 001: "Stable Walking Control of Biped Robot" (PhD thesis, 2008)'
    parameter_file = "spatial10.toml"
    joints = JOINTS
    planar = False
    model_variants = ("free", "stand")
    experiments = ("walk", "gait", "emulate", "run")
    cli_module = "biped.robots.spatial10.cli"

    def load_params(self, overrides_path: Path | None = None) -> Spatial10Params:
        if overrides_path is None:
            return Spatial10Params.load()
        return Spatial10Params.load(load_toml(overrides_path), origin=str(overrides_path))

    def joint_limits_rad(self, params: Spatial10Params) -> tuple[Array, Array]:
        return np.array(params.lower_rad), np.array(params.upper_rad)

    def sample_joint_angles(
        self, params: Spatial10Params, rng: np.random.Generator, n: int
    ) -> Array:
        # The IK's domain: trunk upright, feet flat; pelvis 0.85-1 z_cd above the ankles, the
        # feet within ±0.1 m ahead or behind and ±0.05 m beside their hips.
        lower, upper = self.joint_limits_rad(params)
        found: list[Array] = []
        half = 0.5 * params.l3_m
        while sum(len(q) for q in found) < n:
            m = 4 * n
            pelvis = np.column_stack(
                [np.zeros(m), np.zeros(m), rng.uniform(0.85, 1.0, m) * params.z_cd_m]
            )
            feet = []
            for side in (-1.0, 1.0):
                feet.append(
                    np.column_stack(
                        [
                            rng.uniform(-0.1, 0.1, m),
                            side * half + rng.uniform(-0.05, 0.05, m),
                            np.zeros(m),
                        ]
                    )
                )
            q = inverse_kinematics(params, np.arange(m, dtype=float), pelvis, feet[0], feet[1])
            found.append(q[np.all((q >= lower) & (q <= upper), axis=1)])
        return np.concatenate(found)[:n]

    def task_pose(self, params: Spatial10Params, q_rad: Array) -> Spatial10Pose:
        return forward_kinematics(params, q_rad)

    def joint_angles(self, params: Spatial10Params, pose: Spatial10Pose) -> Array:
        t = np.arange(len(pose), dtype=float)
        return inverse_kinematics(params, t, pose.pelvis_m, pose.r_ankle_m, pose.l_ankle_m)

    def leg_vectors_m(self, params: Spatial10Params, q_rad: Array) -> Array:
        pose = forward_kinematics(params, q_rad)
        right = _in_pelvis(pose, pose.r_ankle_m - pose.r_hip_m)
        left = _in_pelvis(pose, pose.l_ankle_m - pose.l_hip_m)
        return np.stack([right, left], axis=1)

    def hardware(self) -> HardwareStack:
        from biped.robots.spatial10.hardware import Spatial10Hardware

        return Spatial10Hardware()

    def reproduction(self) -> Reproduction:
        from biped.report.reproduce import Reproduction
        from biped.robots.spatial10 import reproduce, reproduce_hardware, reproduce_joint
        from biped.robots.spatial10.errata import errata

        rows = (*reproduce.ROWS, *reproduce_joint.ROWS, *reproduce_hardware.ROWS)
        return Reproduction("seed 001", rows, errata)

    def walk_experiments(self) -> dict[str, WalkExperiment]:
        from biped.robots.spatial10.experiments import Spatial10Walk

        return {"free": Spatial10Walk()}

    def model(self, variant: str | None = None, params: ParameterSet | None = None) -> RobotModel:
        from biped.robots.spatial10.model import spatial10_mjcf, spatial10_names

        variant = self.check_variant(variant)
        stand = variant == "stand"
        xml = spatial10_mjcf(params, stand=stand)
        names = spatial10_names(stand)
        return RobotModel(xml, names, variant)


ROBOT = Spatial10Robot()
