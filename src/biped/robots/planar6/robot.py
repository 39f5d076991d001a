"""planar6 as a :class:`biped.robots.robot.Robot`: what the registry and the contract tests see."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from biped.params import ParameterSet, load_toml
from biped.robots.planar6.kinematics import forward_kinematics, inverse_kinematics
from biped.robots.planar6.params import JOINTS, Planar6Params, Planar6Pose
from biped.robots.robot import Array, Robot, RobotModel

if TYPE_CHECKING:
    from biped.report.reproduce import Reproduction
    from biped.robots.experiment import WalkExperiment
    from biped.robots.hardware import HardwareStack

__all__ = ["ROBOT", "Planar6Robot"]

_XZ = [0, 2]


def _upright(vector: Array, trunk_pitch: Array) -> Array:
    """World vectors (n, 3) turned about y by -trunk_pitch: as seen with the trunk upright."""
    c, s = np.cos(-trunk_pitch), np.sin(-trunk_pitch)
    x, y, z = vector.T
    return np.column_stack([c * x + s * z, y, -s * x + c * z])


class Planar6Robot(Robot):
    """The 6-DOF planar biped of seed 000: three pitch joints per leg, walking in x-z."""

    name = "planar6"
    title = "6-DOF planar biped: hip, knee and ankle pitch per leg"
    source = 'seed 000: "Design and Control of a 6 DOF Biped Robot" (MScEng thesis, 2006)'
    parameter_file = "planar6.toml"
    joints = JOINTS
    planar = True
    model_variants = ("free", "hung")
    experiments = ("walk", "walk --hung", "gait", "emulate", "run", "latency")
    cli_module = "biped.robots.planar6.cli"

    def load_params(self, overrides_path: Path | None = None) -> Planar6Params:
        if overrides_path is None:
            return Planar6Params.load()
        return Planar6Params.load(load_toml(overrides_path), origin=str(overrides_path))

    def joint_limits_rad(self, params: Planar6Params) -> tuple[Array, Array]:
        # The knees' limits are written for knee_sign * q (planar6.toml [limits]).
        signs = np.array([1.0, params.knee_sign, 1.0, 1.0, params.knee_sign, 1.0])
        ends = np.stack([signs * np.array(params.lower), signs * np.array(params.upper)])
        return ends.min(axis=0), ends.max(axis=0)

    def sample_joint_angles(self, params: Planar6Params, rng: np.random.Generator, n: int) -> Array:
        # Hip 0.55-0.62 m above the ankles' band, ankles within ±0.15 m of it: reachable by
        # legs of the thesis' lengths, and the IK decides the angles.
        lower, upper = self.joint_limits_rad(params)
        found: list[Array] = []
        while sum(len(q) for q in found) < n:
            m = 4 * n
            hip = np.column_stack([rng.uniform(-0.05, 0.05, m), rng.uniform(0.55, 0.62, m)])
            pose = Planar6Pose(
                hip,
                rng.uniform(-0.2, 0.2, m),
                np.column_stack([rng.uniform(-0.15, 0.15, m), rng.uniform(0.1, 0.2, m)]),
                rng.uniform(-0.4, 0.4, m),
                np.column_stack([rng.uniform(-0.15, 0.15, m), rng.uniform(0.1, 0.2, m)]),
                rng.uniform(-0.4, 0.4, m),
            )
            q = inverse_kinematics(params, pose)
            found.append(q[np.all((q >= lower) & (q <= upper), axis=1)])
        return np.concatenate(found)[:n]

    def task_pose(self, params: Planar6Params, q_rad: Array) -> Planar6Pose:
        # The right foot flat with its toe at the origin: q fixes the rest.
        frames = forward_kinematics(params, q_rad)
        n = frames.transforms.shape[0]
        return Planar6Pose(
            hip_xz=frames.origin(3)[:, _XZ],
            trunk_pitch=frames.trunk_pitch,
            right_ankle_xz=frames.origin(1)[:, _XZ],
            right_foot_pitch=np.zeros(n),
            left_ankle_xz=frames.origin(8)[:, _XZ],
            left_foot_pitch=frames.left_foot_pitch,
        )

    def joint_angles(self, params: Planar6Params, pose: Planar6Pose) -> Array:
        return inverse_kinematics(params, pose)

    def leg_vectors_m(self, params: Planar6Params, q_rad: Array) -> Array:
        frames = forward_kinematics(params, q_rad)
        pitch = frames.trunk_pitch
        right = _upright(frames.origin(1) - frames.origin(3), pitch)
        left = _upright(frames.origin(8) - frames.origin(6), pitch)
        return np.stack([right, left], axis=1)

    def hardware(self) -> HardwareStack:
        from biped.robots.planar6.hardware import Planar6Hardware

        return Planar6Hardware()

    def reproduction(self) -> Reproduction:
        from biped.report.reproduce import Reproduction
        from biped.robots.planar6 import reproduce, reproduce_ch6
        from biped.robots.planar6.errata import errata

        return Reproduction("seed 000", (*reproduce.ROWS, *reproduce_ch6.ROWS), errata)

    def walk_experiments(self) -> dict[str, WalkExperiment]:
        from biped.robots.planar6.experiments import Planar6FreeWalk, Planar6HungWalk

        return {"free": Planar6FreeWalk(), "hung": Planar6HungWalk()}

    def model(self, variant: str | None = None, params: ParameterSet | None = None) -> RobotModel:
        from biped.robots.planar6.model import planar6_mjcf, planar6_names

        variant = self.check_variant(variant)
        free = variant == "free"
        xml = planar6_mjcf(params, free=free)
        names = planar6_names(free)
        return RobotModel(xml, names, variant)


ROBOT = Planar6Robot()
