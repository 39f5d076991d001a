"""Whole-body inverse kinematics of a free-floating biped by ``mink`` on its MuJoCo model.

Each sample asks for the whole-body centre of mass at a point (``mink.ComTask``), each sole
at a pose (``mink.FrameTask`` on the sole geoms) and the trunk upright at a heading (a
``FrameTask`` on the trunk with no position cost); a light ``mink.PostureTask`` towards the
standing pose picks one answer where the tasks leave freedom, and ``mink.ConfigurationLimit``
keeps every joint in its range. With 6 base and 2 x 6 leg coordinates the twelve sole, three
COM and three trunk equations fix the pose; the posture cost (:data:`POSTURE_COST`) is small
enough to leave a residual far below the tolerances.

Each sample starts from the previous sample's answer moved on by the change between the two
answers before it (a walk's samples are near each other and move smoothly; the start is
then within about the tolerance, and one step takes it well inside), or from a given answer
(an earlier pass's, whose targets were a few millimetres away), and takes damped
least-squares steps (at least one) until every task is within
:data:`POSITION_TOLERANCE_M` and :data:`ORIENTATION_TOLERANCE_RAD`; a sample that does
not get there raises :class:`IKFailedError` with the sample, its time and its residual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError

__all__ = [
    "ORIENTATION_TOLERANCE_RAD",
    "POSITION_TOLERANCE_M",
    "POSTURE_COST",
    "IKFailedError",
    "IKSolution",
    "WholeBodyIK",
]

Array = NDArray[np.float64]

POSITION_TOLERANCE_M = 1e-4
"""Largest COM and sole position residual a planned sample may keep in [m]."""

ORIENTATION_TOLERANCE_RAD = 1e-3
"""Largest sole and trunk orientation residual a planned sample may keep in [rad]."""

POSTURE_COST = 1e-3
"""Weight of the posture task against the unit weights of the COM, sole and trunk tasks
(assumed: it leaves about 1e-5 m of residual on GR1T2's standing pose, a tenth of the
tolerance, and keeps the knees bent the way the standing pose bends them)."""

_ITERATIONS = 60
_MIN_ITERATIONS = 1  # a sample within tolerance of the last answer still takes a step:
# stopping there would leave the answers piecewise constant, jumping by the tolerance, and
# their second differences (the ZMP, the feed-forward) spiking where they jump.
_DAMPING = 1e-9

LIMIT_TOLERANCE_RAD = 1e-3
"""A joint this close to a range limit in a pose the IK could not reach is named as held there
[rad]."""


class IKFailedError(BipedError):
    """A planned sample the legs cannot reach to within the tolerances.

    Attributes:
        sample: The sample's index in the IK's grid.
        time_s: Its time in [s].
        task: The task left with the largest residual (``"com"``, a sole geom, the trunk).
        position_residual_m: Largest position residual in [m].
        orientation_residual_rad: Largest orientation residual in [rad].
        hint: What to change.
    """

    def __init__(
        self,
        sample: int,
        time_s: float,
        task: str,
        position_residual_m: float,
        orientation_residual_rad: float,
        hint: str,
    ) -> None:
        self.sample = sample
        self.time_s = time_s
        self.task = task
        self.position_residual_m = position_residual_m
        self.orientation_residual_rad = orientation_residual_rad
        self.hint = hint
        super().__init__(
            f"inverse kinematics did not converge at sample {sample} (t = {time_s:.3f} s): "
            f"residual {position_residual_m:.3g} m, {orientation_residual_rad:.3g} rad on "
            f"{task} (tolerance {POSITION_TOLERANCE_M:g} m, {ORIENTATION_TOLERANCE_RAD:g} rad); "
            f"{hint}"
        )


@dataclass(frozen=True)
class IKSolution:
    """The answers of a run of samples.

    Attributes:
        qpos: Whole ``qpos`` of each sample, shape (n, nq).
        position_residual_m: Largest COM or sole position residual of each sample in [m], (n,).
        orientation_residual_rad: Largest sole or trunk orientation residual in [rad], (n,).
        iterations: Descent steps each sample took, shape (n,).
    """

    qpos: Array
    position_residual_m: Array
    orientation_residual_rad: Array
    iterations: NDArray[np.int64]


class WholeBodyIK:
    """The tasks of one free-floating model (module notes).

    Args:
        model: The compiled model with a free joint on the trunk.
        trunk: The trunk body.
        soles: The sole geoms, right first.
        posture_qpos: The pose the posture task pulls towards, shape (nq,).
    """

    def __init__(
        self, model: mujoco.MjModel, trunk: str, soles: tuple[str, str], posture_qpos: Array
    ) -> None:
        import mink

        self.model = model
        self.trunk = trunk
        self.soles = soles
        self.configuration = mink.Configuration(model)
        self.sole_tasks = [mink.FrameTask(s, "geom", 1.0, 1.0) for s in soles]
        self.com_task = mink.ComTask(cost=1.0)
        self.trunk_task = mink.FrameTask(trunk, "body", position_cost=0.0, orientation_cost=1.0)
        self.posture_task = mink.PostureTask(model, cost=POSTURE_COST)
        self.posture_task.set_target(np.asarray(posture_qpos, dtype=float))
        self.limits = [mink.ConfigurationLimit(model)]
        limited = [
            j
            for j in range(model.njnt)
            if model.jnt_limited[j]
            and model.jnt_type[j] in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        ]
        # The joints a failed pose may hold at a limit, named in the error. (The list above
        # compares numpy ints with MuJoCo's enum, which is never true; kept as it is, as the
        # plans that clip by it are recorded.)
        ranged = [
            j
            for j in range(model.njnt)
            if model.jnt_limited[j]
            and int(model.jnt_type[j])
            in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        ]
        self._ranged_names = tuple(str(model.joint(j).name) for j in ranged)
        self._ranged_qpos = np.array([model.jnt_qposadr[j] for j in ranged], dtype=np.intp)
        self._ranged_range = np.array(model.jnt_range[ranged], dtype=float).reshape(-1, 2)
        self._limited_qpos = np.array([model.jnt_qposadr[j] for j in limited], dtype=np.intp)
        self._limited_range = np.array(model.jnt_range[limited], dtype=float).reshape(-1, 2)
        self._tasks = [*self.sole_tasks, self.com_task, self.trunk_task, self.posture_task]

    def solve(
        self,
        t_s: Array,
        com_m: Array,
        sole_position_m: Array,
        sole_rotation: Array,
        trunk_rotation: Array,
        start_qpos: Array,
        hint: str = "shorten the step or lower the COM",
        starts: Array | None = None,
    ) -> IKSolution:
        """Every sample's pose, each started from the previous answers (module notes).

        Args:
            t_s: Sample times in [s], shape (n,) (for the error message).
            com_m: Whole-body COM targets in [m], shape (n, 3).
            sole_position_m: Sole centre targets in [m], shape (n, 2, 3), right first.
            sole_rotation: Sole orientation targets, shape (n, 2, 3, 3).
            trunk_rotation: Trunk orientation targets, shape (n, 3, 3).
            start_qpos: Where the first sample's descent starts, shape (nq,).
            hint: What the error tells the user to change when a sample fails.
            starts: Where each sample's descent starts instead, shape (n, nq) (an earlier
                pass's answers); None: from the last answer moved on by the last change.

        Raises:
            IKFailedError: A sample stays above a tolerance (the sample, time, residual).
        """
        import mink

        n = t_s.shape[0]
        model = self.model
        out = np.empty((n, model.nq))
        position = np.empty(n)
        orientation = np.empty(n)
        iterations = np.zeros(n, dtype=np.int64)
        configuration = self.configuration
        identity = np.zeros(3)
        start = np.asarray(start_qpos, dtype=float).copy()
        rate = np.zeros(model.nv)
        for k in range(n):
            if starts is not None:
                start[:] = starts[k]
            elif k >= 2:
                # The last answer moved on by the last step's change (mj_differentiatePos:
                # the base's turn as a rotation vector): one descent step usually does.
                mujoco.mj_differentiatePos(model, rate, 1.0, out[k - 2], out[k - 1])
                start[:] = out[k - 1]
                mujoco.mj_integratePos(model, start, rate, 1.0)
                # Kept in range (a joint at its limit would be moved past it).
                start[self._limited_qpos] = np.clip(
                    start[self._limited_qpos], self._limited_range[:, 0], self._limited_range[:, 1]
                )
            elif k == 1:
                start[:] = out[0]
            configuration.update(start)
            for side, task in enumerate(self.sole_tasks):
                task.set_target(
                    mink.SE3.from_rotation_and_translation(
                        mink.SO3.from_matrix(sole_rotation[k, side]), sole_position_m[k, side]
                    )
                )
            self.com_task.set_target(com_m[k])
            self.trunk_task.set_target(
                mink.SE3.from_rotation_and_translation(
                    mink.SO3.from_matrix(trunk_rotation[k]), identity
                )
            )
            step = 0
            while True:
                if step >= _MIN_ITERATIONS:  # before that a step is taken anyway
                    worst = self._residual()
                    within = (
                        worst[1] < POSITION_TOLERANCE_M and worst[2] < ORIENTATION_TOLERANCE_RAD
                    )
                    if within:
                        break
                    if step == _ITERATIONS:
                        raise IKFailedError(
                            k, float(t_s[k]), worst[0], worst[1], worst[2], self._at_limit() + hint
                        )
                velocity = mink.solve_ik(
                    configuration, self._tasks, 1.0, "daqp", damping=_DAMPING, limits=self.limits
                )
                configuration.integrate_inplace(velocity, 1.0)
                step += 1
            iterations[k] = step
            position[k], orientation[k] = worst[1], worst[2]
            out[k] = configuration.q
        return IKSolution(out, position, orientation, iterations)

    def _at_limit(self) -> str:
        """The joints the failed pose holds at a range limit, as the start of the hint ("" for
        none): the pose asks them past it, and their range is what to change first."""
        q = self.configuration.q[self._ranged_qpos]
        low, high = self._ranged_range[:, 0], self._ranged_range[:, 1]
        near = LIMIT_TOLERANCE_RAD
        named = [
            f"{name} at its {'lower' if q_j - lo < near else 'upper'} limit "
            f"({math.degrees(lo if q_j - lo < near else hi):.1f} deg)"
            for name, q_j, lo, hi in zip(self._ranged_names, q, low, high, strict=True)
            if q_j - lo < near or hi - q_j < near
        ]
        if not named:
            return ""
        said = (
            f"{', '.join(named)}: the pose asks past {'its' if len(named) == 1 else 'their'} range"
        )
        if any("roll" in text for text in named):
            said += (
                " (a hip roll at its inward limit: the COM sways too far sideways for it; move "
                "the ZMP inwards, [walk] zmp_inset, or shorten the step period)"
            )
        return said + "; else "

    def _residual(self) -> tuple[str, float, float]:
        """The task furthest off, and the largest position and orientation residuals."""
        configuration = self.configuration
        errors = [np.abs(task.compute_error(configuration)) for task in self.sole_tasks]
        com = float(np.abs(self.com_task.compute_error(configuration)).max())
        trunk = float(np.abs(self.trunk_task.compute_error(configuration))[3:].max())
        positions = [float(e[:3].max()) for e in errors] + [com]
        rotations = [float(e[3:].max()) for e in errors] + [trunk]
        names = [*self.soles, "com"]
        worst_p = int(np.argmax(positions))
        worst_r = int(np.argmax(rotations))
        p_share = positions[worst_p] / POSITION_TOLERANCE_M
        r_share = rotations[worst_r] / ORIENTATION_TOLERANCE_RAD
        task = names[worst_p] if p_share >= r_share else [*self.soles, self.trunk][worst_r]
        return task, max(positions), max(rotations)
