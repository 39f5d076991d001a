"""A MuJoCo plant whose joints are driven by torque motors: commands in [N·m].

A robot read from a model file drives its leg joints by MuJoCo ``motor`` actuators (pure
torque sources, gear 1) whose control range is the joint's torque limit
(:mod:`biped.robots.model_file.model`). This plant applies one torque per joint for one
control period, clipped to the limit in force (the smallest of the actuator's control and
force ranges and the joint's actuator force range, at each of which MuJoCo clamps), and
reads the joint angles (ideal sensors). It has no armature circuit: :attr:`current_a` and
:attr:`last_voltage` stay zero, and the torque applied over the last period is
:attr:`torque_nm`, the torque MuJoCo applies. It implements
:class:`biped.sim.plant.EpisodePlant`, so :func:`biped.sim.episode.run_episode` steps it
like the DC-motor plant.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError
from biped.sim.plant import CommandKind, Measurement, reset_state

__all__ = ["TorquePlant"]

Array = NDArray[np.float64]


class TorquePlant:
    """k torque-driven joints of a MuJoCo model.

    Args:
        model: The compiled model; each joint has a ``motor`` actuator.
        joints: Joint names, in the order of every command and measurement.
        actuators: The actuator of each joint.
        dt_s: Control period in [s], a whole number of physics steps.
        base_qpos: Position of the other coordinates (the free base) at reset; the model's
            ``qpos0`` when None.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        joints: Sequence[str],
        actuators: Sequence[str],
        dt_s: float,
        base_qpos: ArrayLike | None = None,
    ) -> None:
        k = len(joints)
        if len(actuators) != k:
            raise ValidationError("actuators", len(actuators), f"one per joint ({k})")
        h = float(model.opt.timestep)
        substeps = round(dt_s / h)
        if not (math.isfinite(dt_s) and substeps >= 1 and abs(substeps * h - dt_s) < 1e-9):
            raise ValidationError("dt_s", dt_s, f"a whole number of physics steps of {h} s")
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in joints]
        ctrl = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in actuators]
        if min(ids) < 0 or min(ctrl) < 0:
            raise ValidationError("joints", list(joints), "joints with actuators of the model")
        for joint, actuator in zip(ids, ctrl, strict=True):
            if model.actuator_trnid[actuator, 0] != joint:
                raise ValidationError("actuators", list(actuators), "one on each joint, in order")
        self.model = model
        self.data = mujoco.MjData(model)
        self.substeps = substeps
        self._joints = tuple(joints)
        self._dt = float(dt_s)
        self.qpos_index = np.array([model.jnt_qposadr[i] for i in ids], dtype=np.intp)
        self.dof_index = np.array([model.jnt_dofadr[i] for i in ids], dtype=np.intp)
        self.ctrl_index = np.array(ctrl, dtype=np.intp)
        self.torque_limit_nm = _limits_in_force_nm(model, self.ctrl_index, np.array(ids))
        self.base_qpos = np.array(model.qpos0 if base_qpos is None else base_qpos, dtype=float)
        self.current_a = np.zeros(k)
        self.last_voltage = np.zeros(k)
        self.torque_nm = np.zeros(k)

    @property
    def joints(self) -> tuple[str, ...]:
        """Joint names."""
        return self._joints

    @property
    def dt_s(self) -> float:
        """Control period in [s]."""
        return self._dt

    @property
    def command_kind(self) -> CommandKind:
        """``"torque"``: commands in [N·m]."""
        return "torque"

    def reset(self, q0_rad: ArrayLike, dq0_rad_s: ArrayLike | None = None) -> Measurement:
        """Base at ``base_qpos``, joints at ``q0_rad`` (at rest unless ``dq0_rad_s``), t = 0.

        Args:
            q0_rad: Joint angles in [rad], shape (k,).
            dq0_rad_s: Joint speeds in [rad/s], shape (k,).
        """
        reset_state(self, q0_rad, dq0_rad_s)
        self.torque_nm[:] = 0.0
        return Measurement(0.0, np.array(self.data.qpos[self.qpos_index]))

    def step(self, commands: ArrayLike) -> Measurement:
        """Apply the torques for one control period and read the joint angles.

        Args:
            commands: Joint torques in [N·m], shape (k,); clipped to each torque limit.
        """
        np.clip(commands, -self.torque_limit_nm, self.torque_limit_nm, out=self.torque_nm)
        model, data = self.model, self.data
        data.ctrl[self.ctrl_index] = self.torque_nm
        for _ in range(self.substeps):
            mujoco.mj_step(model, data)
        return Measurement(float(data.time), np.array(data.qpos[self.qpos_index]))

    def step_into(self, commands: Array, q: Array, electric: Array) -> None:
        """:meth:`step`, writing into the caller's arrays (:func:`biped.sim.episode.run_episode`).

        Args:
            commands: Joint torques in [N·m], shape (k,); clipped to each torque limit.
            q: Joint angles at the end of the period in [rad], shape (k,); written.
            electric: Current (row 0) and voltage (row 1), shape (2, k): a torque motor has
                neither, so both stay zero.
        """
        self.step(commands)
        q[:] = self.data.qpos[self.qpos_index]


def _limits_in_force_nm(
    model: mujoco.MjModel, actuators: NDArray[np.intp], joints: NDArray[np.intp]
) -> Array:
    """The torque bound MuJoCo enforces on each joint's motor (gear 1) in [N·m], shape (k,).

    MuJoCo clamps the control at ``ctrlrange``, the actuator's force at ``forcerange`` and
    the joint's summed actuator force at its ``actuatorfrcrange``; the tightest of those
    that are on is the limit in force (inf when none is).

    Args:
        model: The compiled model.
        actuators: Each joint's actuator id, shape (k,).
        joints: The joints' ids, shape (k,).
    """
    bounds = []
    for limited, ranges in (
        (model.actuator_ctrllimited[actuators], model.actuator_ctrlrange[actuators]),
        (model.actuator_forcelimited[actuators], model.actuator_forcerange[actuators]),
        (model.jnt_actfrclimited[joints], model.jnt_actfrcrange[joints]),
    ):
        bounds.append(np.where(limited.astype(bool), np.abs(ranges).min(axis=1), np.inf))
    limit: Array = np.min(bounds, axis=0)
    return limit
