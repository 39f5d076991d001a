"""The plant interface: what a controller talks to, in simulation or on hardware.

A plant advances by one control period per :meth:`Plant.step`: it takes one command per joint
(duty cycles or voltages, as the plant says), applies them for ``dt_s`` and returns what the
sensors read at the end of the period. The joint-level simulation
(:class:`biped.sim.joint_plant.JointPlant`), the physics simulation and the hardware link all
implement it, so one control loop drives each of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    import mujoco

__all__ = ["CommandKind", "EpisodePlant", "Measurement", "Plant", "reset_state"]

Array = NDArray[np.float64]
CommandKind = Literal["duty", "voltage", "torque"]


@dataclass(frozen=True)
class Measurement:
    """What the joint sensors report at one instant.

    Attributes:
        t_s: Time in [s] since the last reset.
        q_rad: Measured joint angles in [rad], shape (k,) (encoder or ADC resolution).
        raw: Raw sensor values (encoder counts, ADC codes), shape (k,); None when the sensor
            is ideal.
    """

    t_s: float
    q_rad: Array
    raw: NDArray[np.int64] | None = None


@runtime_checkable
class Plant(Protocol):
    """A set of k actuated joints stepped at a fixed control period."""

    @property
    def joints(self) -> tuple[str, ...]:
        """Joint names, in the order of every command and measurement."""
        ...

    @property
    def dt_s(self) -> float:
        """Control period in [s]: how long one :meth:`step` applies its commands."""
        ...

    @property
    def command_kind(self) -> CommandKind:
        """Whether :meth:`step` takes duty cycles (fractions in [0, 1]) or volts."""
        ...

    def reset(self, q0_rad: ArrayLike, dq0_rad_s: ArrayLike | None = None) -> Measurement:
        """Put the joints at rest (or moving) at ``q0_rad`` and read the sensors.

        Args:
            q0_rad: Joint angles in [rad], shape (k,).
            dq0_rad_s: Joint speeds in [rad/s], shape (k,); zero when None.
        """
        ...

    def step(self, commands: ArrayLike) -> Measurement:
        """Apply one command per joint for ``dt_s`` and read the sensors.

        Args:
            commands: Duty cycles or voltages, shape (k,).
        """
        ...


class EpisodePlant(Plant, Protocol):
    """A MuJoCo plant the episode loop (:mod:`biped.sim.episode`) steps.

    :class:`biped.sim.mujoco_plant.MujocoPlant` (DC motors: duty or volts) and
    :class:`biped.sim.torque_plant.TorquePlant` (torque motors) implement it.
    """

    @property
    def model(self) -> mujoco.MjModel:
        """The compiled model."""
        ...

    @property
    def data(self) -> mujoco.MjData:
        """The simulation's state (read by the monitors)."""
        ...

    @property
    def current_a(self) -> Array:
        """Armature current at the end of the last period in [A], shape (k,)."""
        ...

    @property
    def last_voltage(self) -> Array:
        """Voltage applied over the last physics step in [V], shape (k,)."""
        ...

    def step_into(self, commands: Array, q: Array, electric: Array) -> None:
        """One control period, the angles read into ``q`` and the electric state into
        ``electric`` (current row 0, voltage row 1), with no array made.

        Args:
            commands: The period's commands, shape (k,).
            q: Joint angles at the period's end in [rad], shape (k,); written.
            electric: Armature currents [A] and voltages [V], shape (2, k); written.
        """
        ...


def reset_state(plant: EpisodePlant, q0_rad: ArrayLike, dq0_rad_s: ArrayLike | None = None) -> None:
    """A MuJoCo plant's state reset: base at its ``base_qpos``, joints at ``q0_rad``, t = 0.

    Args:
        plant: The plant (its ``model``, ``data``, ``base_qpos``, ``qpos_index``,
            ``dof_index``, ``joints``).
        q0_rad: Joint angles in [rad], shape (k,).
        dq0_rad_s: Joint speeds in [rad/s], shape (k,); at rest when None.
    """
    import mujoco

    model, data = plant.model, plant.data
    mujoco.mj_resetData(model, data)
    k = len(plant.joints)
    data.qpos[:] = plant.base_qpos  # type: ignore[attr-defined]
    data.qpos[plant.qpos_index] = np.broadcast_to(np.asarray(q0_rad, float), (k,))  # type: ignore[attr-defined]
    if dq0_rad_s is not None:
        data.qvel[plant.dof_index] = np.broadcast_to(np.asarray(dq0_rad_s, float), (k,))  # type: ignore[attr-defined]
    mujoco.mj_forward(model, data)
