"""What a walk's video shows, from its log: the one record the video's two drawings read.

:mod:`biped.report.video` draws it with MuJoCo or, where no OpenGL context opens, with the
matplotlib side view of :mod:`biped.report.video_stick`; both read this record, so it lives
apart from either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.errors import ValidationError

__all__ = ["Footage"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Footage:
    """What a walk's video shows, from its log.

    Attributes:
        t: Log times in [s], shape (m,).
        bodies_m: World position of every body in [m], shape (m, nbody, 3) (the fallback
            drawing).
        chains: Body indices joined by lines in the fallback drawing.
        mjcf: The MJCF text of the walk's model (MuJoCo rendering); the fallback only when
            empty.
        qpos: Full ``qpos`` at the log times, shape (m, nq); the fallback only when None.
        zmp_plan_m: Planned ZMP (x, y) in [m], shape (m, 2); none drawn when None.
        cop_m: Measured centre of pressure (x, y) in [m], shape (m, 2), NaN in the air; none
            drawn when None.
        step_starts_s: When each step (swing) starts in [s]; the overlay counts them.
        title: Shown in the overlay (the robot and controller).
    """

    t: Array
    bodies_m: Array
    chains: tuple[tuple[int, ...], ...]
    mjcf: str = ""
    qpos: Array | None = None
    zmp_plan_m: Array | None = None
    cop_m: Array | None = None
    step_starts_s: tuple[float, ...] = ()
    title: str = ""

    def __post_init__(self) -> None:
        m = self.t.shape[0]
        if m < 1:
            raise ValidationError("t", m, "at least one logged sample")
        for name in ("bodies_m", "qpos", "zmp_plan_m", "cop_m"):
            value = getattr(self, name)
            if value is not None and value.shape[0] != m:
                raise ValidationError(name, value.shape, f"{m} rows, one per log time")

    def step_at(self, t_s: float) -> int:
        """The step under way at ``t_s`` (0 before the first).

        Args:
            t_s: Time in [s].
        """
        return int(np.searchsorted(np.asarray(self.step_starts_s), t_s, side="right"))
