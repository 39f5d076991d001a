"""Parts of a model that act by themselves every period (:class:`biped.sim.episode.ModelPart`).

- :class:`ActuatorSchedule`: actuators of the model driven along a precomputed schedule (the
  hung planar6's trolley following the planned hip along its track; later a push, a moving
  platform).
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped.errors import ValidationError

__all__ = ["ActuatorSchedule"]

Array = NDArray[np.float64]


class ActuatorSchedule:
    """Sets chosen actuators' inputs to one row of a schedule each period.

    Args:
        model: The compiled model.
        actuators: Names of the actuators driven.
        values: Their inputs (``ctrl``) per control period, shape (n, len(actuators)).

    Raises:
        ValidationError: An actuator the model lacks, or a schedule of the wrong width.
    """

    def __init__(self, model: mujoco.MjModel, actuators: Sequence[str], values: ArrayLike) -> None:
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in actuators]
        if min(ids, default=0) < 0:
            raise ValidationError("actuators", list(actuators), "actuators of the model")
        self.ids = np.array(ids, dtype=np.intp)
        self.values = np.ascontiguousarray(values, dtype=float)
        if self.values.ndim != 2 or self.values.shape[1] != len(ids):
            raise ValidationError("values", self.values.shape, f"shape (n, {len(ids)})")

    def act(self, k: int, data: mujoco.MjData) -> None:
        """Set the actuators' inputs of period ``k``.

        Args:
            k: Control period index.
            data: The simulation's state; its ``ctrl`` is written.
        """
        data.ctrl[self.ids] = self.values[k]
