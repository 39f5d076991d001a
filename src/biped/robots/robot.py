"""The interface every robot gives the rest of ``biped``: what it is, its model, its kinematics.

A robot is one package under ``biped.robots`` (or in another distribution, registered
through the entry-point group ``biped.robots``; :mod:`biped.robots.registry`) whose
``robot`` module defines ``ROBOT``, an instance of a :class:`Robot` subclass. Code outside a
robot's package asks the registry for it and talks to it through this interface only.

The contract tests (``tests/robots/test_contract.py``) run on every registered robot: the
forward and inverse kinematics are each other's inverse, the MuJoCo model's joint angles are
the robot's own (the same angles put the ankles at the same places), every name of
:class:`ModelNames` exists in the compiled model, the model's joint ranges are the robot's,
and parameter overrides are recorded with their origin or refused with the key named.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError
from biped.params import ParameterSet

if TYPE_CHECKING:
    import mujoco

    from biped.report.reproduce import Reproduction
    from biped.robots.experiment import WalkExperiment
    from biped.robots.hardware import HardwareStack

__all__ = ["ModelNames", "Robot", "RobotModel"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ModelNames:
    """The names in a robot's MuJoCo model that a run needs, in one place.

    Attributes:
        trunk: The trunk (pelvis) body.
        base_joints: Joints between the world and the trunk (a free joint, the planar
            joints of a planar robot, a track's slide); empty when the trunk is welded.
        legs: Each leg's joints from hip to ankle, right leg first.
        feet: The foot bodies, right first.
        soles: The sole geoms, right first.
        actuators: The leg joints' actuators, in the robot's joint order.
        sites: Sites a run reads (spatial10: one at each ankle), right first; may be empty.
    """

    trunk: str
    base_joints: tuple[str, ...]
    legs: tuple[tuple[str, ...], tuple[str, ...]]
    feet: tuple[str, str]
    soles: tuple[str, str]
    actuators: tuple[str, ...]
    sites: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for field_name in ("feet", "soles", "legs"):
            if len(getattr(self, field_name)) != 2:
                raise ValidationError(field_name, getattr(self, field_name), "right, then left")
        for side, leg in zip(("right", "left"), self.legs, strict=True):
            if len(leg) < 2:
                raise ValidationError(f"legs ({side})", leg, "at least a hip and an ankle joint")

    @property
    def leg_joints(self) -> tuple[str, ...]:
        """Every leg joint, right leg hip to ankle, then the left."""
        return self.legs[0] + self.legs[1]


@dataclass(frozen=True)
class RobotModel:
    """A robot's MuJoCo model: its MJCF text, the spec parsed from it, the names a run needs.

    The builders write MJCF text (numbers to 10 significant digits), which is what a run
    compiles and what ``biped model`` writes. ``MjSpec.to_xml`` would round every number to 6
    significant digits (MuJoCo 4.0), so the text, not the spec, is the model's exact form;
    the spec is there to edit (a terrain or a push is one more part of it).

    Attributes:
        xml: The MJCF text a run compiles.
        names: The names a run needs.
        variant: Which of the robot's models (``"free"``, ``"hung"``, ``"stand"``).
    """

    xml: str
    names: ModelNames
    variant: str

    @property
    def spec(self) -> mujoco.MjSpec:
        """A fresh spec parsed from :attr:`xml`, to edit."""
        import mujoco

        return mujoco.MjSpec.from_string(self.xml)

    def compile(self) -> mujoco.MjModel:
        """The compiled model, as a run compiles it."""
        import mujoco

        return mujoco.MjModel.from_xml_string(self.xml)


class Robot(ABC):
    """A biped: its name, joints, parameters, model builder, kinematics and experiments.

    Class attributes name what the robot is; the methods give its parts. Parameter objects
    are the robot's own frozen dataclasses; callers pass them back unchanged.

    Attributes:
        name: The name users give (``--robot NAME``).
        title: What it is, in a few words.
        source: Where its design comes from (a thesis, a model file).
        parameter_file: Its parameter file in ``biped/robots/data`` (units and sources), or
            the robot file of a model-file robot.
        ik_tolerance_rad: How closely ``joint_angles(task_pose(q))`` gives back ``q`` in
            [rad]: 1e-9 for closed forms (they agree to rounding), looser for a numerical IK.
        joints: Joint order of every joint array of this robot.
        planar: Whether it walks in the sagittal plane only.
        model_variants: The models :meth:`model` builds, the default first.
        experiments: What ``biped`` can do with it (``walk``, ``walk --hung``, ``gait``,
            ``emulate``, ``run``).
        cli_module: The module of the robot's own ``biped`` commands, None when it has none.
            It belongs to the CLI layer (it may import ``biped.cli``) and defines
            ``COMMANDS``, a dict from a command's path to the Typer command:
            ``("gait", name)`` for ``biped gait <name>``, ``(command,)`` for a command of its
            own at the top (:mod:`biped.cli.robot_commands`).
    """

    name: ClassVar[str]
    title: ClassVar[str]
    source: ClassVar[str]
    parameter_file: ClassVar[str]
    ik_tolerance_rad: ClassVar[float] = 1e-9
    joints: ClassVar[tuple[str, ...]]
    planar: ClassVar[bool]
    model_variants: ClassVar[tuple[str, ...]]
    experiments: ClassVar[tuple[str, ...]]
    cli_module: ClassVar[str | None] = None

    @property
    def dof(self) -> int:
        """Actuated joints."""
        return len(self.joints)

    def parameters(self, overrides_path: Path | None = None) -> ParameterSet:
        """Every parameter of the robot: its file, with an override file applied.

        This is read once, at the edge (the command line, a notebook), and passed down to
        the model builder, the planners and the experiments.

        Args:
            overrides_path: A TOML file whose entries replace the file's (``--params``);
                any entry, gains and physics included.

        Raises:
            ValidationError: The file cannot be read, or an override names an unknown key,
                a unit of another kind or a value out of range; the message names the key.
        """
        params = ParameterSet.shipped(self.parameter_file)
        return params if overrides_path is None else params.with_file(overrides_path)

    def check_parameters(self, params: ParameterSet) -> None:
        """Refuse a parameter set that is not this robot's.

        Args:
            params: The set to walk with.

        Raises:
            ValidationError: ``params`` comes from another robot's file.
        """
        if params.file != self.parameter_file:
            raise ValidationError(
                "parameters", params.file, f"{self.name}'s own set ({self.parameter_file})"
            )

    @abstractmethod
    def load_params(self, overrides_path: Path | None = None) -> Any:
        """The robot's parameters from its shipped file, with an override file applied.

        Raises:
            ValidationError: An override names an unknown key, or a unit of another kind,
                or a value out of range; the message names the key.
        """

    @abstractmethod
    def joint_limits_rad(self, params: Any) -> tuple[Array, Array]:
        """Lower and upper limits of each joint (robot order) in [rad], as the model has them.

        Args:
            params: The robot's parameters (:meth:`load_params`).
        """

    @abstractmethod
    def sample_joint_angles(self, params: Any, rng: np.random.Generator, n: int) -> Array:
        """Joint vectors inside the limits and in the domain of the inverse kinematics.

        Args:
            params: The robot's parameters.
            rng: Where the randomness comes from.
            n: How many.

        Returns:
            Joint angles in [rad], shape (n, dof), robot order.
        """

    @abstractmethod
    def task_pose(self, params: Any, q_rad: Array) -> Any:
        """Forward kinematics: the task-space pose (trunk, feet) of joint vectors.

        Args:
            params: The robot's parameters.
            q_rad: Joint angles in [rad], shape (n, dof).

        Returns:
            The robot's own pose record, which :meth:`joint_angles` takes back.
        """

    @abstractmethod
    def joint_angles(self, params: Any, pose: Any) -> Array:
        """Inverse kinematics of a pose as :meth:`task_pose` gives it.

        Args:
            params: The robot's parameters.
            pose: The task-space pose over n samples.

        Returns:
            Joint angles in [rad], shape (n, dof).
        """

    @abstractmethod
    def leg_vectors_m(self, params: Any, q_rad: Array) -> Array:
        """From each leg's first joint to its last, in the trunk's axes, in [m].

        The contract tests compare it with the anchors of :attr:`ModelNames.legs`' first and
        last joints in the model at the same angles.

        Args:
            params: The robot's parameters.
            q_rad: Joint angles in [rad], shape (n, dof).

        Returns:
            Shape (n, 2, 3), right leg first.
        """

    @abstractmethod
    def model(self, variant: str | None = None, params: ParameterSet | None = None) -> RobotModel:
        """The robot's MuJoCo model (its MJCF text and the names a run needs).

        Args:
            variant: One of :attr:`model_variants`; the first when None.
            params: The robot's parameter set (:meth:`parameters`); the shipped one when
                None.

        Raises:
            ValidationError: An unknown variant (the message lists the valid ones).
        """

    def walk_experiments(self) -> dict[str, WalkExperiment]:
        """The walks ``biped walk`` runs on this robot, by model variant (none by default)."""
        return {}

    def hardware(self) -> HardwareStack | None:
        """The robot's boards for ``biped emulate`` and ``biped run``; None without any."""
        return None

    def reproduction(self) -> Reproduction | None:
        """What ``biped reproduce`` computes of the robot's source (its rows and errata).

        None by default: a robot without a thesis to reproduce adds no rows.
        """
        return None

    def check_variant(self, variant: str | None) -> str:
        """``variant``, or the default one; an unknown one is refused with the valid ones."""
        if variant is None:
            return self.model_variants[0]
        if variant not in self.model_variants:
            raise ValidationError("variant", variant, f"one of {', '.join(self.model_variants)}")
        return variant

    def describe(self) -> dict[str, object]:
        """What ``biped robots --json`` prints for this robot."""
        return {
            "name": self.name,
            "title": self.title,
            "source": self.source,
            "parameters": self.parameter_file,
            "joints": list(self.joints),
            "dof": self.dof,
            "planar": self.planar,
            "models": list(self.model_variants),
            "experiments": list(self.experiments),
        }
