"""A robot from a model file, behind the same :class:`~biped.robots.robot.Robot` interface.

Its kinematics are the model's: forward kinematics by ``mujoco.mj_kinematics`` with the trunk
at the origin, inverse kinematics by ``mink`` (damped least squares on the MuJoCo model, the
joint limits as constraints) to each sole's pose relative to the trunk. Its joint angles are
the model's ``qpos``, so the model's convention is the robot's.

Its parameter set holds the walk of the robot file, the sole friction of the model
(``contact.friction``, applied to the soles and the floor when overridden) and the defaults of
``model_file.toml`` (timestep, fall detector, verdict).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from biped.errors import ValidationError
from biped.params import ParameterSet, Quantity
from biped.robots.model_file.description import RobotDescription, load_description
from biped.robots.robot import Array, Robot, RobotModel

if TYPE_CHECKING:
    import mujoco

    from biped.robots.experiment import WalkExperiment
    from biped.robots.model_file.model import BuiltModel

__all__ = ["IK_TOLERANCE", "FileRobot", "SolePoses"]

IK_TOLERANCE = 1e-10
"""Largest sole position [m] and orientation [rad] residual the inverse kinematics accepts."""

_IK_ITERATIONS = 200
_IK_RESTARTS = 4
_DEFAULTS = "model_file.toml"


@dataclass(frozen=True)
class SolePoses:
    """Each sole's pose relative to the trunk, for n samples.

    Attributes:
        position_m: Sole centres in the trunk's frame, shape (n, 2, 3), right first.
        rotation: Sole orientations in the trunk's frame, shape (n, 2, 3, 3).
    """

    position_m: Array
    rotation: Array


class FileRobot(Robot):
    """A biped described by a robot file (:mod:`biped.robots.model_file.description`).

    Args:
        description: The checked robot file.
    """

    model_variants = ("free",)
    experiments = ("model",)
    cli_module = None
    ik_tolerance_rad = 1e-7  # numerical IK: a pose residual of 1e-10 leaves ~1e-9-1e-8 rad

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self.name = description.name  # type: ignore[misc]
        self.title = description.title  # type: ignore[misc]
        self.source = description.source  # type: ignore[misc]
        self.parameter_file = str(description.path)  # type: ignore[misc]
        self.joints = description.joints  # type: ignore[misc]
        self.planar = description.planar  # type: ignore[misc]
        self.experiments = ("model", "walk")  # type: ignore[misc,assignment]
        self._built: dict[float, BuiltModel] = {}
        self._ik: Any = None

    @classmethod
    def from_file(cls, path: str | Path) -> FileRobot:
        """Read a robot file and check its model.

        Args:
            path: The TOML robot file.

        Raises:
            ValidationError: Anything wrong with the file or its model, named by its field.
        """
        robot = cls(load_description(path))
        robot.built()  # every name checked against the model, now
        return robot

    # --- parameters ------------------------------------------------------------------------

    def parameters(self, overrides_path: Path | None = None) -> ParameterSet:
        shipped = ParameterSet.shipped(_DEFAULTS)
        walk = self.description.walk
        where = f"robot file {self.description.path.name}"
        sections = {name: dict(entries) for name, entries in shipped.sections.items()}
        sections["walk"] = {
            "com_height": Quantity(walk.com_height_m, "m", where),
            "step_length": Quantity(walk.step_length_m, "m", where),
            "step_period": Quantity(walk.step_period_s, "s", where),
            "double_support": Quantity(walk.double_support_s, "s", where),
            "foot_lift": Quantity(walk.foot_lift_m, "m", where),
            "zmp_inset": Quantity(walk.zmp_inset_m, "m", where),
        }
        if self.planar:
            sections["walk"]["trunk_pitch"] = Quantity(walk.trunk_pitch_rad, "rad", where)
            if walk.foot_angles_rad is not None:
                toe_off, heel_strike = walk.foot_angles_rad
                sections["walk"]["toe_off_angle"] = Quantity(toe_off, "rad", where)
                sections["walk"]["heel_strike_angle"] = Quantity(heel_strike, "rad", where)
        stabilizer = dict(sections["stabilizer"])
        for key, (value, source) in self.description.stabilizer.items():
            stabilizer[key] = Quantity(
                value, stabilizer[key].unit if key in stabilizer else "1", source
            )
        sections["stabilizer"] = stabilizer
        friction = self._sole_friction()
        sections["contact"] = {
            "friction": Quantity(friction, "1", "model file: the soles' sliding friction")
        }
        frozen = MappingProxyType({k: MappingProxyType(v) for k, v in sections.items()})
        params = ParameterSet(self.parameter_file, frozen)
        return params if overrides_path is None else params.with_file(overrides_path)

    def walk_experiments(self) -> dict[str, WalkExperiment]:
        """The robot's free walk: a 3D robot's by seed 001's method
        (:mod:`biped.robots.model_file.walk3d_experiment`), a planar one's by seed 000's
        (:mod:`biped.robots.model_file.planar_experiment`)."""
        if self.planar:
            from biped.robots.model_file.planar_experiment import PlanarFileWalk

            return {"free": PlanarFileWalk(self)}
        from biped.robots.model_file.walk3d_experiment import FileWalk

        return {"free": FileWalk(self)}

    def load_params(self, overrides_path: Path | None = None) -> ParameterSet:
        return self.parameters(overrides_path)

    # --- model -----------------------------------------------------------------------------

    def built(self, timestep_s: float | None = None) -> BuiltModel:
        """The robot file's model (built once per timestep).

        Args:
            timestep_s: Physics timestep in [s]; the defaults' when None.
        """
        from biped.robots.model_file.model import build_model

        dt = timestep_s if timestep_s is not None else ParameterSet.shipped(_DEFAULTS).timestep_s
        if dt not in self._built:
            self._built[dt] = build_model(self.description, dt)
        return self._built[dt]

    def model(self, variant: str | None = None, params: ParameterSet | None = None) -> RobotModel:
        self.check_variant(variant)
        params = params or self.parameters()
        self.check_parameters(params)
        built = self.built(params.timestep_s)
        spec = built.spec
        if "contact.friction" in params.overridden:
            friction = params.value("contact", "friction")
            for name in (*built.names.soles, _floor(spec)):
                geom = spec.geom(name)
                geom.friction = [friction, geom.friction[1], geom.friction[2]]
        return RobotModel(spec.to_xml(), built.names, "free")

    def _sole_friction(self) -> float:
        built = self.built()
        return float(built.spec.geom(built.names.soles[0]).friction[0])

    # --- kinematics ------------------------------------------------------------------------

    def _kinematic_model(self) -> tuple[mujoco.MjModel, list[int], list[int]]:
        """The model with the trunk fixed at the origin; leg qpos addresses; sole geom ids."""
        if self._ik is None:
            import mujoco

            from biped.robots.model_file.model import compile_spec

            built = self.built()
            spec = built.spec
            trunk = spec.body(built.names.trunk)
            for joint in list(trunk.joints):
                spec.delete(joint)
            trunk.pos = [0.0, 0.0, 0.0]
            trunk.quat = [1.0, 0.0, 0.0, 0.0]
            model = compile_spec(spec, str(self.description.model_path))
            address = [int(model.jnt_qposadr[model.joint(j).id]) for j in self.joints]
            soles = [int(model.geom(s).id) for s in built.names.soles]
            self._ik = (model, address, soles)
            for joint_name, value in self.description.posture_rad.items():
                model.qpos0[model.jnt_qposadr[model.joint(joint_name).id]] = value
            mujoco.mj_setConst(model, mujoco.MjData(model))
        model, address, soles = self._ik
        return model, address, soles

    def joint_limits_rad(self, params: Any) -> tuple[Array, Array]:
        model, _, _ = self._kinematic_model()
        ranges = np.array([model.jnt_range[model.joint(j).id] for j in self.joints])
        for joint, (low, high) in zip(self.joints, ranges, strict=True):
            if not low < high:
                raise ValidationError(f"legs ({joint})", joint, "a joint with a range (limits)")
        return ranges[:, 0].copy(), ranges[:, 1].copy()

    def sample_joint_angles(self, params: Any, rng: np.random.Generator, n: int) -> Array:
        # The IK's domain: the middle half of each range, away from the limits, where a knee
        # bent the other way is out of range (nearer a limit, the descent can end on it).
        lower, upper = self.joint_limits_rad(params)
        span = upper - lower
        return rng.uniform(lower + 0.25 * span, upper - 0.25 * span, size=(n, self.dof))

    def task_pose(self, params: Any, q_rad: Array) -> SolePoses:
        import mujoco

        model, address, soles = self._kinematic_model()
        data = mujoco.MjData(model)
        q = np.atleast_2d(np.asarray(q_rad, dtype=float))
        position = np.empty((len(q), 2, 3))
        rotation = np.empty((len(q), 2, 3, 3))
        for k, angles in enumerate(q):
            data.qpos[:] = model.qpos0
            data.qpos[address] = angles
            mujoco.mj_kinematics(model, data)
            for side, geom in enumerate(soles):
                position[k, side] = data.geom_xpos[geom]
                rotation[k, side] = data.geom_xmat[geom].reshape(3, 3)
        return SolePoses(position, rotation)

    def joint_angles(self, params: Any, pose: SolePoses) -> Array:
        """Inverse kinematics by ``mink``: each sample's angles that put the soles at ``pose``.

        Args:
            params: The robot's parameters (unused: the kinematics are the model's).
            pose: Sole poses relative to the trunk (:meth:`task_pose`).

        Raises:
            ValidationError: A sample whose residual stays above :data:`IK_TOLERANCE` from
                every start; the message gives the sample and the residual.
        """
        import mink

        model, address, _ = self._kinematic_model()
        lower, upper = self.joint_limits_rad(params)
        names = self.description_soles()
        configuration = mink.Configuration(model)
        tasks = [
            mink.FrameTask(name, "geom", position_cost=1.0, orientation_cost=1.0) for name in names
        ]
        limits = [mink.ConfigurationLimit(model)]
        out = np.empty((len(pose.position_m), self.dof))
        middle = np.array(model.qpos0)
        middle[address] = 0.5 * (lower + upper)
        # Starts: the last sample's answer (a walk's samples are near each other), the middle
        # of every range, then a few fixed spreads inside the ranges: a far target can leave
        # one start's descent on a joint limit.
        spreads = np.random.default_rng(0).uniform(0.2, 0.8, size=(_IK_RESTARTS, self.dof))
        previous: Array | None = None
        for k in range(len(pose.position_m)):
            for side, task in enumerate(tasks):
                target = mink.SE3.from_rotation_and_translation(
                    mink.SO3.from_matrix(pose.rotation[k, side]), pose.position_m[k, side]
                )
                task.set_target(target)
            starts = [] if previous is None else [previous]
            starts.append(middle)
            for spread in spreads:
                start = middle.copy()
                start[address] = lower + spread * (upper - lower)
                starts.append(start)
            residual = math.inf
            for start in starts:
                configuration.update(start.copy())
                residual = _descend(configuration, tasks, limits)
                if residual < IK_TOLERANCE:
                    break
            if residual >= IK_TOLERANCE:
                raise ValidationError(
                    f"inverse kinematics (sample {k})",
                    f"{residual:.3g}",
                    f"a sole pose the legs reach (residual below {IK_TOLERANCE:g} m, rad)",
                )
            previous = configuration.q.copy()
            out[k] = configuration.q[address]
        return out

    def description_soles(self) -> tuple[str, str]:
        """The sole geoms, right first."""
        return self.built().names.soles

    def leg_vectors_m(self, params: Any, q_rad: Array) -> Array:
        import mujoco

        model, address, _ = self._kinematic_model()
        data = mujoco.MjData(model)
        legs = [[model.joint(leg[0]).id, model.joint(leg[-1]).id] for leg in self.description.legs]
        q = np.atleast_2d(np.asarray(q_rad, dtype=float))
        out = np.empty((len(q), 2, 3))
        for k, angles in enumerate(q):
            data.qpos[:] = model.qpos0
            data.qpos[address] = angles
            mujoco.mj_kinematics(model, data)
            for side, (first, last) in enumerate(legs):
                out[k, side] = data.xanchor[last] - data.xanchor[first]
        return out


def _descend(configuration: Any, tasks: list[Any], limits: list[Any]) -> float:
    """Damped least-squares steps until every task's error is below the tolerance."""
    import mink

    residual = math.inf
    for _ in range(_IK_ITERATIONS):
        velocity = mink.solve_ik(configuration, tasks, 1.0, "daqp", damping=1e-12, limits=limits)
        configuration.integrate_inplace(velocity, 1.0)
        residual = max(float(np.abs(task.compute_error(configuration)).max()) for task in tasks)
        if residual < IK_TOLERANCE:
            break
    return residual


def _floor(spec: mujoco.MjSpec) -> str:
    import mujoco

    for geom in spec.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_PLANE and geom.name:
            return str(geom.name)
    raise ValidationError("model", "floor", "a named plane geom (the loader adds one)")
