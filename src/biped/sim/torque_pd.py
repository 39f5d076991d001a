"""A joint PD in torque tracking a reference: the drive of a torque-motor robot.

``τ = k_p (q_ref - q) + k_d (q̇_ref - q̇) + bias``, bounded by each joint's torque limit, with
q̇ the backward difference of the measured angles over one control period (zero in the first
period, where the robot starts at rest). The bias is what outer layers add before the bound:
a feed-forward torque (:class:`biped.sim.episode_control.FeedForward`). It implements
:class:`biped.sim.episode_control.Controller` for :class:`biped.sim.torque_plant.TorquePlant`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError

__all__ = ["TorquePD"]

Array = NDArray[np.float64]


class TorquePD:
    """A bounded joint PD in torque (module notes).

    Args:
        kp_nm_rad: Proportional gain of each joint in [N·m/rad], shape (k,).
        kd_nms_rad: Derivative gain of each joint in [N·m·s/rad], shape (k,).
        limit_nm: Torque bound of each joint in [N·m], shape (k,).
        dt_s: Control period in [s].
        q_ref: Reference angles in [rad], shape (n, k).
        dq_ref: Reference speeds in [rad/s], shape (n, k).
    """

    def __init__(
        self,
        kp_nm_rad: ArrayLike,
        kd_nms_rad: ArrayLike,
        limit_nm: ArrayLike,
        dt_s: float,
        q_ref: Array,
        dq_ref: Array,
    ) -> None:
        self.kp = np.asarray(kp_nm_rad, dtype=float)
        self.kd = np.asarray(kd_nms_rad, dtype=float)
        self.limit = np.asarray(limit_nm, dtype=float)
        if not dt_s > 0.0:
            raise ValidationError("dt_s", dt_s, "a control period > 0 s")
        self.dt_s = float(dt_s)
        self.q_ref = np.ascontiguousarray(q_ref, dtype=float)
        self.dq_ref = np.ascontiguousarray(dq_ref, dtype=float)
        k = self.q_ref.shape[1]
        for name, value in (("kp", self.kp), ("kd", self.kd), ("limit", self.limit)):
            if value.shape != (k,):
                raise ValidationError(name, value.shape, f"one per joint ({k},)")
        self._previous = np.zeros(k)
        self._started = False

    def reset(self) -> None:
        """Forget the previous measurement."""
        self._started = False

    def step(self, k: int, q: Array, bias: Array, out: Array) -> None:
        """Bounded torques of period ``k`` in [N·m] (see the module notes).

        Args:
            k: Period index.
            q: Measured joint angles in [rad], shape (k,).
            bias: Torques to add before the bound in [N·m], shape (k,).
            out: The torques, shape (k,); written.
        """
        speed = (q - self._previous) / self.dt_s if self._started else 0.0 * q
        self._previous[:] = q
        self._started = True
        torque = self.kp * (self.q_ref[k] - q) + self.kd * (self.dq_ref[k] - speed) + bias
        np.clip(torque, -self.limit, self.limit, out=out)
