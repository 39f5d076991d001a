"""The balance stabilizer of a walk on a MuJoCo model, as a layer of the episode's controller.

:class:`BalanceStabilizer` wraps a joint controller (the PD with its feed-forward) and adds
to its bias, every control period, the torques of the three loops of
:mod:`biped.control.stabilizer`. What it reads stands for a real robot's sensors, taken
ideal from the simulation's state: the whole-body COM (``subtree_com`` of the trunk, what an
IMU and the leg kinematics estimate; MuJoCo computed it at the start of the last physics
step, one step old) and the floor's normal force on each sole (foot force sensors).

- The CoP shift ``Δp`` of the DCM feedback becomes the moment ``ΔM = Δp × F_z ẑ`` each
  stance sole must feel, ``F_z`` its planned share of the weight; the ankle joints (the
  last ``ankle_joints`` of each leg) give it, ``Δτ_j = -a_j · ΔM`` for joint axis ``a_j``
  (the foot, light, balances its joint torques against the floor's moment).
- The pelvis shift ``Δc`` and the leg length correction ``Δz`` are changes of the joints'
  references: with each leg's 6 x 6 Jacobian ``J`` of its sole pose in its joints, the
  references move by ``J⁻¹ [-Δc, ∓Δz / 2, 0]`` (the trunk's orientation kept), and the
  bias is the PD's answer to that move, ``k_p Δq``. The Jacobians are those of the
  measured pose, refreshed every :data:`JACOBIAN_PERIOD` periods.

The period's arithmetic is one compiled call (:mod:`biped.sim.stabilizer_kernels`), and so
is the reading of the soles' loads: a dozen numpy calls per period would cost as much as
the physics step of the robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.control.stabilizer import StabilizerGains
from biped.errors import ValidationError
from biped.sim.episode_control import Controller
from biped.sim.stabilizer_kernels import (
    GAIN_ROWS,
    leg_sensitivity,
    sole_normal_loads,
    stabilizer_step,
)

__all__ = ["JACOBIAN_PERIOD", "BalanceStabilizer"]

Array = NDArray[np.float64]

JACOBIAN_PERIOD = 10
"""The legs' Jacobians are refreshed every this many control periods (10 ms at 1 kHz;
assumed: a leg's Jacobian changes little in 10 ms. Measured on GR1T2's 10-step walk:
refreshed every 1, 10 and 40 periods, the ZMP RMS was 16.11, 16.26 and 16.63 mm)."""


class BalanceStabilizer:
    """Stabilizer torques added to a joint controller's bias (module notes).

    Args:
        inner: The joint controller (its bias gets the stabilizer's torques).
        model: The compiled model the plant steps.
        data: The plant's state (read every period).
        trunk: The trunk body (its subtree is the whole robot).
        legs: Each leg's joints, hip to ankle, right first.
        soles: The sole geoms, right first.
        floor: The floor geom.
        joint_dofs: ``qvel`` address of each joint the controller drives, shape (k,).
        kp_nm_rad: The controller's proportional gain of each joint in [N·m/rad], (k,).
        com_ref_m: Planned whole-body COM (x, y) of every period in [m], shape (n, 2).
        share: Planned share of the weight on each sole, right first, shape (n, 2).
        omega_1_s: The LIPM's ``ω = √(g / z_c)`` of the plan in [1/s].
        dt_s: Control period in [s].
        gains: The stabilizer's gains.
        g: Gravitational acceleration in [m/s²].

    Attributes:
        command: Last period's ``Δp`` (x, y), ``Δc`` (x, y) and ``Δz``, in [m], shape (5,).
    """

    def __init__(
        self,
        inner: Controller,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        trunk: str,
        legs: Sequence[Sequence[str]],
        soles: Sequence[str],
        floor: str,
        joint_dofs: ArrayLike,
        kp_nm_rad: ArrayLike,
        com_ref_m: Array,
        share: Array,
        omega_1_s: float,
        dt_s: float,
        gains: StabilizerGains,
        g: float = 9.81,
    ) -> None:
        if len(legs) != 2 or len(soles) != 2:
            raise ValidationError("legs", len(legs), "two legs and two soles, right first")
        if not (math.isfinite(omega_1_s) and omega_1_s > 0.0 and dt_s > 0.0):
            raise ValidationError("omega_1_s", omega_1_s, "a rate > 0 1/s, and dt_s > 0 s")
        self.inner = inner
        self.model = model
        self.data = data
        self.gains = gains
        self.root = model.body(trunk).id
        dofs = [int(d) for d in np.asarray(joint_dofs, dtype=np.intp)]
        self.leg_dofs = [
            np.array([model.jnt_dofadr[model.joint(j).id] for j in leg], dtype=np.intp)
            for leg in legs
        ]
        if any(leg.shape[0] != 6 for leg in self.leg_dofs):
            raise ValidationError("legs", [len(leg) for leg in legs], "6 joints per leg")
        missing = [int(d) for leg in self.leg_dofs for d in leg if int(d) not in dofs]
        if missing:
            raise ValidationError("joint_dofs", dofs, "every leg joint's address")
        self.leg_columns = [np.array([dofs.index(int(d)) for d in leg]) for leg in self.leg_dofs]
        ankles = [leg[-gains.ankle_joints :] for leg in legs]
        self.ankle_joints = np.array(
            [[model.joint(j).id for j in leg] for leg in ankles], dtype=np.intp
        )
        self.ankle_columns = np.array(
            [cols[-gains.ankle_joints :] for cols in self.leg_columns], dtype=np.intp
        )
        self.sole_ids = np.array([model.geom(s).id for s in soles], dtype=np.intp)
        self._elliptic = int(model.opt.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)
        self.kp = np.asarray(kp_nm_rad, dtype=float)
        self.com_ref = np.ascontiguousarray(com_ref_m, dtype=float)
        self.share = np.ascontiguousarray(share, dtype=float)
        self.weight_n = float(np.sum(model.body_mass)) * g
        self.omega = float(omega_1_s)
        self.dt_s = float(dt_s)
        packed = {
            "dcm_rate_1_s": gains.dcm_rate_1_s,
            "omega_1_s": self.omega,
            "zmp_shift_limit_m": gains.zmp_shift_limit_m,
            "com_gain": gains.com_gain,
            "com_integral_time_s": gains.com_integral_time_s,
            "com_shift_limit_m": gains.com_shift_limit_m,
            "load_rate_m_s": gains.load_length_m / gains.load_time_s,
            "load_decay_s": gains.load_decay_s,
            "filter_share": self.dt_s / (gains.velocity_filter_s + self.dt_s),
            "dt_s": self.dt_s,
            "weight_n": self.weight_n,
        }
        self._gains = np.array([packed[row] for row in GAIN_ROWS])
        self._state = np.zeros(8)
        # MjData's arrays of fixed size, viewed once (each attribute read makes a new view).
        self._subtree_com = data.subtree_com
        self._xaxis = data.xaxis
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self.sensitivity = np.zeros((self.kp.shape[0], 3))
        self._work = np.zeros((6, 9))
        self._bias = np.zeros(self.kp.shape[0])
        self._load = np.zeros(2)
        self.command = np.zeros(5)
        self.reset_state()

    def reset_state(self) -> None:
        """Forget the filters, the integral and the leg length correction."""
        self._state[:] = 0.0
        self.command[:] = 0.0

    def reset(self) -> None:
        """Reset the wrapped controller and the stabilizer's state."""
        self.inner.reset()
        self.reset_state()

    def refresh_sensitivity(self) -> None:
        """Joint reference change per unit pelvis shift (x, y) and leg length ``Δz``,
        shape (k, 3), from the legs' Jacobians at the present pose (module notes)."""
        model, data = self.model, self.data
        for side in range(2):
            mujoco.mj_jacGeom(model, data, self._jacp, self._jacr, int(self.sole_ids[side]))
            # The trunk forward: the sole back, against it; Δz > 0: the right sole down.
            leg_sensitivity(
                self._jacp,
                self._jacr,
                self.leg_dofs[side],
                self.leg_columns[side],
                -0.5 if side == 0 else 0.5,
                self._work,
                self.sensitivity,
            )

    def ankle_torques(self, shift_m: Array, k: int, out: Array) -> None:
        """Add the ankle torques that move each stance sole's CoP by ``shift_m`` to ``out``.

        Args:
            shift_m: The CoP shift (x, y) in [m].
            k: Period index (the planned shares).
            out: Joint torques in [N·m], shape (k,); added to.
        """
        xaxis = self.data.xaxis
        for side in range(2):
            load = self.share[k, side] * self.weight_n
            if load <= 0.0:
                continue
            moment_x, moment_y = shift_m[1] * load, -shift_m[0] * load
            for joint, column in zip(
                self.ankle_joints[side], self.ankle_columns[side], strict=True
            ):
                axis = xaxis[joint]
                out[column] -= axis[0] * moment_x + axis[1] * moment_y

    def sole_loads_n(self) -> Array:
        """The floor's normal force on each sole now in [N], shape (2,), right first."""
        data = self.data
        contact = data.contact
        sole_normal_loads(
            contact.geom,
            contact.dim,
            contact.efc_address,
            data.efc_force,
            self._elliptic,
            self.sole_ids,
            self._load,
        )
        return self._load

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """The wrapped controller's commands with the stabilizer's torques in its bias.

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Commands to add before the output bound, shape (k,).
            out: The commands, shape (k,); written.
        """
        if k % JACOBIAN_PERIOD == 0:
            self.refresh_sensitivity()
        share = self.share[k]
        if share[0] > 0.0 and share[1] > 0.0:
            self.sole_loads_n()
        stabilizer_step(
            self._subtree_com[self.root],
            self.com_ref[k],
            share,
            self._load,
            self._xaxis,
            self.ankle_joints,
            self.ankle_columns,
            self.sensitivity,
            self.kp,
            self._gains,
            self._state,
            bias,
            self._bias,
            self.command,
        )
        self.inner.step(k, q, self._bias, out)
